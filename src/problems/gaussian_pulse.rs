//! A Gaussian density pulse carried by a uniform flow through a periodic box (an entropy
//! wave): rho = rho0 + A exp(-d^2 / (2 w^2)), d the distance along x from the pulse centre
//! to the nearest periodic image, with uniform velocity v along x and uniform pressure p.
//! The exact solution is the same profile moved by v t; after t = L / v it is back where it
//! started. It is the worked example of `docs/developing.md` ("How to add a problem").

use serde::Deserialize;

use super::{need_fluid, set_primitive, Problem};
use crate::config::{problem_params, FluidKind};
use crate::error::{input_err, RunError};
use crate::fluid::{Block, Fluid, Fluids};
use crate::mesh::Domain;

/// The problem's own keys of `[problem]` (unknown keys are refused).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Params {
    /// Background density.
    #[serde(default = "one")]
    rho0: f64,
    /// Peak density above the background.
    #[serde(default = "one")]
    amplitude: f64,
    /// Width w of the Gaussian, in units of the box length along x.
    #[serde(default = "width")]
    width: f64,
    /// Flow speed along x.
    #[serde(default = "one")]
    velocity: f64,
    /// Uniform pressure.
    #[serde(default = "one")]
    pressure: f64,
}

fn one() -> f64 {
    1.0
}
fn width() -> f64 {
    0.05
}

/// The pulse, with its parameters checked.
pub struct GaussianPulse {
    q: Params,
    gas: Fluid,
}

impl GaussianPulse {
    /// Reads `[problem]` and checks for an adiabatic fluid `gas`.
    pub fn new(p: &toml::Table, fluids: &Fluids, _dom: &Domain) -> Result<Self, RunError> {
        let q: Params = problem_params(p)?;
        let gas = need_fluid(fluids, "gaussian_pulse", "gas", &[FluidKind::Adiabatic])?.clone();
        for (key, v) in [("rho0", q.rho0), ("pressure", q.pressure), ("width", q.width)] {
            if !(v.is_finite() && v > 0.0) {
                return input_err(format!("problem.{key} = {v}: must be a finite number > 0"));
            }
        }
        if !(q.amplitude.is_finite() && q.amplitude > -q.rho0) {
            return input_err(format!(
                "problem.amplitude = {}: must be finite and above -rho0 (the density stays positive)",
                q.amplitude
            ));
        }
        if !q.velocity.is_finite() {
            return input_err(format!("problem.velocity = {}: must be finite", q.velocity));
        }
        Ok(GaussianPulse { q, gas })
    }
}

impl Problem for GaussianPulse {
    fn init_block(&self, dom: &Domain, _fluids: &Fluids, b: &mut Block) {
        let q = &self.q;
        let (lo, l) = (dom.lo[0], dom.hi[0] - dom.lo[0]);
        let (centre, w) = (lo + 0.5 * l, q.width * l);
        let mut cells = vec![];
        b.for_interior(|i, _j, _k, c| cells.push((i, c)));
        for (i, c) in cells {
            let x = b.geom.x_centre(dom, 0, i);
            // Distance to the nearest periodic image of the centre.
            let d = (x - centre) - l * ((x - centre) / l).round();
            let rho = q.rho0 + q.amplitude * (-d * d / (2.0 * w * w)).exp();
            set_primitive(b, &self.gas, c, rho, [q.velocity, 0.0, 0.0], q.pressure);
        }
    }
}
