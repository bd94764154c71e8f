//! The seed paper's first scene, fluid version: pressureless dust of uniform density with
//! velocity v = A sin(2 pi (x - lo)/L) along x on a periodic domain. The velocity obeys the
//! inviscid Burgers equation; it steepens into a shock at t_s = L / (2 pi A) at the centre,
//! where the mass collects into one density peak, and then decays as a sawtooth.

use serde::Deserialize;

use super::{need_fluid, set_primitive, Problem};
use crate::config::{problem_params, FluidKind};
use crate::error::{input_err, RunError};
use crate::fluid::{Block, Fluid, Fluids};
use crate::mesh::Domain;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Params {
    /// Velocity amplitude A.
    #[serde(default = "one")]
    amplitude: f64,
    /// Initial uniform density.
    #[serde(default = "one")]
    rho0: f64,
}

fn one() -> f64 {
    1.0
}

/// The sine wave in dust.
pub struct DustSine {
    a: f64,
    rho0: f64,
    dust: Fluid,
}

impl DustSine {
    /// Reads `[problem]` and checks for a dust fluid `dust`.
    pub fn new(p: &toml::Table, fluids: &Fluids, _dom: &Domain) -> Result<Self, RunError> {
        let q: Params = problem_params(p)?;
        let dust = need_fluid(fluids, "dust_sine", "dust", &[FluidKind::Dust])?.clone();
        if !(q.amplitude.is_finite() && q.amplitude != 0.0) {
            return input_err(format!(
                "problem.amplitude = {}: must be a finite non-zero number",
                q.amplitude
            ));
        }
        if !(q.rho0.is_finite() && q.rho0 > 0.0) {
            return input_err(format!("problem.rho0 = {}: must be > 0", q.rho0));
        }
        Ok(DustSine {
            a: q.amplitude,
            rho0: q.rho0,
            dust,
        })
    }
}

impl Problem for DustSine {
    fn init_block(&self, dom: &Domain, _fluids: &Fluids, b: &mut Block) {
        let g = b.geom.clone();
        let mut cells = vec![];
        b.for_interior(|i, _, _, c| cells.push((i, c)));
        let l = dom.hi[0] - dom.lo[0];
        for (i, c) in cells {
            let x = g.x_centre(dom, 0, i);
            let v = self.a * (2.0 * std::f64::consts::PI * (x - dom.lo[0]) / l).sin();
            set_primitive(b, &self.dust, c, self.rho0, [v, 0.0, 0.0], 0.0);
        }
    }
}
