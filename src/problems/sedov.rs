//! Sedov–Taylor blast wave in 2D or 3D: energy E0 deposited as thermal energy, uniformly in
//! the cells within r_inj of the centre, in a cold uniform adiabatic gas.

use serde::Deserialize;

use super::{need_fluid, set_primitive, Problem};
use crate::config::{problem_params, FluidKind};
use crate::error::{input_err, RunError};
use crate::fluid::{Block, Fluid, Fluids};
use crate::mesh::Domain;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Params {
    /// Blast energy.
    #[serde(default = "one")]
    energy: f64,
    /// Ambient density.
    #[serde(default = "one")]
    rho0: f64,
    /// Ambient pressure.
    #[serde(default = "p0")]
    p0: f64,
    /// Instead of `p0`: the ratio of the deposit's pressure to the ambient pressure (the
    /// ambient pressure then follows from the deposit of the resolution at hand).
    #[serde(default)]
    pressure_ratio: Option<f64>,
    /// Radius of the energy deposit, in cells of the x spacing.
    #[serde(default = "r_inj")]
    r_inj_cells: f64,
}

fn one() -> f64 {
    1.0
}
fn p0() -> f64 {
    1e-5
}
fn r_inj() -> f64 {
    3.5
}

/// The blast.
pub struct Sedov {
    q: Params,
    gas: Fluid,
    /// Pressure inside the deposit.
    p_in: f64,
    r_inj: f64,
}

impl Sedov {
    /// Reads `[problem]` and checks for an adiabatic fluid `gas`.
    pub fn new(p: &toml::Table, fluids: &Fluids, dom: &Domain) -> Result<Self, RunError> {
        let mut q: Params = problem_params(p)?;
        if q.pressure_ratio.is_some() && p.contains_key("p0") {
            return input_err("problem.p0 and problem.pressure_ratio both given: give one of them");
        }
        if let Some(r) = q.pressure_ratio {
            if !(r.is_finite() && r > 0.0) {
                return input_err(format!("problem.pressure_ratio = {r}: must be a finite number > 0"));
            }
        }
        let gas = need_fluid(fluids, "sedov", "gas", &[FluidKind::Adiabatic])?.clone();
        for (k, v) in [
            ("energy", q.energy),
            ("rho0", q.rho0),
            ("p0", q.p0),
            ("r_inj_cells", q.r_inj_cells),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return input_err(format!("problem.{k} = {v}: must be a finite number > 0"));
            }
        }
        let r_inj = q.r_inj_cells * dom.dx[0];
        // Count the deposit cells exactly as init_block selects them.
        let c = centre(dom);
        let mut count = 0u64;
        let ranges = [0, 1, 2].map(|d| 0..dom.n[d]);
        for k in ranges[2].clone() {
            for j in ranges[1].clone() {
                for i in ranges[0].clone() {
                    let x = [i, j, k];
                    let r2: f64 = (0..3)
                        .filter(|&d| dom.active[d])
                        .map(|d| {
                            let xc = dom.lo[d] + (x[d] as f64 + 0.5) * dom.dx[d];
                            (xc - c[d]).powi(2)
                        })
                        .sum();
                    if r2 < r_inj * r_inj {
                        count += 1;
                    }
                }
            }
        }
        if count == 0 {
            return input_err("problem.r_inj_cells: the energy deposit contains no cell; make it larger");
        }
        let vol = count as f64 * dom.cell_volume();
        let p_in = (gas.gamma - 1.0) * q.energy / vol;
        if let Some(r) = q.pressure_ratio {
            q.p0 = p_in / r;
        }
        Ok(Sedov { q, gas, p_in, r_inj })
    }
}

fn centre(dom: &Domain) -> [f64; 3] {
    [0, 1, 2].map(|d| 0.5 * (dom.lo[d] + dom.hi[d]))
}

impl Problem for Sedov {
    fn init_block(&self, dom: &Domain, _fluids: &Fluids, b: &mut Block) {
        let g = b.geom.clone();
        let c = centre(dom);
        let mut cells = vec![];
        b.for_interior(|i, j, k, cc| cells.push(([i, j, k], cc)));
        for (ijk, cc) in cells {
            let r2: f64 = (0..3)
                .filter(|&d| dom.active[d])
                .map(|d| (g.x_centre(dom, d, ijk[d]) - c[d]).powi(2))
                .sum();
            let p = if r2 < self.r_inj * self.r_inj {
                self.p_in
            } else {
                self.q.p0
            };
            set_primitive(b, &self.gas, cc, self.q.rho0, [0.0; 3], p);
        }
    }
}
