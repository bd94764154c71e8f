//! Noh's implosion (Noh 1987) in 2D or 3D: cold uniform gas (rho0, pressure p0 ~ 0) moving
//! at speed v0 toward a centre. A shock of speed (gamma - 1) v0 / 2 runs out from the centre
//! leaving gas at rest with rho0 ((gamma+1)/(gamma-1))^j (j = 2 or 3 active dimensions:
//! 16 and 64 for gamma = 5/3) and p = (gamma - 1) rho v0^2 / 2; ahead of it the gas is
//! compressed by the convergence: rho = rho0 (1 + v0 t / r)^(j-1). The usual scene is the
//! quarter (octant) box [0, 1]^j with the centre in its corner, reflecting walls through the
//! centre and outflow (zero-gradient) faces elsewhere, to t = 0.6 (shock at r = 0.2).

use serde::Deserialize;

use super::{need_fluid, set_primitive, Problem};
use crate::config::{problem_params, FluidKind};
use crate::error::{input_err, RunError};
use crate::fluid::{Block, Fluid, Fluids};
use crate::mesh::Domain;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Params {
    /// Density of the inflowing gas.
    #[serde(default = "one")]
    rho0: f64,
    /// Inflow speed.
    #[serde(default = "one")]
    v0: f64,
    /// Pressure of the inflowing gas (the exact solution has zero).
    #[serde(default = "p0")]
    p0: f64,
    /// Centre of the implosion, one entry per dimension (default: the origin).
    #[serde(default)]
    centre: Option<Vec<f64>>,
}

fn one() -> f64 {
    1.0
}
fn p0() -> f64 {
    1e-6
}

/// The implosion.
pub struct Noh {
    q: Params,
    c: [f64; 3],
    gas: Fluid,
}

impl Noh {
    /// Reads `[problem]` and checks for an adiabatic fluid `gas` in a 2D or 3D domain.
    pub fn new(p: &toml::Table, fluids: &Fluids, dom: &Domain) -> Result<Self, RunError> {
        let q: Params = problem_params(p)?;
        let gas = need_fluid(fluids, "noh", "gas", &[FluidKind::Adiabatic])?.clone();
        if dom.active.iter().filter(|&&a| a).count() < 2 {
            return input_err("problem 'noh' is cylindrical (2D) or spherical (3D): give domain.n two or three entries of more than one cell");
        }
        for (k, v) in [("rho0", q.rho0), ("v0", q.v0), ("p0", q.p0)] {
            if !(v.is_finite() && v > 0.0) {
                return input_err(format!("problem.{k} = {v}: must be a finite number > 0"));
            }
        }
        let mut c = [0.0; 3];
        if let Some(v) = &q.centre {
            if v.len() != dom.ndim || v.iter().any(|x| !x.is_finite()) {
                return input_err(format!(
                    "problem.centre = {v:?}: must have {} finite entries (one per dimension)",
                    dom.ndim
                ));
            }
            c[..v.len()].copy_from_slice(v);
        }
        Ok(Noh { q, c, gas })
    }
}

impl Problem for Noh {
    fn init_block(&self, dom: &Domain, _fluids: &Fluids, b: &mut Block) {
        let g = b.geom.clone();
        let mut cells = vec![];
        b.for_interior(|i, j, k, c| cells.push(([i, j, k], c)));
        for (ijk, c) in cells {
            let mut x = [0.0; 3];
            for d in 0..3 {
                if dom.active[d] {
                    x[d] = g.x_centre(dom, d, ijk[d]) - self.c[d];
                }
            }
            let r = (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt();
            // A cell centred on the centre itself is at rest.
            let v = if r > 0.0 {
                x.map(|e| -self.q.v0 * e / r)
            } else {
                [0.0; 3]
            };
            set_primitive(b, &self.gas, c, self.q.rho0, v, self.q.p0);
        }
    }
}
