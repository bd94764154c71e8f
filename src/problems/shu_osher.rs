//! The shock–entropy wave interaction of Shu & Osher (1989): a Mach 3 shock, initially at
//! x = -4 on [-5, 5], running to the right into gas of pressure 1 at rest whose density is
//! 1 + 0.2 sin(5 x) (gamma = 1.4, usually to t = 1.8). The post-shock state follows from the
//! Rankine–Hugoniot conditions of the given Mach number (M = 3: rho = 3.857143,
//! v = 2.629369, p = 10.33333, the literature's values). The states vary along x; no exact
//! solution exists (tests compare with a high-resolution run).

use serde::Deserialize;

use super::{need_fluid, set_primitive, Problem};
use crate::config::{problem_params, FluidKind};
use crate::error::{input_err, RunError};
use crate::fluid::{Block, Fluid, Fluids};
use crate::mesh::Domain;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Params {
    /// Mach number of the shock relative to the gas ahead of it.
    #[serde(default = "mach")]
    mach: f64,
    /// Initial position of the shock.
    #[serde(default = "x_shock")]
    x_shock: f64,
    /// Relative amplitude of the density wave ahead of the shock.
    #[serde(default = "amplitude")]
    amplitude: f64,
    /// Wavenumber of the density wave (rho = 1 + amplitude sin(wavenumber x)).
    #[serde(default = "wavenumber")]
    wavenumber: f64,
}

fn mach() -> f64 {
    3.0
}
fn x_shock() -> f64 {
    -4.0
}
fn amplitude() -> f64 {
    0.2
}
fn wavenumber() -> f64 {
    5.0
}

/// The shock and the density wave.
pub struct ShuOsher {
    q: Params,
    /// Post-shock (rho, v, p).
    post: [f64; 3],
    gas: Fluid,
}

/// The state behind a shock of Mach number `m` moving to +x into gas with rho = p = 1 at
/// rest (Rankine–Hugoniot): (rho, v, p).
pub fn post_shock(m: f64, gamma: f64) -> [f64; 3] {
    let m2 = m * m;
    let rho = (gamma + 1.0) * m2 / ((gamma - 1.0) * m2 + 2.0);
    let p = (2.0 * gamma * m2 - (gamma - 1.0)) / (gamma + 1.0);
    let us = m * gamma.sqrt();
    [rho, us * (1.0 - 1.0 / rho), p]
}

impl ShuOsher {
    /// Reads `[problem]` and checks for an adiabatic fluid `gas` and a domain along x.
    pub fn new(p: &toml::Table, fluids: &Fluids, dom: &Domain) -> Result<Self, RunError> {
        let q: Params = problem_params(p)?;
        let gas = need_fluid(fluids, "shu_osher", "gas", &[FluidKind::Adiabatic])?.clone();
        if !dom.active[0] {
            return input_err("problem 'shu_osher' runs along x: give domain.n more than one cell there");
        }
        if !(q.mach.is_finite() && q.mach > 1.0) {
            return input_err(format!("problem.mach = {}: must be a finite number > 1", q.mach));
        }
        if !(q.amplitude.is_finite() && q.amplitude.abs() < 1.0) {
            return input_err(format!(
                "problem.amplitude = {}: must be finite with |amplitude| < 1 (positive density)",
                q.amplitude
            ));
        }
        for (k, v) in [("x_shock", q.x_shock), ("wavenumber", q.wavenumber)] {
            if !v.is_finite() {
                return input_err(format!("problem.{k} = {v}: must be a finite number"));
            }
        }
        let post = post_shock(q.mach, gas.gamma);
        Ok(ShuOsher { q, post, gas })
    }
}

impl Problem for ShuOsher {
    fn init_block(&self, dom: &Domain, _fluids: &Fluids, b: &mut Block) {
        let g = b.geom.clone();
        let mut cells = vec![];
        b.for_interior(|i, _, _, c| cells.push((i, c)));
        for (i, c) in cells {
            let x = g.x_centre(dom, 0, i);
            let (rho, v, p) = if x < self.q.x_shock {
                (self.post[0], self.post[1], self.post[2])
            } else {
                (1.0 + self.q.amplitude * (self.q.wavenumber * x).sin(), 0.0, 1.0)
            };
            set_primitive(b, &self.gas, c, rho, [v, 0.0, 0.0], p);
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn mach_3_post_shock_state_is_the_literature_one() {
        let [rho, v, p] = super::post_shock(3.0, 1.4);
        assert!((rho - 3.857143).abs() < 1e-6, "{rho}");
        assert!((v - 2.629369).abs() < 1e-6, "{v}");
        assert!((p - 10.33333).abs() < 1e-5, "{p}");
    }
}
