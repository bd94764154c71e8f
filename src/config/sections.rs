//! The tables of the problem file other than `[particles]`: `[problem]`, `[domain]`,
//! `[time]`, `[scheme]`, `[fluids.<name>]`, `[mhd]`, `[output]`, as typed sections with
//! their defaults.

use std::path::PathBuf;

use serde::Deserialize;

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

/// The kind of a domain face.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Boundary {
    /// The opposite face is the neighbour.
    Periodic,
    /// Zero-gradient: ghosts copy the last interior cell.
    Outflow,
    /// Mirror: ghosts mirror the interior, with the normal vector components negated.
    Reflecting,
}

impl Boundary {
    /// The GDF code of a boundary kind (0 periodic, 1 outflow, 2 reflecting).
    pub fn gdf_code(self) -> i32 {
        match self {
            Boundary::Periodic => 0,
            Boundary::Outflow => 1,
            Boundary::Reflecting => 2,
        }
    }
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

/// `[scheme]`: the solver of the gas fluids' sweeps.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SchemeCfg {
    /// Flux limiter of the second-order correction (RTVD) or of the reconstructed slopes
    /// (HLLC); when not given, [`SchemeCfg::limiter`] is the flux's default.
    #[serde(default, rename = "limiter")]
    pub limiter_key: Option<Limiter>,
    /// The flux of the adiabatic and isothermal gases' sweeps.
    #[serde(default)]
    pub flux: GasFlux,
    /// The reconstruction of the HLLC sweeps.
    #[serde(default)]
    pub reconstruction: Reconstruction,
}

impl Default for SchemeCfg {
    fn default() -> Self {
        SchemeCfg {
            limiter_key: None,
            flux: GasFlux::Rtvd,
            reconstruction: Reconstruction::Plm,
        }
    }
}

impl SchemeCfg {
    /// The limiter: `scheme.limiter`, or the flux's default: van Leer for RTVD (Piernik's
    /// choice), monotonised central for HLLC (its slopes are those of the primitive
    /// variables, where the steeper limiter halves the smearing of contacts; see
    /// docs/physics.md).
    pub fn limiter(&self) -> Limiter {
        self.limiter_key.unwrap_or(match self.flux {
            GasFlux::Rtvd => Limiter::VanLeer,
            GasFlux::Hllc => Limiter::Moncen,
        })
    }
}

/// `scheme.flux`: how the gas fluids' sweeps compute their fluxes. The pressureless dust
/// fluid always takes the RTVD kernel, and the ionized fluid the flux of `mhd.flux`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum GasFlux {
    /// The Relaxing TVD kernel (the default).
    #[default]
    Rtvd,
    /// MUSCL–Hancock with the HLLC Riemann solver (the `godunov` module).
    Hllc,
}

impl GasFlux {
    /// Name as written in the problem file.
    pub fn name(self) -> &'static str {
        match self {
            GasFlux::Rtvd => "rtvd",
            GasFlux::Hllc => "hllc",
        }
    }
}

/// `scheme.reconstruction`: the face states of the HLLC sweeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Reconstruction {
    /// Piecewise linear primitive variables, slopes limited with `scheme.limiter`.
    #[default]
    Plm,
}

/// Flux limiter of the second-order correction. `lim(a, b)` is the limited difference (the
/// face value is the cell value plus half of it); all are zero when a and b differ in sign.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Limiter {
    /// van Leer: 2ab/(a+b) (the default).
    #[default]
    #[serde(rename = "vanleer")]
    VanLeer,
    /// minmod: the smaller of the two.
    Minmod,
    /// Monotonised central: min(2|a|, 2|b|, |a+b|/2).
    Moncen,
    /// superbee: max(min(2|a|,|b|), min(|a|,2|b|)).
    Superbee,
}

impl Limiter {
    /// Name as written in the problem file.
    pub fn name(self) -> &'static str {
        match self {
            Limiter::VanLeer => "vanleer",
            Limiter::Minmod => "minmod",
            Limiter::Moncen => "moncen",
            Limiter::Superbee => "superbee",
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

/// `[units]`: what the code's units are in cgs, and the gas's mean molecular weight. Only
/// what needs physical constants uses them (the physical coagulation kernel: the Brownian
/// motion's k_B T = mu m_H c_s^2 and the molecular viscosity of the turbulence's Reynolds
/// number); every other key of the problem file stays in code units.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UnitsCfg {
    /// The code's length unit in cm.
    pub length_cm: f64,
    /// The code's mass unit in g.
    pub mass_g: f64,
    /// The code's time unit in s.
    pub time_s: f64,
    /// The gas's mean molecular weight (default 2.34, molecular hydrogen and helium).
    #[serde(default = "default_mu")]
    pub mu: f64,
}

fn default_mu() -> f64 {
    2.34
}

/// The mass of a hydrogen atom in g.
pub const M_H_G: f64 = 1.673_532_8e-24;
/// The collision cross-section of a hydrogen molecule in cm^2 (the mean free path of the gas
/// is mu m_H / (rho_g sigma)).
pub const SIGMA_H2_CM2: f64 = 2e-15;

impl UnitsCfg {
    /// The code's velocity unit in cm/s.
    pub fn velocity_cms(&self) -> f64 {
        self.length_cm / self.time_s
    }

    /// The code's density unit in g/cm^3.
    pub fn density_gcc(&self) -> f64 {
        self.mass_g / self.length_cm.powi(3)
    }

    /// The mean mass of a gas molecule, mu m_H, in code mass units.
    pub fn mu_mh(&self) -> f64 {
        self.mu * M_H_G / self.mass_g
    }

    /// The molecular cross-section [`SIGMA_H2_CM2`] in code units.
    pub fn sigma_mol(&self) -> f64 {
        SIGMA_H2_CM2 / (self.length_cm * self.length_cm)
    }
}

/// `[mhd] flux`: how the ionized fluid's sweeps compute their fluxes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum MhdFlux {
    /// The RTVD kernel, the fast speed as freezing speed (the default).
    #[default]
    Rtvd,
    /// The unsplit VL2 step with the HLLD Riemann solver (`mhd::unsplit`, `mhd::hlld`).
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

/// `[balance]`: the blocks moved between ranks as the run goes, to follow the work.
///
/// Every `every` steps the ranks compare their work (compute seconds, exchanges excluded)
/// since the last check, in the fluid's and the particles' phase; when the sum of the
/// slowest ranks' exceeds the mean by more than `tolerance` (a fraction), each block's cost
/// is modelled from the measured rates (seconds per cell update and per particle step, and
/// the block's own coagulation seconds), the Hilbert curve is cut anew
/// ([`crate::mesh::balance::place_phased`]), and the blocks whose owner changes move if the
/// new placement is predicted to be better by at least half the tolerance.
#[derive(Debug, Clone, Copy, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct BalanceCfg {
    /// Steps between checks (0: never; default 10 with particles, 0 without).
    #[serde(default)]
    pub every: Option<u64>,
    /// The excess of the slowest ranks' work (summed over the phases) over the mean that
    /// makes a check move blocks (default 0.1: above 1.1).
    #[serde(default)]
    pub tolerance: Option<f64>,
}

/// `[shearing_box]`: a local patch of a disk in the frame rotating at Ω at a reference radius
/// (Hill's approximation): x radial, y azimuthal, z vertical. Velocities are evolved and
/// written relative to the background shear flow −qΩx ŷ.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShearingBoxCfg {
    /// The frame's angular velocity Ω (code units: 1/time).
    pub omega: f64,
    /// The shear parameter q = −d ln Ω / d ln r (1.5 for a Keplerian disk).
    #[serde(default = "default_q")]
    pub q: f64,
    /// η v_K, the amount by which the global radial pressure gradient makes the gas orbit
    /// slower than Keplerian (a velocity); it enters as the constant outward force 2ηv_KΩ
    /// per unit mass on the gas.
    #[serde(default)]
    pub eta_vk: f64,
    /// The star's vertical gravity g_z = −Ω² z on gas and particles (stratified runs).
    #[serde(default)]
    pub vertical_gravity: bool,
    /// With vertical gravity: keep the isothermal gas's hydrostatic balance to round-off by
    /// subtracting each step's residual of the hydrostatic column (default true).
    #[serde(default = "yes")]
    pub balanced: bool,
}

fn yes() -> bool {
    true
}

fn default_q() -> f64 {
    1.5
}
