//! Initial conditions, one file per problem, registered by name.
//!
//! A problem reads its own keys from `[problem]` (unknown keys refused), checks that the
//! scene has the fluids it needs, and fills the interior cells of each block with conserved
//! variables. Problems never see MPI: they get a block's geometry and fill it.

use crate::config::{Config, FluidKind};
use crate::error::{input_err, RunError};
use crate::fluid::{Block, Fluid, Fluids, EN, MX, RHO};
use crate::mesh::Domain;
use crate::particles::Particle;

mod coagulation_box;
mod cpaw;
mod dust_fronts;
mod dust_in_gas;
mod dust_sine;
mod dustybox;
mod field_loop;
mod gaussian_pulse;
mod mhd_blast;
mod mhd_tube;
mod mhd_wave;
mod noh;
mod nsh;
mod orszag_tang;
mod sedov;
mod shearing_wave;
mod shu_osher;
mod sod;
mod sound_wave;
mod stratified;
mod streaming;
mod woodward_colella;

/// An initial condition.
pub trait Problem: Send {
    /// Fills the interior cells of `b` (ghosts are filled afterwards by the exchange).
    fn init_block(&self, dom: &Domain, fluids: &Fluids, b: &mut Block);

    /// Adjusts the initial particles made from `[particles.init]` (all of the domain, the
    /// same on every rank), e.g. sets their velocities. The default keeps them.
    fn init_particles(&self, _dom: &Domain, _particles: &mut Vec<Particle>) -> Result<(), RunError> {
        Ok(())
    }
}

/// Names of the registered problems.
pub const NAMES: &[&str] = &[
    "sod",
    "sound_wave",
    "sedov",
    "dust_sine",
    "dust_fronts",
    "dust_in_gas",
    "dustybox",
    "brio_wu",
    "rj2a",
    "field_loop",
    "mhd_linear_wave",
    "orszag_tang",
    "cpaw",
    "mhd_blast",
    "woodward_colella",
    "noh",
    "shu_osher",
    "gaussian_pulse",
    "coagulation_box",
    "nsh",
    "streaming_mode",
    "shearing_wave",
    "stratified",
];

/// Builds the problem the scene names, with its parameters checked.
pub fn create(cfg: &Config, fluids: &Fluids, dom: &Domain) -> Result<Box<dyn Problem>, RunError> {
    let p = &cfg.problem.params;
    Ok(match cfg.problem.name.as_str() {
        "sod" => Box::new(sod::Sod::new(p, fluids, dom)?),
        "sound_wave" => Box::new(sound_wave::SoundWave::new(p, fluids, dom)?),
        "sedov" => Box::new(sedov::Sedov::new(p, fluids, dom)?),
        "dust_sine" => Box::new(dust_sine::DustSine::new(p, fluids, dom, cfg.particles.is_some())?),
        "dust_fronts" => Box::new(dust_fronts::DustFronts::new(p, fluids, dom, cfg.particles.is_some())?),
        "dust_in_gas" => Box::new(dust_in_gas::DustInGas::new(p, fluids, dom)?),
        "dustybox" => Box::new(dustybox::DustyBox::new(p, fluids, dom)?),
        "coagulation_box" => Box::new(coagulation_box::CoagulationBox::new(p, fluids, cfg)?),
        "nsh" => Box::new(nsh::Nsh::new(p, fluids, cfg)?),
        "streaming_mode" => Box::new(streaming::StreamingMode::new(p, fluids, cfg, dom)?),
        "shearing_wave" => Box::new(shearing_wave::ShearingWave::new(p, fluids, cfg, dom)?),
        "stratified" => Box::new(stratified::Stratified::new(p, fluids, cfg, dom)?),
        "orszag_tang" => Box::new(orszag_tang::OrszagTang::new(p, fluids, dom)?),
        "mhd_linear_wave" => Box::new(mhd_wave::MhdWave::new(p, fluids, dom)?),
        "cpaw" => Box::new(cpaw::Cpaw::new(p, fluids, dom)?),
        "mhd_blast" => Box::new(mhd_blast::MhdBlast::new(p, fluids, dom)?),
        "woodward_colella" => Box::new(woodward_colella::WoodwardColella::new(p, fluids, dom)?),
        "noh" => Box::new(noh::Noh::new(p, fluids, dom)?),
        "shu_osher" => Box::new(shu_osher::ShuOsher::new(p, fluids, dom)?),
        "gaussian_pulse" => Box::new(gaussian_pulse::GaussianPulse::new(p, fluids, dom)?),
        "field_loop" => Box::new(field_loop::FieldLoop::new(p, fluids, dom)?),
        "brio_wu" | "rj2a" => Box::new(mhd_tube::MhdTube::new(&cfg.problem.name, p, fluids, dom)?),
        other => {
            let hint = match crate::config::nearest(other, NAMES.iter().copied()) {
                Some(n) => format!("; did you mean '{n}'?"),
                None => String::new(),
            };
            return input_err(format!(
                "problem.name = '{other}' is not a registered problem{hint} (registered: {})",
                NAMES.join(", ")
            ));
        }
    })
}

/// The fluid called `name`, which must exist and be of one of `kinds`.
pub fn need_fluid<'a>(
    fluids: &'a Fluids,
    problem: &str,
    name: &str,
    kinds: &[FluidKind],
) -> Result<&'a Fluid, RunError> {
    let kinds_s: Vec<String> = kinds.iter().map(|k| format!("{k:?}").to_lowercase()).collect();
    match fluids.get(name) {
        Some(f) if kinds.contains(&f.kind) => Ok(f),
        Some(f) => input_err(format!(
            "problem '{problem}' needs [fluids.{name}] of kind {}, but it is {:?}",
            kinds_s.join(" or "),
            f.kind
        )),
        None => input_err(format!(
            "problem '{problem}' needs a fluid [fluids.{name}] (kind = \"{}\")",
            kinds_s[0]
        )),
    }
}

/// The ionized fluid `gas` of an MHD problem and the first variable of the face field, which
/// must both exist.
pub fn need_ionized(fluids: &Fluids, problem: &str) -> Result<(Fluid, usize), RunError> {
    let gas = need_fluid(fluids, problem, "gas", &[FluidKind::Ionized])?.clone();
    let Some(bv) = fluids.mhd else {
        return input_err(format!(
            "problem '{problem}' needs the magnetic field: add an [mhd] table"
        ));
    };
    Ok((gas, bv))
}

/// Checks that the domain of a plane-wave problem is 1D (along x) or 2D (x-y, the wave along
/// the box diagonal); returns whether it is 2D.
pub fn line_or_diagonal(dom: &Domain, problem: &str) -> Result<bool, RunError> {
    if dom.active[2] || (dom.active[1] && !dom.active[0]) {
        return input_err(format!(
            "problem '{problem}' runs along x (1D) or the x-y diagonal (2D): give domain.n one or two entries"
        ));
    }
    Ok(dom.active[1])
}

/// Sets a block for the 2D plane wave `state` (lab-frame state at a point) whose in-plane
/// field is the uniform `b0` plus the curl of the periodic potential `az` (positions relative
/// to the domain's lower corner): [`set_2d_from_az`] with B_z from the state.
pub fn set_2d_wave(
    dom: &Domain,
    b: &mut Block,
    f: &Fluid,
    bv: usize,
    b0: [f64; 2],
    az: impl Fn(f64, f64) -> f64,
    state: impl Fn(f64, f64) -> crate::mhd::waves::Prim,
) {
    let (x0, y0) = (dom.lo[0], dom.lo[1]);
    let s = |x: f64, y: f64| {
        let p = state(x - x0, y - y0);
        (p.rho, p.v, p.p, p.b[2])
    };
    set_2d_from_az(dom, b, f, bv, b0, |x, y| az(x - x0, y - y0), s);
}

/// Sets cell `c` of `b` to the primitive state (density, velocity, pressure) of fluid `f`.
/// The pressure is ignored for dust and isothermal gas.
pub fn set_primitive(b: &mut Block, f: &Fluid, c: usize, rho: f64, v: [f64; 3], p: f64) {
    let len = b.geom.len;
    let m = v.map(|x| rho * x);
    b.u[(f.var0 + RHO) * len + c] = rho;
    for q in 0..3 {
        b.u[(f.var0 + MX + q) * len + c] = m[q];
    }
    if f.kind.has_energy() {
        // (An ionized fluid's magnetic energy is added by the problem that sets the field.)
        b.u[(f.var0 + EN) * len + c] = p / (f.gamma - 1.0) + 0.5 * (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]) / rho;
    }
}

/// Sets cell `c` of `b` to the ionized fluid `f`'s conserved state from the 1-D conserved
/// vector `u = (rho, Mx, My, Mz, E, By, Bz)` (E the total energy, magnetic included) and the
/// normal field `bx`, with the face field (variables `bv`..) taking the same values: for
/// states that vary only along x, where the y and z faces of a cell coincide with it.
pub fn set_mhd_cell(b: &mut Block, f: &Fluid, bv: usize, c: usize, u: [f64; 7], bx: f64) {
    let len = b.geom.len;
    b.u[(f.var0 + RHO) * len + c] = u[0];
    for q in 0..3 {
        b.u[(f.var0 + MX + q) * len + c] = u[1 + q];
    }
    b.u[(f.var0 + EN) * len + c] = u[4];
    b.u[bv * len + c] = bx;
    b.u[(bv + 1) * len + c] = u[5];
    b.u[(bv + 2) * len + c] = u[6];
}

/// Sets every cell of `b` (ghosts included) for a 2D state with an in-plane field made of a
/// uniform part `b0 = (Bx0, By0)` and the field of the vector potential A_z: the face field is
/// b0 plus the curl of A_z from its values at the cell corners (B_x = dA/dy on x-faces, B_y = -dA/dx on y-faces), so its discrete divergence is
/// zero to round-off; `state(x, y)` gives (rho, v, p, B_z) at a cell centre (B_z, normal to
/// the plane, lives on the cell's z-face, which in 2D is the cell itself). The total energy
/// includes the magnetic energy of the cell-centred field.
pub fn set_2d_from_az(
    dom: &Domain,
    b: &mut Block,
    f: &Fluid,
    bv: usize,
    b0: [f64; 2],
    az: impl Fn(f64, f64) -> f64,
    state: impl Fn(f64, f64) -> (f64, [f64; 3], f64, f64),
) {
    let g = b.geom.clone();
    let len = g.len;
    let (dx, dy) = (dom.dx[0], dom.dx[1]);
    for k in 0..g.nt[2] {
        for j in 0..g.nt[1] {
            for i in 0..g.nt[0] {
                let c = g.idx(i, j, k);
                let (xc, yc) = (g.x_centre(dom, 0, i), g.x_centre(dom, 1, j));
                let (xl, yl) = (xc - 0.5 * dx, yc - 0.5 * dy);
                let bx = |x: f64| b0[0] + (az(x, yl + dy) - az(x, yl)) / dy;
                let by = |y: f64| b0[1] - (az(xl + dx, y) - az(xl, y)) / dx;
                b.u[bv * len + c] = bx(xl);
                b.u[(bv + 1) * len + c] = by(yl);
                let (rho, v, p, bz) = state(xc, yc);
                b.u[(bv + 2) * len + c] = bz;
                let bc = [0.5 * (bx(xl) + bx(xl + dx)), 0.5 * (by(yl) + by(yl + dy)), bz];
                b.u[(f.var0 + RHO) * len + c] = rho;
                for q in 0..3 {
                    b.u[(f.var0 + MX + q) * len + c] = rho * v[q];
                }
                b.u[(f.var0 + EN) * len + c] = p / (f.gamma - 1.0)
                    + 0.5 * rho * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
                    + 0.5 * (bc[0] * bc[0] + bc[1] * bc[1] + bc[2] * bc[2]);
            }
        }
    }
}

/// Parses a direction key ("x", "y", "z") into an axis index, checking it is in the domain.
pub fn axis(key: &str, value: &str, dom: &Domain) -> Result<usize, RunError> {
    let d = match value {
        "x" => 0,
        "y" => 1,
        "z" => 2,
        _ => return input_err(format!("problem.{key} = '{value}': must be \"x\", \"y\" or \"z\"")),
    };
    if !dom.active[d] {
        return input_err(format!(
            "problem.{key} = '{value}': the domain has only one cell along {value}; give domain.n more cells there"
        ));
    }
    Ok(d)
}
