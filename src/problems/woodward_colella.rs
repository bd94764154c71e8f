//! The interacting blast waves of Woodward & Colella (1984): gas at rest with rho = 1 and
//! gamma = 1.4 between reflecting walls on [0, 1], the pressure 1000 for x < 0.1, 0.01 in
//! the middle and 100 for x > 0.9. Two strong shocks run into each other, reflected
//! rarefactions and contacts form a narrow density spike (about 6 near x = 0.78 at the usual
//! t = 0.038). The states vary along x; no exact solution exists (tests compare with a
//! high-resolution run).

use serde::Deserialize;

use super::{need_fluid, set_primitive, Problem};
use crate::config::{problem_params, FluidKind};
use crate::error::{input_err, RunError};
use crate::fluid::{Block, Fluid, Fluids};
use crate::mesh::Domain;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Params {
    /// Density everywhere.
    #[serde(default = "one")]
    rho: f64,
    /// Pressure left of `x1`.
    #[serde(default = "p_left")]
    p_left: f64,
    /// Pressure between `x1` and `x2`.
    #[serde(default = "p_mid")]
    p_mid: f64,
    /// Pressure right of `x2`.
    #[serde(default = "p_right")]
    p_right: f64,
    /// Left interface (default: 0.1 of the domain from its low end).
    #[serde(default)]
    x1: Option<f64>,
    /// Right interface (default: 0.9 of the domain from its low end).
    #[serde(default)]
    x2: Option<f64>,
}

fn one() -> f64 {
    1.0
}
fn p_left() -> f64 {
    1000.0
}
fn p_mid() -> f64 {
    0.01
}
fn p_right() -> f64 {
    100.0
}

/// The three-state tube.
pub struct WoodwardColella {
    rho: f64,
    p: [f64; 3],
    x1: f64,
    x2: f64,
    gas: Fluid,
}

impl WoodwardColella {
    /// Reads `[problem]` and checks for an adiabatic fluid `gas` and a domain along x.
    pub fn new(p: &toml::Table, fluids: &Fluids, dom: &Domain) -> Result<Self, RunError> {
        let q: Params = problem_params(p)?;
        let gas = need_fluid(fluids, "woodward_colella", "gas", &[FluidKind::Adiabatic])?.clone();
        if !dom.active[0] {
            return input_err("problem 'woodward_colella' runs along x: give domain.n more than one cell there");
        }
        for (k, v) in [
            ("rho", q.rho),
            ("p_left", q.p_left),
            ("p_mid", q.p_mid),
            ("p_right", q.p_right),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return input_err(format!("problem.{k} = {v}: must be a finite number > 0"));
            }
        }
        let len = dom.hi[0] - dom.lo[0];
        let x1 = q.x1.unwrap_or(dom.lo[0] + 0.1 * len);
        let x2 = q.x2.unwrap_or(dom.lo[0] + 0.9 * len);
        if !(x1.is_finite() && x2.is_finite() && x1 < x2) {
            return input_err(format!("problem.x1 = {x1}, problem.x2 = {x2}: need x1 < x2"));
        }
        Ok(WoodwardColella {
            rho: q.rho,
            p: [q.p_left, q.p_mid, q.p_right],
            x1,
            x2,
            gas,
        })
    }
}

impl Problem for WoodwardColella {
    fn init_block(&self, dom: &Domain, _fluids: &Fluids, b: &mut Block) {
        let g = b.geom.clone();
        let mut cells = vec![];
        b.for_interior(|i, _, _, c| cells.push((i, c)));
        for (i, c) in cells {
            let x = g.x_centre(dom, 0, i);
            let p = if x < self.x1 {
                self.p[0]
            } else if x < self.x2 {
                self.p[1]
            } else {
                self.p[2]
            };
            set_primitive(b, &self.gas, c, self.rho, [0.0; 3], p);
        }
    }
}
