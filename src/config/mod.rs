//! The problem file (`problem.toml`): schema, `--set` overrides and validation.
//!
//! The file is read into a TOML tree, the `--set KEY=VALUE` overrides are applied to the
//! tree, and the tree is then deserialised into typed sections with unknown keys refused.
//! Every rejection is a [`RunError::Input`] naming the key, the value and what is allowed.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::Deserialize;

use crate::error::{input_err, RunError};
use crate::mesh::Boundary;
use crate::particles::init::InitCfg;
use crate::particles::{DragLaw, Kernel};
use crate::rtvd::Limiter;

pub mod limits;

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
    /// What makes the scene's physics: the problem file's tree without `[time]`,
    /// `[output]`, `[scheme]` and `domain.blocks` (which a continued run may change). A
    /// restart file records it, and continuing a run needs the same.
    pub identity: toml::Table,
}

/// `[particles]`: dust as particles.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParticlesCfg {
    /// Particle–mesh kernel for the gas quantities at the particles.
    #[serde(default)]
    pub kernel: Kernel,
    /// Stopping-time law of the aerodynamic drag.
    #[serde(default)]
    pub drag: DragLaw,
    /// Constant stopping time (drag = "constant").
    #[serde(default)]
    pub stopping_time: Option<f64>,
    /// Grain radius (drag = "epstein").
    #[serde(default)]
    pub grain_size: Option<f64>,
    /// Grain material density (drag = "epstein").
    #[serde(default)]
    pub grain_density: Option<f64>,
    /// The fluid the drag couples to (default: "gas").
    #[serde(default)]
    pub gas: Option<String>,
    /// Whether the gas feels the drag too (momentum conserved).
    #[serde(default)]
    pub backreaction: bool,
    /// Constant external acceleration, one entry per dimension.
    #[serde(default)]
    pub acceleration: Option<Vec<f64>>,
    /// No particle moves more than this fraction of a cell per step.
    #[serde(default = "default_cell_fraction")]
    pub max_cell_fraction: f64,
    /// Initial particles.
    #[serde(default)]
    pub init: InitCfg,
    /// Hit-and-stick collisions.
    #[serde(default)]
    pub sticking: StickingCfg,
}

fn default_cell_fraction() -> f64 {
    0.5
}

/// The sticking variants.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum StickingMode {
    /// No collisions.
    #[default]
    None,
    /// Particles in the same grid cell stick.
    Cell,
    /// Particles closer than the sticking radius stick.
    Radius,
}

/// `[particles.sticking]`.
#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct StickingCfg {
    /// Which variant.
    #[serde(default)]
    pub mode: StickingMode,
    /// Sticking radius in length units (default: one cell width).
    #[serde(default)]
    pub radius: Option<f64>,
    /// Sticking radius in cells (of the smallest cell width), instead of `radius`.
    #[serde(default)]
    pub radius_cells: Option<f64>,
}

impl StickingCfg {
    /// The sticking radius in length units for cells of widths `dx` (active dimensions).
    pub fn radius_in(&self, dx_min: f64) -> f64 {
        match (self.radius, self.radius_cells) {
            (Some(r), _) => r,
            (None, Some(c)) => c * dx_min,
            (None, None) => dx_min,
        }
    }
}

/// `[problem]`: `name` chooses the initial condition; the other keys are that problem's
/// parameters, validated by the problem itself.
#[derive(Debug, Clone)]
pub struct ProblemSection {
    /// Registered name of the initial condition (`"sod"`, `"dust_sine"`, ...).
    pub name: String,
    /// The problem's own keys (everything but `name`).
    pub params: toml::Table,
}

/// One boundary entry: the same kind on both faces, or `[low, high]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum BoundarySpec {
    /// The same kind on both faces of the dimension.
    Both(Boundary),
    /// `[low_face, high_face]`.
    Faces([Boundary; 2]),
}

/// `[domain]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DomainCfg {
    /// Cells per dimension, 1 to 3 entries.
    pub n: Vec<usize>,
    /// Low corner of the domain (length units), same length as `n`.
    pub lo: Vec<f64>,
    /// High corner of the domain, same length as `n`.
    pub hi: Vec<f64>,
    /// Per dimension: `"periodic"`, `"outflow"`, `"reflecting"`, or `[low, high]`.
    pub boundary: Vec<BoundarySpec>,
    /// Blocks per dimension (optional; chosen from the rank count when absent).
    #[serde(default)]
    pub blocks: Option<Vec<usize>>,
}

/// `[time]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeCfg {
    /// Simulated end time.
    pub t_end: f64,
    /// Courant number, in (0, 1].
    #[serde(default = "default_cfl")]
    pub cfl: f64,
    /// Step cap: the run stops (with a final output) after this many steps.
    #[serde(default = "default_max_steps")]
    pub max_steps: u64,
    /// Wall-clock limit of the run, `"HH:MM:SS"` (or `"MM:SS"`, or seconds as a number):
    /// before it is reached the run writes a checkpoint and stops (exit 0).
    #[serde(default)]
    pub wall_limit: Option<WallLimit>,
    /// How many times one step may be redone with a smaller dt (after it made a density or
    /// pressure non-positive, a value non-finite, or exceeded `cfl_max`) before the run
    /// stops with a numerical failure. 0 turns the redo off (and the per-step state copy
    /// it needs).
    #[serde(default = "default_max_retries")]
    pub max_retries: u32,
    /// Largest Courant number a finished step may have reached (measured on its end state):
    /// beyond it the step is redone with a smaller dt.
    #[serde(default = "default_cfl_max")]
    pub cfl_max: f64,
}

/// `time.wall_limit`, in seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallLimit(pub f64);

impl<'de> Deserialize<'de> for WallLimit {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            S(String),
            I(i64),
            F(f64),
        }
        let bad = |v: String| {
            serde::de::Error::custom(format!(
                "time.wall_limit = {v}: give the wall-clock limit as \"HH:MM:SS\" (e.g. \"23:50:00\") or seconds > 0"
            ))
        };
        match Raw::deserialize(d)? {
            Raw::I(i) if i > 0 => Ok(WallLimit(i as f64)),
            Raw::F(f) if f.is_finite() && f > 0.0 => Ok(WallLimit(f)),
            Raw::I(i) => Err(bad(i.to_string())),
            Raw::F(f) => Err(bad(f.to_string())),
            Raw::S(s) => parse_hms(&s).map(WallLimit).ok_or_else(|| bad(format!("{s:?}"))),
        }
    }
}

/// Seconds of `"HH:MM:SS"`, `"MM:SS"` or `"SS"` (minutes and seconds below 60 after the
/// first field; the last field may have a fraction).
pub fn parse_hms(s: &str) -> Option<f64> {
    let parts: Vec<&str> = s.trim().split(':').collect();
    if parts.is_empty() || parts.len() > 3 || parts.iter().any(|p| p.is_empty()) {
        return None;
    }
    let mut total = 0.0;
    for (i, p) in parts.iter().enumerate() {
        let last = i + 1 == parts.len();
        let v: f64 = if last {
            p.parse().ok().filter(|v: &f64| v.is_finite())?
        } else {
            p.parse::<u64>().ok()? as f64
        };
        if v < 0.0 || (i > 0 && v >= 60.0) {
            return None;
        }
        total = total * 60.0 + v;
    }
    (total > 0.0).then_some(total)
}

fn default_max_retries() -> u32 {
    4
}
fn default_cfl_max() -> f64 {
    1.0
}

fn default_cfl() -> f64 {
    0.8
}
fn default_max_steps() -> u64 {
    u64::MAX
}

/// `[scheme]`: options of the RTVD solver.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SchemeCfg {
    /// Flux limiter of the second-order correction.
    #[serde(default)]
    pub limiter: Limiter,
}

impl Default for SchemeCfg {
    fn default() -> Self {
        SchemeCfg {
            limiter: Limiter::VanLeer,
        }
    }
}

/// The kinds of fluid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FluidKind {
    /// Ideal gas with adiabatic index `gamma`: density, momentum, total energy.
    Adiabatic,
    /// Isothermal gas with constant `sound_speed`: density and momentum.
    Isothermal,
    /// Pressureless dust: density and momentum.
    Dust,
    /// Ideal gas that carries the magnetic field of `[mhd]` (adiabatic index `gamma`):
    /// density, momentum, total energy (thermal, kinetic and magnetic).
    Ionized,
}

impl FluidKind {
    /// Whether the fluid has a total energy variable and an adiabatic index.
    pub fn has_energy(self) -> bool {
        matches!(self, FluidKind::Adiabatic | FluidKind::Ionized)
    }
}

/// `[mhd]`: the magnetic field (face-centred, constrained transport), felt by the fluid of
/// kind "ionized". The initial field comes from the problem.
#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct MhdCfg {
    /// The interface flux of the ionized fluid's sweeps.
    #[serde(default)]
    pub flux: MhdFlux,
}

/// `[mhd] flux`: how the ionized fluid's sweeps compute their fluxes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum MhdFlux {
    /// The RTVD kernel, the fast speed as freezing speed (the default).
    #[default]
    Rtvd,
    /// MUSCL–Hancock with the HLLD Riemann solver ([`crate::mhd::hlld`]).
    Hlld,
}

/// `[fluids.<name>]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FluidCfg {
    /// `"adiabatic"`, `"isothermal"` or `"dust"`.
    pub kind: FluidKind,
    /// Adiabatic index (adiabatic only), > 1.
    #[serde(default)]
    pub gamma: Option<f64>,
    /// Isothermal sound speed (isothermal only), > 0.
    #[serde(default)]
    pub sound_speed: Option<f64>,
    /// Density floor; 0 (default) disables it. Each use is counted and reported.
    #[serde(default)]
    pub density_floor: f64,
    /// Pressure floor (adiabatic only); 0 (default) disables it.
    #[serde(default)]
    pub pressure_floor: f64,
    /// Smoothing of the freezing speed, `c = c_s + sqrt(v^2 + (s c_s)^2)`, in units of the
    /// sound speed. It removes the kink of |v| where v changes sign, which costs the scheme
    /// its second order on smooth flows. 0 gives Piernik's plain `|v| + c_s`. No effect on
    /// dust (c_s = 0).
    #[serde(default = "default_freezing_smooth")]
    pub freezing_smooth: f64,
}

fn default_freezing_smooth() -> f64 {
    0.1
}

/// How often to write outputs.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputCfg {
    /// Output folder.
    #[serde(default = "default_dir")]
    pub dir: PathBuf,
    /// Base name of the files (default: the problem name).
    #[serde(default)]
    pub name: Option<String>,
    /// Write every `dt` of simulated time.
    #[serde(default)]
    pub dt: Option<f64>,
    /// Write every N steps (1 = every step).
    #[serde(default)]
    pub every: Option<u64>,
    /// Restart-file (checkpoint) cadence in simulated time: a checkpoint is written after the
    /// first step that reaches each multiple (the steps are not shortened for it).
    #[serde(default)]
    pub checkpoint_dt: Option<f64>,
}

fn default_dir() -> PathBuf {
    PathBuf::from("out")
}

impl OutputCfg {
    /// The base name of output files.
    pub fn base_name<'a>(&'a self, problem: &'a str) -> &'a str {
        self.name.as_deref().unwrap_or(problem)
    }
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
        for k in ["time", "output", "scheme"] {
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
        let cfg = Config {
            mhd,
            problem: ProblemSection { name, params: problem },
            domain,
            time,
            scheme,
            fluids,
            output,
            particles,
            identity,
        };
        cfg.validate()?;
        limits::check(&whole, &cfg)?;
        Ok(cfg)
    }

    fn validate(&self) -> Result<(), RunError> {
        let d = &self.domain;
        let nd = d.n.len();
        if !(1..=3).contains(&nd) {
            return input_err(format!(
                "domain.n = {:?}: give 1 to 3 entries (cells per dimension)",
                d.n
            ));
        }
        for (i, &n) in d.n.iter().enumerate() {
            if n < 1 {
                return input_err(format!("domain.n[{i}] = {n}: cells per dimension must be >= 1"));
            }
            if n > 1 << 20 {
                return input_err(format!("domain.n[{i}] = {n}: more than 2^20 cells in one dimension"));
            }
        }
        let cells: f64 = d.n.iter().map(|&n| n as f64).product();
        if cells > 2e10 {
            return input_err(format!(
                "domain.n = {:?}: {cells:.3e} cells would need about {:.0} GiB; reduce the resolution",
                d.n,
                cells * 8.0 * 12.0 / (1u64 << 30) as f64
            ));
        }
        for (key, v) in [("lo", &d.lo), ("hi", &d.hi)] {
            if v.len() != nd {
                return input_err(format!(
                    "domain.{key} has {} entries but domain.n has {nd}: give one per dimension",
                    v.len()
                ));
            }
            if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
                return input_err(format!("domain.{key}[{i}] = {x}: must be a finite number"));
            }
        }
        for i in 0..nd {
            if d.lo[i] >= d.hi[i] {
                return input_err(format!(
                    "domain.lo[{i}] = {} is not below domain.hi[{i}] = {}: lo must be < hi",
                    d.lo[i], d.hi[i]
                ));
            }
        }
        if d.boundary.len() != nd {
            return input_err(format!(
                "domain.boundary has {} entries but domain.n has {nd}: give one per dimension",
                d.boundary.len()
            ));
        }
        for (i, b) in d.boundary.iter().enumerate() {
            if let BoundarySpec::Faces([a, b]) = b {
                if (*a == Boundary::Periodic) != (*b == Boundary::Periodic) {
                    return input_err(format!(
                        "domain.boundary[{i}]: periodic must be set on both faces of a dimension"
                    ));
                }
            }
        }
        if let Some(b) = &d.blocks {
            if b.len() != nd {
                return input_err(format!(
                    "domain.blocks has {} entries but domain.n has {nd}: give one per dimension",
                    b.len()
                ));
            }
            for i in 0..nd {
                if b[i] < 1 || !d.n[i].is_multiple_of(b[i]) {
                    let ok: Vec<String> = (1..=d.n[i])
                        .filter(|&k| d.n[i].is_multiple_of(k) && (d.n[i] == 1 || d.n[i] / k >= crate::mesh::NG))
                        .map(|k| k.to_string())
                        .collect();
                    return input_err(format!(
                        "domain.blocks[{i}] = {}: must divide domain.n[{i}] = {} into blocks of at least {} cells; use one of {}",
                        b[i],
                        d.n[i],
                        crate::mesh::NG,
                        ok.join(", ")
                    ));
                }
                let bs = d.n[i] / b[i];
                if d.n[i] > 1 && bs < crate::mesh::NG {
                    return input_err(format!(
                        "domain.blocks[{i}] = {}: blocks of {bs} cells are thinner than the {} ghost cells the scheme needs; use at most {} blocks",
                        b[i],
                        crate::mesh::NG,
                        d.n[i] / crate::mesh::NG
                    ));
                }
            }
        }
        let t = &self.time;
        if !(t.t_end.is_finite() && t.t_end > 0.0) {
            return input_err(format!("time.t_end = {}: must be a finite number > 0", t.t_end));
        }
        if !(t.cfl > 0.0 && t.cfl <= 1.0) {
            return input_err(format!("time.cfl = {}: the Courant number must be in (0, 1]", t.cfl));
        }
        if t.max_steps < 1 {
            return input_err("time.max_steps = 0: must be >= 1");
        }
        if !(t.cfl_max >= t.cfl && t.cfl_max <= 1.0) {
            return input_err(format!(
                "time.cfl_max = {}: must be in [time.cfl, 1] = [{}, 1] (the largest Courant number a step may reach)",
                t.cfl_max, t.cfl
            ));
        }
        if t.max_retries > 30 {
            return input_err(format!(
                "time.max_retries = {}: at most 30 (each retry halves dt at least)",
                t.max_retries
            ));
        }
        let o = &self.output;
        if let Some(dt) = o.dt {
            if !(dt.is_finite() && dt > 0.0) {
                return input_err(format!("output.dt = {dt}: must be a finite number > 0"));
            }
        }
        if let Some(e) = o.every {
            if e < 1 {
                return input_err("output.every = 0: must be >= 1 (1 writes every step)");
            }
        }
        if let Some(c) = o.checkpoint_dt {
            if !(c.is_finite() && c > 0.0) {
                return input_err(format!("output.checkpoint_dt = {c}: must be a finite number > 0"));
            }
        }
        if o.dir.as_os_str().is_empty() {
            return input_err("output.dir is empty: give a folder name");
        }
        if let Some(n) = &o.name {
            if n.is_empty() || n.contains('/') || n.contains('\\') || n.starts_with('.') {
                return input_err(format!(
                    "output.name = '{n}': must be a plain file-name stem (no '/', not starting with '.')"
                ));
            }
        }
        for (name, f) in &self.fluids {
            let key = format!("fluids.{name}");
            if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                return input_err(format!("[{key}]: fluid names may contain only letters, digits and '_'"));
            }
            match f.kind {
                FluidKind::Adiabatic | FluidKind::Ionized => match f.gamma {
                    Some(g) if g.is_finite() && g > 1.0 => {}
                    Some(g) => return input_err(format!("{key}.gamma = {g}: must be > 1")),
                    None => {
                        return input_err(format!(
                            "{key}.gamma is missing: kind = \"{}\" needs the adiabatic index; add e.g. gamma = 1.4 (or 1.6666666666666667) to [{key}]",
                            format!("{:?}", f.kind).to_lowercase()
                        ))
                    }
                },
                _ => {
                    if f.gamma.is_some() {
                        return input_err(format!(
                            "{key}.gamma is only for kind = \"adiabatic\" or \"ionized\" (this fluid is {:?})",
                            f.kind
                        ));
                    }
                }
            }
            match f.kind {
                FluidKind::Isothermal => match f.sound_speed {
                    Some(c) if c.is_finite() && c > 0.0 => {}
                    Some(c) => return input_err(format!("{key}.sound_speed = {c}: must be > 0")),
                    None => {
                        return input_err(format!(
                            "{key}.sound_speed is missing: kind = \"isothermal\" needs the sound speed; add e.g. sound_speed = 1.0 to [{key}]"
                        ))
                    }
                },
                _ => {
                    if f.sound_speed.is_some() {
                        return input_err(format!("{key}.sound_speed is only for kind = \"isothermal\""));
                    }
                }
            }
            if !(f.density_floor.is_finite() && f.density_floor >= 0.0) {
                return input_err(format!("{key}.density_floor = {}: must be >= 0", f.density_floor));
            }
            if !(f.pressure_floor.is_finite() && f.pressure_floor >= 0.0) {
                return input_err(format!("{key}.pressure_floor = {}: must be >= 0", f.pressure_floor));
            }
            if f.pressure_floor > 0.0 && !f.kind.has_energy() {
                return input_err(format!(
                    "{key}.pressure_floor is only for kind = \"adiabatic\" or \"ionized\""
                ));
            }
            if !(f.freezing_smooth.is_finite() && (0.0..=10.0).contains(&f.freezing_smooth)) {
                return input_err(format!(
                    "{key}.freezing_smooth = {}: must be in [0, 10]",
                    f.freezing_smooth
                ));
            }
        }
        let ionized: Vec<&String> = self
            .fluids
            .iter()
            .filter(|(_, f)| f.kind == FluidKind::Ionized)
            .map(|(n, _)| n)
            .collect();
        match (&self.mhd, ionized.len()) {
            (None, 0) | (Some(_), 1) => {}
            (None, _) => {
                return input_err(format!(
                    "[fluids.{}] is of kind \"ionized\", which needs the magnetic field: add an [mhd] table",
                    ionized[0]
                ))
            }
            (Some(_), 0) => {
                return input_err(
                    "[mhd] needs a fluid of kind = \"ionized\" to carry the field (e.g. [fluids.gas] kind = \"ionized\", gamma = 1.6666666666666667)",
                )
            }
            (Some(_), _) => {
                return input_err(format!(
                    "[mhd]: only one fluid may be of kind \"ionized\" (found {})",
                    ionized.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(", ")
                ))
            }
        }
        if self.mhd.is_some() && self.boundaries().iter().flatten().any(|b| *b == Boundary::Reflecting) {
            return input_err(
                "domain.boundary: reflecting faces are not available with [mhd] in this version; use \"periodic\" or \"outflow\"",
            );
        }
        if let Some(m) = &self.mhd {
            let active = self.domain.n.iter().filter(|&&n| n > 1).count();
            if m.flux == MhdFlux::Hlld && active > 1 {
                return input_err(format!(
                    "mhd.flux = \"hlld\" is for one-dimensional runs (domain.n = {:?} has {active} dimensions of more than one cell): in two and three dimensions the HLLD sweeps with the constrained-transport field steps lose the pressure's positivity (Orszag-Tang vortex); use mhd.flux = \"rtvd\" (the default)",
                    self.domain.n
                ));
            }
        }
        if self.fluids.is_empty() && self.particles.is_none() {
            return input_err("no fluid and no particles: add a [fluids.<name>] table (e.g. [fluids.gas] kind = \"adiabatic\") or a [particles] table");
        }
        if let Some(p) = &self.particles {
            self.validate_particles(p)?;
        }
        Ok(())
    }

    fn validate_particles(&self, p: &ParticlesCfg) -> Result<(), RunError> {
        let nd = self.domain.n.len();
        let pos = |k: &str, v: Option<f64>| -> Result<f64, RunError> {
            match v {
                Some(x) if x.is_finite() && x > 0.0 => Ok(x),
                Some(x) => input_err(format!("particles.{k} = {x}: must be a finite number > 0")),
                None => input_err(format!("particles.{k} is required for drag = \"{:?}\"", p.drag).to_lowercase()),
            }
        };
        match p.drag {
            DragLaw::None => {
                if p.backreaction {
                    return input_err(
                        "particles.backreaction = true needs a drag law (particles.drag = \"constant\" or \"epstein\")",
                    );
                }
            }
            DragLaw::Constant => {
                pos("stopping_time", p.stopping_time)?;
            }
            DragLaw::Epstein => {
                pos("grain_size", p.grain_size)?;
                pos("grain_density", p.grain_density)?;
            }
        }
        if p.drag != DragLaw::None {
            let gas = p.gas.as_deref().unwrap_or("gas");
            match self.fluids.get(gas) {
                Some(f) if f.kind != FluidKind::Dust => {}
                Some(_) => {
                    return input_err(format!(
                        "particles.gas = \"{gas}\": the drag needs a gas fluid (adiabatic or isothermal), not dust"
                    ))
                }
                None => {
                    return input_err(format!(
                        "particles.drag needs the gas fluid [fluids.{gas}]; add it or name another with particles.gas"
                    ))
                }
            }
        } else if p.gas.is_some() {
            return input_err("particles.gas is only used with a drag law (particles.drag)");
        }
        if let Some(a) = &p.acceleration {
            if a.len() != nd || !a.iter().all(|x| x.is_finite()) {
                return input_err(format!(
                    "particles.acceleration = {a:?}: give {nd} finite numbers (one per dimension)"
                ));
            }
        }
        if !(p.max_cell_fraction > 0.0 && p.max_cell_fraction <= 1.0) {
            return input_err(format!(
                "particles.max_cell_fraction = {}: must be in (0, 1]",
                p.max_cell_fraction
            ));
        }
        let st = &p.sticking;
        for (key, v) in [("radius", st.radius), ("radius_cells", st.radius_cells)] {
            if let Some(r) = v {
                if !(r.is_finite() && r > 0.0) {
                    return input_err(format!("particles.sticking.{key} = {r}: must be a finite number > 0"));
                }
            }
        }
        if st.radius.is_some() && st.radius_cells.is_some() {
            return input_err(
                "particles.sticking: give either radius (length units) or radius_cells (cells), not both",
            );
        }
        if st.mode == StickingMode::Radius {
            let dx_min = (0..nd)
                .filter(|&d| self.domain.n[d] > 1)
                .map(|d| (self.domain.hi[d] - self.domain.lo[d]) / self.domain.n[d] as f64)
                .fold(f64::INFINITY, f64::min);
            let r = st.radius_in(dx_min);
            for d in (0..nd).filter(|&d| self.domain.n[d] > 1) {
                let l = self.domain.hi[d] - self.domain.lo[d];
                if r >= 0.25 * l {
                    return input_err(format!(
                        "particles.sticking.radius = {r}: must be below a quarter of the domain length {l} along dimension {d}"
                    ));
                }
            }
        }
        Ok(())
    }

    /// The number of dimensions listed in `domain.n`.
    pub fn ndim(&self) -> usize {
        self.domain.n.len()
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
        assert_eq!(c.scheme.limiter, Limiter::VanLeer);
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
