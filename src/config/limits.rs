//! What a problem file may ask for, checked before anything is allocated or written:
//!
//! - every number of the file (all tables, the problem's own keys included) is finite and of
//!   a magnitude in [1e-100, 1e100] (or zero), so that sums, squares and products of a few
//!   of them stay within double precision; the message names the key;
//! - names that become part of file names (`output.name`, `problem.name`) are plain
//!   file-name stems, and `output.dir` holds no NUL or control character (it is otherwise
//!   taken as given: no `~` or `$VAR` expansion);
//!
//! The memory a scene needs is checked once it is resolved, by the scene set-up (which sits
//! above the configuration and is not named here).

use crate::config::Config;
use crate::error::{input_err, RunError};

/// Largest magnitude of a number in the problem file.
pub const MAX_MAGNITUDE: f64 = 1e100;
/// Smallest magnitude of a non-zero number in the problem file.
pub const MIN_MAGNITUDE: f64 = 1e-100;
/// Longest `output.name`, in bytes (file names of at most 255 bytes with the `_NNNN.h5`
/// suffix and the temporary `.<name>.part` form).
pub const MAX_NAME_BYTES: usize = 200;

/// Characters refused in names that become part of file names, besides control characters:
/// path separators, and the characters that would break the XDMF index (XML and its
/// `file:/dataset` references).
const NAME_FORBIDDEN: &[char] = &['/', '\\', ':', '<', '>', '&', '"'];

/// Checks the numbers of the whole tree and the names of `cfg` (called by
/// [`Config::from_tree`] once the tables are parsed and checked).
pub fn check(tree: &toml::Table, cfg: &Config) -> Result<(), RunError> {
    check_numbers(tree)?;
    check_names(cfg)
}

/// A number as it is shown in messages (`NaN`, `inf`, `1e308`, `0.5`).
fn show(x: f64) -> String {
    if x.is_finite() && x != 0.0 && !(1e-4..1e16).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// Every floating-point number of `tree` is finite and of a magnitude in
/// [[`MIN_MAGNITUDE`], [`MAX_MAGNITUDE`]] or zero; the first one that is not is named by
/// its key path (`problem.amplitude`, `domain.lo[0]`).
pub fn check_numbers(tree: &toml::Table) -> Result<(), RunError> {
    fn walk(v: &toml::Value, path: &mut String) -> Result<(), RunError> {
        match v {
            toml::Value::Float(x) => check_number(path, *x),
            toml::Value::Table(t) => {
                for (k, v) in t {
                    let len = path.len();
                    if !path.is_empty() {
                        path.push('.');
                    }
                    path.push_str(k);
                    walk(v, path)?;
                    path.truncate(len);
                }
                Ok(())
            }
            toml::Value::Array(a) => {
                for (i, v) in a.iter().enumerate() {
                    let len = path.len();
                    path.push_str(&format!("[{i}]"));
                    walk(v, path)?;
                    path.truncate(len);
                }
                Ok(())
            }
            _ => Ok(()),
        }
    }
    for (k, v) in tree {
        let mut path = k.clone();
        walk(v, &mut path)?;
    }
    Ok(())
}

/// Checks one number (see [`check_numbers`]).
pub fn check_number(key: &str, x: f64) -> Result<(), RunError> {
    let key = shown_key(key);
    if !x.is_finite() {
        return input_err(format!(
            "{key} = {}: not a finite number; every number of the problem file must be finite",
            show(x)
        ));
    }
    if x.abs() > MAX_MAGNITUDE {
        return input_err(format!(
            "{key} = {}: too large; numbers of the problem file must be at most 1e100 in magnitude (so that products of a few of them stay within double precision): change the units",
            show(x)
        ));
    }
    if x != 0.0 && x.abs() < MIN_MAGNITUDE {
        return input_err(format!(
            "{key} = {}: too small; non-zero numbers of the problem file must be at least 1e-100 in magnitude (so that their inverses stay within double precision): give 0 or change the units",
            show(x)
        ));
    }
    Ok(())
}

/// A key as it is shown in messages: printable, with anything odd escaped.
fn shown_key(key: &str) -> String {
    if key.chars().all(|c| !c.is_control() && c != '\'') {
        key.to_string()
    } else {
        format!("{key:?}")
    }
}

/// Why `name` cannot be part of a file name, if it cannot.
fn name_problem(name: &str) -> Option<&'static str> {
    if name.is_empty() {
        Some("it is empty")
    } else if name.contains('\0') {
        Some("it contains a NUL character")
    } else if name.chars().any(|c| c.is_control()) {
        Some("it contains a control character")
    } else if name.contains('/') || name.contains('\\') {
        Some("it contains a path separator ('/' or '\\'): files are written only inside the output folder")
    } else if name.contains("..") {
        Some("it contains '..'")
    } else if name.starts_with('.') {
        Some("it starts with '.' (a hidden file)")
    } else if name.contains(NAME_FORBIDDEN) {
        Some("it contains one of ':', '<', '>', '&', '\"' (they break the XDMF index)")
    } else if name.len() > MAX_NAME_BYTES {
        Some("it is longer than 200 bytes")
    } else {
        None
    }
}

/// The names of `cfg` that become part of file names (`output.name`, or `problem.name` when
/// it is the base name) are plain file-name stems; `output.dir` has no NUL or control
/// character. `output.dir` is taken as given: `~` and `$HOME` are literal folder names.
pub fn check_names(cfg: &Config) -> Result<(), RunError> {
    for (key, name) in [
        ("problem.name", Some(cfg.problem.name.as_str())),
        ("output.name", cfg.output.name.as_deref()),
    ] {
        let Some(name) = name else { continue };
        if let Some(why) = name_problem(name) {
            return input_err(format!(
                "{key} = '{}': not a plain file-name stem: {why}; use letters, digits, '_', '-' and single '.'",
                name.escape_debug()
            ));
        }
    }
    let dir = cfg.output.dir.as_os_str().to_string_lossy();
    if dir.contains('\0') || dir.chars().any(|c| c.is_control()) {
        return input_err(format!(
            "output.dir = '{}': contains a NUL or control character; give a plain folder name",
            dir.escape_debug()
        ));
    }
    Ok(())
}

/// Parses `text` as a problem file (reported as `name`).
pub fn parse_text(text: &str, name: &str) -> Result<toml::Table, RunError> {
    text.parse().map_err(|e: toml::de::Error| {
        RunError::Input(format!(
            "problem file '{name}' is not valid TOML: {}",
            e.to_string().trim_end()
        ))
    })
}
