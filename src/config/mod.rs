//! The problem file (`problem.toml`): schema, `--set` overrides and validation.
//!
//! The file is read into a TOML tree, the `--set KEY=VALUE` overrides are applied to the
//! tree, and the tree is then deserialised into typed sections with unknown keys refused.
//! Every rejection is a [`RunError::Input`] naming the key, the value and what is allowed.
//!
//! Owns the problem file's vocabulary (every section and enum a file may name) and the
//! checks of the file on its own. The lowest layer: it imports nothing of the code but the
//! error type, knows no grid, block, rank or file beyond the problem file it is given.

use std::collections::BTreeMap;
use std::path::Path;

use serde::de::DeserializeOwned;

use crate::error::{input_err, RunError};

mod disk;
pub mod limits;
mod messages;
pub mod particles;
pub mod sections;
mod validate;

pub use messages::{nearest, parse_section};
pub use particles::*;
pub use sections::*;

/// Ghost cells per side in each active dimension (the mesh re-exports it as `mesh::NG`; it
/// lives here because the smallest block the problem file may ask for depends on it).
///
/// The RTVD step is a first-order half step followed by the limited second-order full step:
/// the full-step flux at face i+1/2 needs half-step values in cells i-1 .. i+2, each of which
/// needs the initial state one cell further out, so a sweep needs 3 ghost cells. The fourth
/// is kept for the constrained-transport magnetic field (face-centred field averaged to cell
/// centres, and its EMF stencil), so that adding MHD does not change the block layout.
pub const NG: usize = 4;

/// A resolved, validated scene.
#[derive(Debug, Clone)]
pub struct Config {
    /// `[problem]`: the initial condition and its own parameters.
    pub problem: ProblemSection,
    /// `[domain]`: grid size, extent, boundaries, blocks.
    pub domain: DomainCfg,
    /// `[time]`: end time, Courant number, step cap.
    pub time: TimeCfg,
    /// `[scheme]`: numerical options of the fluid solver.
    pub scheme: SchemeCfg,
    /// `[fluids.<name>]`: the fluids of the scene, in name order.
    pub fluids: BTreeMap<String, FluidCfg>,
    /// `[output]`: where and how often to write.
    pub output: OutputCfg,
    /// `[particles]`: dust particles (absent: none, nothing allocated).
    pub particles: Option<ParticlesCfg>,
    /// `[mhd]`: the magnetic field (absent: none, nothing allocated).
    pub mhd: Option<MhdCfg>,
    /// `[units]`: the code's units in cgs (absent: none given; only physics that needs
    /// physical constants asks for them).
    pub units: Option<UnitsCfg>,
    /// `[shearing_box]`: the rotating, shearing frame of a disk patch (absent: none).
    pub shearing_box: Option<ShearingBoxCfg>,
    /// `[balance]`: blocks moved between ranks during the run (absent: the defaults).
    pub balance: BalanceCfg,
    /// What makes the scene's physics: the problem file's tree without `[time]`,
    /// `[output]`, `[scheme]`, `[balance]` and `domain.blocks` (which a continued run may change). A
    /// restart file records it, and continuing a run needs the same.
    pub identity: toml::Table,
}

const TOP_KEYS: &[&str] = &[
    "problem",
    "domain",
    "time",
    "scheme",
    "fluids",
    "output",
    "particles",
    "mhd",
    "units",
    "shearing_box",
    "balance",
];

/// Reads and parses `path`, applies the overrides, returns the TOML tree.
pub fn read_tree(path: &Path, overrides: &[String]) -> Result<toml::Table, RunError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| RunError::Input(format!("cannot read the problem file '{}': {e}", path.display())))?;
    let mut tree: toml::Table = text.parse().map_err(|e: toml::de::Error| {
        RunError::Input(format!(
            "problem file '{}' is not valid TOML: {}",
            path.display(),
            e.to_string().trim_end()
        ))
    })?;
    for o in overrides {
        apply_override(&mut tree, o)?;
    }
    Ok(tree)
}

/// Applies one `KEY=VALUE` override (VALUE a TOML value; a bare word is taken as a string).
pub fn apply_override(tree: &mut toml::Table, kv: &str) -> Result<(), RunError> {
    let Some((key, value)) = kv.split_once('=') else {
        return input_err(format!(
            "--set '{kv}': expected KEY=VALUE, e.g. --set domain.n=[256,256]"
        ));
    };
    let key = key.trim();
    let value = value.trim();
    if key.is_empty() || key.split('.').any(|p| p.is_empty()) {
        return input_err(format!("--set '{kv}': the key '{key}' is not a dotted key"));
    }
    let parsed: toml::Value = match format!("v = {value}").parse::<toml::Table>() {
        Ok(mut t) => t.remove("v").unwrap(),
        Err(_) => {
            // A bare word (e.g. --set problem.name=sod) is a string; anything with TOML
            // punctuation must parse.
            if value.chars().all(|c| c.is_ascii_alphanumeric() || "_-./".contains(c)) && !value.is_empty() {
                toml::Value::String(value.to_string())
            } else {
                return input_err(format!(
                    "--set {key}: '{value}' is not a TOML value (strings need quotes: '\"text\"', arrays: [1,2])"
                ));
            }
        }
    };
    let parts: Vec<&str> = key.split('.').collect();
    let mut t = tree;
    for (i, p) in parts.iter().enumerate() {
        if i + 1 == parts.len() {
            t.insert(p.to_string(), parsed);
            return Ok(());
        }
        let entry = t
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        match entry {
            toml::Value::Table(sub) => t = sub,
            _ => {
                return input_err(format!(
                    "--set {key}: '{}' is a value, not a table",
                    parts[..=i].join(".")
                ))
            }
        }
    }
    Ok(())
}

fn take_table(tree: &mut toml::Table, key: &str, required: bool) -> Result<toml::Value, RunError> {
    match tree.remove(key) {
        Some(v @ toml::Value::Table(_)) => Ok(v),
        Some(other) => input_err(format!("'{key}' must be a table ([{key}]), found {}", other.type_str())),
        None if required => input_err(format!("the table [{key}] is missing")),
        None => Ok(toml::Value::Table(toml::Table::new())),
    }
}

impl Config {
    /// Builds and validates a scene from its TOML tree. `nranks` is used for the checks that
    /// depend on the number of ranks (more ranks than blocks).
    pub fn from_tree(mut tree: toml::Table) -> Result<Config, RunError> {
        let whole = tree.clone();
        let mut identity = tree.clone();
        for k in ["time", "output", "scheme", "balance"] {
            identity.remove(k);
        }
        if let Some(toml::Value::Table(d)) = identity.get_mut("domain") {
            d.remove("blocks");
        }
        for k in tree.keys() {
            if !TOP_KEYS.contains(&k.as_str()) {
                let hint = match nearest(k, TOP_KEYS.iter().copied()) {
                    Some(n) => format!("; did you mean [{n}]?"),
                    None => String::new(),
                };
                return input_err(format!(
                    "unknown table '{k}' at the top level{hint} (valid: {})",
                    TOP_KEYS.join(", ")
                ));
            }
        }
        let problem = take_table(&mut tree, "problem", true)?;
        let toml::Value::Table(mut problem) = problem else {
            unreachable!()
        };
        let name = match problem.remove("name") {
            Some(toml::Value::String(s)) => s,
            Some(v) => return input_err(format!("problem.name must be a string, found {}", v.type_str())),
            None => return input_err("the required key 'problem.name' is missing"),
        };
        let domain: DomainCfg = parse_section("domain", take_table(&mut tree, "domain", true)?)?;
        let time: TimeCfg = parse_section("time", take_table(&mut tree, "time", true)?)?;
        let scheme: SchemeCfg = parse_section("scheme", take_table(&mut tree, "scheme", false)?)?;
        let output: OutputCfg = parse_section("output", take_table(&mut tree, "output", false)?)?;
        let fluids_v = take_table(&mut tree, "fluids", false)?;
        let toml::Value::Table(fluids_t) = fluids_v else {
            unreachable!()
        };
        let mut fluids = BTreeMap::new();
        for (fname, fv) in fluids_t {
            let prefix = format!("fluids.{fname}");
            if !matches!(fv, toml::Value::Table(_)) {
                return input_err(format!(
                    "{prefix} = {fv}: must be a table; write it as [{prefix}] with kind = \"adiabatic\", \"isothermal\" or \"dust\""
                ));
            }
            let f: FluidCfg = parse_section(&prefix, fv)?;
            fluids.insert(fname, f);
        }
        let particles: Option<ParticlesCfg> = match tree.remove("particles") {
            None => None,
            Some(v @ toml::Value::Table(_)) => Some(parse_section("particles", v)?),
            Some(v) => return input_err(format!("particles = {v}: must be a table [particles]")),
        };
        let mhd: Option<MhdCfg> = match tree.remove("mhd") {
            None => None,
            Some(v @ toml::Value::Table(_)) => Some(parse_section("mhd", v)?),
            Some(v) => return input_err(format!("mhd = {v}: must be a table [mhd]")),
        };
        let units: Option<UnitsCfg> = match tree.remove("units") {
            None => None,
            Some(v @ toml::Value::Table(_)) => Some(parse_section("units", v)?),
            Some(v) => return input_err(format!("units = {v}: must be a table [units]")),
        };
        let shearing_box: Option<ShearingBoxCfg> = match tree.remove("shearing_box") {
            None => None,
            Some(v @ toml::Value::Table(_)) => Some(parse_section("shearing_box", v)?),
            Some(v) => return input_err(format!("shearing_box = {v}: must be a table [shearing_box]")),
        };
        let balance: BalanceCfg = parse_section("balance", take_table(&mut tree, "balance", false)?)?;
        let mut cfg = Config {
            balance,
            mhd,
            units,
            shearing_box,
            problem: ProblemSection { name, params: problem },
            domain,
            time,
            scheme,
            fluids,
            output,
            particles,
            identity,
        };
        cfg.resolve_stopping_time()?;
        cfg.validate()?;
        limits::check(&whole, &cfg)?;
        Ok(cfg)
    }

    /// Steps between the checks of the load balance (0: none): `balance.every`, by default
    /// 10 with particles (their work follows them) and 0 without (every block costs the
    /// same).
    pub fn balance_every(&self) -> u64 {
        self.balance
            .every
            .unwrap_or(if self.particles.is_some() { 10 } else { 0 })
    }

    /// `balance.tolerance` (default 0.1).
    pub fn balance_tolerance(&self) -> f64 {
        self.balance.tolerance.unwrap_or(0.1)
    }

    /// The number of dimensions listed in `domain.n`.
    pub fn ndim(&self) -> usize {
        self.domain.n.len()
    }

    /// Whether the ionized fluid and the field take the unsplit step (`mhd.flux = "hlld"`).
    pub fn unsplit_mhd(&self) -> bool {
        self.mhd.as_ref().is_some_and(|m| m.flux == MhdFlux::Hlld)
    }

    /// The largest Courant number the scheme is stable at: 0.5 for the unsplit step in 2D
    /// and 3D (Stone & Gardiner 2009), 1 for it in 1D and for the split sweeps.
    pub fn courant_limit(&self) -> f64 {
        let active = self.domain.n.iter().filter(|&&n| n > 1).count();
        if self.unsplit_mhd() && active > 1 {
            0.5
        } else {
            1.0
        }
    }

    /// Per-dimension, per-face boundary kinds, padded to 3 dimensions (unused ones periodic).
    pub fn boundaries(&self) -> [[Boundary; 2]; 3] {
        let mut b = [[Boundary::Periodic; 2]; 3];
        for (i, s) in self.domain.boundary.iter().enumerate() {
            b[i] = match s {
                BoundarySpec::Both(k) => [*k, *k],
                BoundarySpec::Faces(f) => *f,
            };
        }
        b
    }
}

/// Deserialises a problem's own parameters from `[problem]` (minus `name`).
pub fn problem_params<T: DeserializeOwned>(params: &toml::Table) -> Result<T, RunError> {
    parse_section("problem", toml::Value::Table(params.clone()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn base() -> toml::Table {
        r#"
        [problem]
        name = "sod"
        [domain]
        n = [64]
        lo = [0.0]
        hi = [1.0]
        boundary = ["outflow"]
        [time]
        t_end = 0.2
        [fluids.gas]
        kind = "adiabatic"
        gamma = 1.4
        "#
        .parse()
        .unwrap()
    }

    #[test]
    fn parses_and_defaults() {
        let c = Config::from_tree(base()).unwrap();
        assert_eq!(c.time.cfl, 0.8);
        assert_eq!(c.scheme.limiter(), Limiter::VanLeer);
    }

    #[test]
    fn unknown_key_names_nearest() {
        let mut t = base();
        apply_override(&mut t, "domain.bocks=[2]").unwrap();
        let e = Config::from_tree(t).unwrap_err().to_string();
        assert!(e.contains("'bocks'") && e.contains("did you mean 'blocks'"), "{e}");
    }

    #[test]
    fn override_sets_values() {
        let mut t = base();
        apply_override(&mut t, "domain.n=[128]").unwrap();
        apply_override(&mut t, "time.cfl=0.5").unwrap();
        let c = Config::from_tree(t).unwrap();
        assert_eq!(c.domain.n, vec![128]);
        assert_eq!(c.time.cfl, 0.5);
    }

    #[test]
    fn bad_values() {
        for (k, frag) in [
            ("time.cfl=1.5", "time.cfl"),
            ("domain.n=[0]", "domain.n[0]"),
            ("domain.hi=[-1.0]", "domain.lo[0]"),
            ("fluids.gas.kind=\"plasma\"", "plasma"),
            ("fluids.gas.gamma=0.9", "gamma"),
            ("time.t_end=nan", "time.t_end"),
            (
                "domain.n=\"abc\"",
                "domain.n = \"abc\": wrong type (found a string); expected an array",
            ),
            (
                "time.max_steps=-1",
                "time.max_steps = -1: not allowed; expected a non-negative integer",
            ),
            (
                "scheme.limiter=\"minmd\"",
                "did you mean 'minmod'? use one of: vanleer, minmod, moncen, superbee",
            ),
            (
                "domain.boundary=[\"open\"]",
                "domain.boundary[0] = \"open\": not a boundary",
            ),
            ("domain.blocks=[3]", "use one of 1, 2, 4, 8, 16"),
        ] {
            let mut t = base();
            apply_override(&mut t, k).unwrap();
            let e = Config::from_tree(t).unwrap_err().to_string();
            assert!(e.contains(frag), "{k}: {e}");
        }
    }
}
