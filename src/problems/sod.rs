//! Sod's shock tube (Sod 1978): a Riemann problem along one axis, by default
//! (rho, v, p) = (1, 0, 1) | (0.125, 0, 0.1) with gamma = 1.4.

use serde::Deserialize;

use super::{axis, need_fluid, set_primitive, Problem};
use crate::config::{problem_params, FluidKind};
use crate::error::{input_err, RunError};
use crate::fluid::{Block, Fluid, Fluids};
use crate::mesh::Domain;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Params {
    /// Axis of the tube: "x", "y" or "z".
    #[serde(default = "default_dir")]
    direction: String,
    /// Position of the initial discontinuity along the tube (default: the domain's middle).
    #[serde(default)]
    x0: Option<f64>,
    #[serde(default = "one")]
    rho_l: f64,
    #[serde(default)]
    v_l: f64,
    #[serde(default = "one")]
    p_l: f64,
    #[serde(default = "rho_r")]
    rho_r: f64,
    #[serde(default)]
    v_r: f64,
    #[serde(default = "p_r")]
    p_r: f64,
}

fn default_dir() -> String {
    "x".into()
}
fn one() -> f64 {
    1.0
}
fn rho_r() -> f64 {
    0.125
}
fn p_r() -> f64 {
    0.1
}

/// The shock tube.
pub struct Sod {
    d: usize,
    x0: f64,
    left: [f64; 3],
    right: [f64; 3],
    gas: Fluid,
}

impl Sod {
    /// Reads `[problem]` and checks for an adiabatic fluid `gas`.
    pub fn new(p: &toml::Table, fluids: &Fluids, dom: &Domain) -> Result<Self, RunError> {
        let q: Params = problem_params(p)?;
        let gas = need_fluid(fluids, "sod", "gas", &[FluidKind::Adiabatic])?.clone();
        let d = axis("direction", &q.direction, dom)?;
        for (k, v) in [("rho_l", q.rho_l), ("p_l", q.p_l), ("rho_r", q.rho_r), ("p_r", q.p_r)] {
            if !(v.is_finite() && v > 0.0) {
                return input_err(format!("problem.{k} = {v}: must be a finite number > 0"));
            }
        }
        let x0 = q.x0.unwrap_or(0.5 * (dom.lo[d] + dom.hi[d]));
        Ok(Sod {
            d,
            x0,
            left: [q.rho_l, q.v_l, q.p_l],
            right: [q.rho_r, q.v_r, q.p_r],
            gas,
        })
    }
}

impl Problem for Sod {
    fn init_block(&self, dom: &Domain, _fluids: &Fluids, b: &mut Block) {
        let g = b.geom.clone();
        let cells: Vec<_> = {
            let mut v = vec![];
            b.for_interior(|i, j, k, c| v.push(([i, j, k], c)));
            v
        };
        for (ijk, c) in cells {
            let x = g.x_centre(dom, self.d, ijk[self.d]);
            let s = if x < self.x0 { self.left } else { self.right };
            let mut v = [0.0; 3];
            v[self.d] = s[1];
            set_primitive(b, &self.gas, c, s[0], v, s[2]);
        }
    }
}
