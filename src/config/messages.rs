//! Messages for bad input: a serde error inside a table turned into a sentence that names
//! the full key, the value as written and what is allowed (with the nearest valid key or
//! value for a likely typo).

use serde::de::DeserializeOwned;

use crate::error::RunError;

/// The nearest of `candidates` to `word`, if it is close enough to be a likely typo.
pub fn nearest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    candidates
        .into_iter()
        .map(|c| (strsim::damerau_levenshtein(word, c), c))
        .filter(|(d, c)| *d <= 2.max(c.len() / 3))
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

/// Plain words for the type names serde puts in its messages ("expected usize", ...).
fn plain_expected(e: &str) -> String {
    let e = e.trim();
    match e {
        "usize" | "u64" | "u32" | "u16" | "u8" => "a non-negative integer".into(),
        "i64" | "i32" | "isize" => "an integer".into(),
        "f64" | "f32" => "a number".into(),
        "a sequence" => "an array, e.g. [1, 2]".into(),
        "a boolean" | "bool" => "true or false".into(),
        _ if e.starts_with("struct ") || e == "a map" => "a table".into(),
        _ => e.to_string(),
    }
}

/// The value at `path` (a serde path such as `boundary[0]` or `gas.kind`) inside `root`.
fn value_at<'a>(root: &'a toml::Value, path: &serde_path_to_error::Path) -> Option<&'a toml::Value> {
    let mut v = root;
    for seg in path.iter() {
        v = match seg {
            serde_path_to_error::Segment::Map { key } => v.as_table()?.get(key)?,
            serde_path_to_error::Segment::Seq { index } => v.as_array()?.get(*index)?,
            _ => return None,
        };
    }
    Some(v)
}

/// Turns a serde error at `path` (inside the table `prefix`) into a clear message: unknown
/// keys get the nearest valid key, wrong values and types name the value and what is allowed.
/// `value` is the offending value as written, when it is known.
fn describe(prefix: &str, path: &str, msg: &str, value: Option<String>) -> String {
    // The TOML deserialiser appends "\nin `key`" lines; the key is named here already.
    let msg = msg.split("\nin `").next().unwrap_or(msg).trim();
    let full = match (prefix.is_empty(), path.is_empty() || path == ".") {
        (true, _) => path.to_string(),
        (false, true) => prefix.to_string(),
        (false, false) => format!("{prefix}.{path}"),
    };
    if let Some(rest) = msg.strip_prefix("unknown field `") {
        let names: Vec<&str> = rest.split('`').step_by(2).collect();
        let unknown = names[0];
        let expected = &names[1..];
        let key = if full.is_empty() || full.ends_with(unknown) {
            full.clone()
        } else {
            format!("{full}.{unknown}")
        };
        let key = key.trim_end_matches(&format!(".{unknown}")).to_string();
        let table = if key == unknown || key.is_empty() {
            String::new()
        } else {
            key
        };
        let at = if table.is_empty() {
            "at the top level".to_string()
        } else {
            format!("in [{table}]")
        };
        let hint = match nearest(unknown, expected.iter().copied()) {
            Some(n) => format!("; did you mean '{n}'?"),
            None => String::new(),
        };
        return format!(
            "unknown key '{unknown}' {at}{hint} (valid keys: {})",
            expected.join(", ")
        );
    }
    if let Some(rest) = msg.strip_prefix("unknown variant `") {
        let names: Vec<&str> = rest.split('`').step_by(2).collect();
        let hint = match nearest(names[0], names[1..].iter().copied()) {
            Some(n) => format!(" did you mean '{n}'?"),
            None => String::new(),
        };
        return format!(
            "{full} = '{}': not an allowed value;{hint} use one of: {}",
            names[0],
            names[1..].join(", ")
        );
    }
    if let Some(rest) = msg.strip_prefix("missing field `") {
        let name = rest.split('`').next().unwrap_or("");
        let key = if full.is_empty() {
            name.to_string()
        } else {
            format!("{full}.{name}")
        };
        let table = if full.is_empty() {
            "the problem file".to_string()
        } else {
            format!("[{full}]")
        };
        return format!("the required key '{key}' is missing; add {name} = ... to {table}");
    }
    let shown = value.map(|v| format!("{full} = {v}")).unwrap_or_else(|| full.clone());
    if msg.starts_with("data did not match any variant of untagged enum BoundarySpec") {
        return format!(
            "{shown}: not a boundary; use \"periodic\", \"outflow\", \"reflecting\", or a [low, high] pair of them"
        );
    }
    for (lead, what) in [("invalid type: ", "wrong type"), ("invalid value: ", "not allowed")] {
        if let Some(rest) = msg.strip_prefix(lead) {
            if let Some((found, expected)) = rest.rsplit_once(", expected ") {
                let found = match found.split(['`', '"']).next().unwrap_or(found).trim() {
                    "string" => "a string",
                    "integer" => "an integer",
                    "floating point" => "a fractional number",
                    "boolean" => "a boolean",
                    "sequence" => "an array",
                    "map" => "a table",
                    other => other,
                };
                let what = if what == "wrong type" {
                    format!("wrong type (found {found})")
                } else {
                    what.to_string()
                };
                return format!("{shown}: {what}; expected {}", plain_expected(expected));
            }
        }
    }
    if let Some(rest) = msg.strip_prefix("invalid length ") {
        if let Some((n, expected)) = rest.split_once(", expected ") {
            return format!("{shown}: {n} entries; expected {}", plain_expected(expected));
        }
    }
    format!("{}: {}", if full.is_empty() { "problem file" } else { &shown }, msg)
}

/// Deserialises `value` into `T`, refusing unknown keys, with errors naming the full key path
/// (prefixed by `prefix`, the table's own dotted name).
pub fn parse_section<T: DeserializeOwned>(prefix: &str, value: toml::Value) -> Result<T, RunError> {
    let original = value.clone();
    serde_path_to_error::deserialize::<_, T>(value).map_err(|e| {
        let path = e.path().to_string();
        let msg = e.inner().to_string();
        let shown = value_at(&original, e.path())
            .filter(|v| !v.is_table())
            .map(|v| v.to_string());
        RunError::Input(describe(prefix, &path, msg.trim(), shown))
    })
}
