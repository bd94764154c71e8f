//! A small-amplitude sound wave travelling along x (or along the diagonal of a 2D/3D box):
//! rho = rho0 (1 + A sin k.x), v = A c_s sin(k.x) along k, p = p0 + c_s^2 (rho - rho0). On a
//! periodic box with t_end = L / c_s it returns to its initial state.

use serde::Deserialize;

use super::{need_fluid, set_primitive, Problem};
use crate::config::{problem_params, FluidKind};
use crate::error::{input_err, RunError};
use crate::fluid::{Block, Fluid, Fluids};
use crate::mesh::Domain;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Params {
    /// Relative amplitude of the density perturbation.
    #[serde(default = "amp")]
    amplitude: f64,
    /// Background density.
    #[serde(default = "one")]
    rho0: f64,
    /// Background sound speed (adiabatic: sets p0 = rho0 c_s^2 / gamma).
    #[serde(default = "one")]
    cs: f64,
    /// "x" (default) or "diagonal" (one wavelength across the box along each axis).
    #[serde(default = "dir")]
    direction: String,
}

fn amp() -> f64 {
    1e-6
}
fn one() -> f64 {
    1.0
}
fn dir() -> String {
    "x".into()
}

/// The sound wave.
pub struct SoundWave {
    a: f64,
    rho0: f64,
    cs: f64,
    diag: bool,
    gas: Fluid,
}

impl SoundWave {
    /// Reads `[problem]` and checks for a gas fluid `gas`.
    pub fn new(p: &toml::Table, fluids: &Fluids, _dom: &Domain) -> Result<Self, RunError> {
        let q: Params = problem_params(p)?;
        let gas = need_fluid(
            fluids,
            "sound_wave",
            "gas",
            &[FluidKind::Adiabatic, FluidKind::Isothermal],
        )?
        .clone();
        if !(q.amplitude.is_finite() && q.amplitude.abs() < 0.5) {
            return input_err(format!("problem.amplitude = {}: must be below 0.5", q.amplitude));
        }
        if !(q.rho0 > 0.0 && q.rho0.is_finite()) {
            return input_err(format!("problem.rho0 = {}: must be > 0", q.rho0));
        }
        let cs = if gas.kind == FluidKind::Isothermal {
            gas.cs_iso
        } else {
            q.cs
        };
        if !(cs > 0.0 && cs.is_finite()) {
            return input_err(format!("problem.cs = {}: must be > 0", q.cs));
        }
        let diag = match q.direction.as_str() {
            "x" => false,
            "diagonal" => true,
            o => return input_err(format!("problem.direction = '{o}': must be \"x\" or \"diagonal\"")),
        };
        Ok(SoundWave {
            a: q.amplitude,
            rho0: q.rho0,
            cs,
            diag,
            gas,
        })
    }
}

impl Problem for SoundWave {
    fn init_block(&self, dom: &Domain, _fluids: &Fluids, b: &mut Block) {
        let g = b.geom.clone();
        let mut cells = vec![];
        b.for_interior(|i, j, k, c| cells.push(([i, j, k], c)));
        let nact = (0..3).filter(|&d| dom.active[d]).count().max(1) as f64;
        for (ijk, c) in cells {
            let x = [0, 1, 2].map(|d| g.x_centre(dom, d, ijk[d]));
            let mut phase = 0.0;
            let mut dirv = [0.0; 3];
            for d in 0..3 {
                let use_d = if self.diag { dom.active[d] } else { d == 0 };
                if use_d {
                    let l = dom.hi[d] - dom.lo[d];
                    phase += 2.0 * std::f64::consts::PI * (x[d] - dom.lo[d]) / l;
                    dirv[d] = if self.diag { 1.0 / nact.sqrt() } else { 1.0 };
                }
            }
            let s = phase.sin();
            let rho = self.rho0 * (1.0 + self.a * s);
            let vm = self.a * self.cs * s;
            let v = dirv.map(|e| e * vm);
            let p0 = match self.gas.kind {
                FluidKind::Adiabatic => self.rho0 * self.cs * self.cs / self.gas.gamma,
                _ => 0.0,
            };
            let p = p0 + self.cs * self.cs * (rho - self.rho0);
            set_primitive(b, &self.gas, c, rho, v, p);
        }
    }
}
