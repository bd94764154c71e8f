//! A shearing wave of an isothermal gas (Johnson & Gammie 2005): the uniform gas at rest in
//! the shear flow of a shearing box with an azimuthal dimension, and one vortical wave on it,
//! u = A c_s (k_y, −k_x0, 0)/|k_xy| cos(k_x0 x + k_y y + k_z z), δρ = 0, leading when k_x0
//! has the sign opposite to k_y. The shear turns it, k_x(t) = k_x0 + qΩ k_y t, through the
//! shear-periodic radial faces; [`crate::exact::ShearingWave`] has its amplitudes.
//! Wavenumbers are whole numbers of waves along each dimension of the box at t = 0.

use serde::Deserialize;

use super::{need_fluid, set_primitive, Problem};
use crate::config::{problem_params, Config, FluidKind};
use crate::error::{input_err, RunError};
use crate::exact::ShearingWave as Wave;
use crate::fluid::{Block, Fluid, Fluids};
use crate::mesh::Domain;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Params {
    /// Velocity amplitude in units of the sound speed.
    #[serde(default = "amp")]
    amplitude: f64,
    /// Waves along x (at t = 0), y and z of the box.
    waves: [i64; 3],
    /// Gas density.
    #[serde(default = "one")]
    rho: f64,
}

fn amp() -> f64 {
    1e-4
}

fn one() -> f64 {
    1.0
}

/// The wave of the scene, as the exact solution sees it.
pub fn wave_of(cfg: &Config, dom: &Domain, waves: [i64; 3], cs: f64) -> Wave {
    let sb = cfg.shearing_box.as_ref().expect("a shearing box");
    let k0 = [0, 1, 2].map(|d| 2.0 * std::f64::consts::PI * waves[d] as f64 / (dom.hi[d] - dom.lo[d]));
    Wave {
        omega: sb.omega,
        q: sb.q,
        cs,
        k0,
    }
}

/// A vortical shearing wave.
pub struct ShearingWave {
    q: Params,
    gas: Fluid,
    wave: Wave,
}

impl ShearingWave {
    /// Reads `[problem]` and checks the scene: a shearing box without the global pressure
    /// gradient, an x–y (or x–y–z) domain, an isothermal gas `gas`.
    pub fn new(p: &toml::Table, fluids: &Fluids, cfg: &Config, dom: &Domain) -> Result<Self, RunError> {
        let q: Params = problem_params(p)?;
        let gas = need_fluid(fluids, "shearing_wave", "gas", &[FluidKind::Isothermal])?.clone();
        let Some(sb) = cfg.shearing_box.as_ref() else {
            return input_err("problem 'shearing_wave' needs a [shearing_box] table");
        };
        if sb.eta_vk != 0.0 {
            return input_err(
                "problem 'shearing_wave' is the gas at rest in the shear flow: set shearing_box.eta_vk = 0",
            );
        }
        if !(dom.active[0] && dom.active[1]) {
            return input_err("problem 'shearing_wave' runs in x and y: give domain.n = [nx, ny] or [nx, ny, nz]");
        }
        if !(q.amplitude.is_finite() && q.amplitude > 0.0 && q.amplitude < 0.1) {
            return input_err(format!(
                "problem.amplitude = {}: must be in (0, 0.1) (a linear wave, in units of the sound speed)",
                q.amplitude
            ));
        }
        if q.waves[1] == 0 {
            return input_err(
                "problem.waves = [nx, ny, nz]: ny must not be 0 (a wave the shear does not turn is no shearing wave)",
            );
        }
        if q.waves[2] != 0 && !dom.active[2] {
            return input_err("problem.waves: a wave along z needs a z dimension (domain.n with three entries)");
        }
        if !(q.rho.is_finite() && q.rho > 0.0) {
            return input_err(format!("problem.rho = {}: must be > 0", q.rho));
        }
        let wave = wave_of(cfg, dom, q.waves, gas.cs_iso);
        Ok(ShearingWave { q, gas, wave })
    }
}

impl Problem for ShearingWave {
    fn init_block(&self, dom: &Domain, _fluids: &Fluids, b: &mut Block) {
        let s = self.wave.vortical(self.q.amplitude * self.gas.cs_iso);
        let k = self.wave.k0;
        let mut cells = vec![];
        b.for_interior(|i, j, kk, c| cells.push(([i, j, kk], c)));
        for (ijk, c) in cells {
            let x = [0, 1, 2].map(|d| {
                if dom.active[d] {
                    b.geom.x_centre(dom, d, ijk[d])
                } else {
                    0.0
                }
            });
            let cph = (k[0] * x[0] + k[1] * x[1] + k[2] * x[2]).cos();
            let v = [s[1][0] * cph, s[2][0] * cph, s[3][0] * cph];
            set_primitive(b, &self.gas, c, self.q.rho, v, 1.0);
        }
    }
}
