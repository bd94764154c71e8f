//! The dusty box (Laibe & Price 2011): dust particles and gas in a periodic box, coupled by
//! drag with back-reaction. Gas and dust are uniform; the dust starts with a velocity
//! relative to the gas (from `[particles.init]`), which decays as exp(-(1 + eps) t / t_s),
//! eps the dust-to-gas mass ratio, while the centre-of-mass velocity stays constant. This
//! problem sets the uniform gas.

use serde::Deserialize;

use super::{need_fluid, set_primitive, Problem};
use crate::config::{problem_params, FluidKind};
use crate::error::{input_err, RunError};
use crate::fluid::{Block, Fluid, Fluids};
use crate::mesh::Domain;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Params {
    /// Gas density.
    #[serde(default = "one")]
    rho_gas: f64,
    /// Gas velocity, one entry per dimension (default at rest).
    #[serde(default)]
    v_gas: Option<Vec<f64>>,
    /// Gas pressure (adiabatic gas only).
    #[serde(default = "one")]
    p_gas: f64,
}

fn one() -> f64 {
    1.0
}

/// Uniform gas for the dusty box.
pub struct DustyBox {
    rho: f64,
    v: [f64; 3],
    p: f64,
    gas: Fluid,
}

impl DustyBox {
    /// Reads `[problem]` and checks for a gas fluid `gas`.
    pub fn new(p: &toml::Table, fluids: &Fluids, dom: &Domain) -> Result<Self, RunError> {
        let q: Params = problem_params(p)?;
        let gas = need_fluid(
            fluids,
            "dustybox",
            "gas",
            &[FluidKind::Isothermal, FluidKind::Adiabatic],
        )?
        .clone();
        let mut v = [0.0; 3];
        if let Some(x) = &q.v_gas {
            if x.len() != dom.ndim || !x.iter().all(|a| a.is_finite()) {
                return input_err(format!("problem.v_gas = {x:?}: give {} finite numbers", dom.ndim));
            }
            v[..x.len()].copy_from_slice(x);
        }
        if !(q.rho_gas > 0.0 && q.rho_gas.is_finite() && q.p_gas > 0.0 && q.p_gas.is_finite()) {
            return input_err("problem.rho_gas and problem.p_gas must be finite and > 0");
        }
        Ok(DustyBox {
            rho: q.rho_gas,
            v,
            p: q.p_gas,
            gas,
        })
    }
}

impl Problem for DustyBox {
    fn init_block(&self, _dom: &Domain, _fluids: &Fluids, b: &mut Block) {
        let mut cells = vec![];
        b.for_interior(|_, _, _, c| cells.push(c));
        for c in cells {
            set_primitive(b, &self.gas, c, self.rho, self.v, self.p);
        }
    }
}
