//! A vertically stratified shearing box: isothermal gas in hydrostatic balance in the star's
//! vertical gravity, ρ = ρ0 exp(−z²/(2H²)) with H = c_s/Ω (at rest relative to the shear flow,
//! or at the gas-alone drift u_y = −ηv_K), and optionally dust particles (from
//! `[particles.init]`, at rest, of total mass ε times the gas's) that settle towards the
//! midplane: a free particle's height obeys z'' = −Ω²z − z'/t_s, a damped oscillator.

use serde::Deserialize;

use super::{need_fluid, set_primitive, Problem};
use crate::config::{problem_params, Config, FluidKind};
use crate::error::{input_err, RunError};
use crate::fluid::{Block, Fluid, Fluids};
use crate::mesh::Domain;
use crate::particles::Particle;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Params {
    /// Midplane gas density.
    #[serde(default = "one")]
    rho0: f64,
    /// Particle mass over gas mass of the box (with particles).
    #[serde(default = "eps")]
    epsilon: f64,
    /// Ωt_s (with particles; gives particles.stopping_time).
    #[serde(default)]
    tau_s: Option<f64>,
}

fn one() -> f64 {
    1.0
}

fn eps() -> f64 {
    0.01
}

/// Gas in hydrostatic balance, particles at rest.
pub struct Stratified {
    q: Params,
    gas: Fluid,
    /// Scale height H = c_s/Ω.
    h: f64,
    u: [f64; 3],
    gas_mass: f64,
}

impl Stratified {
    /// Reads `[problem]` and checks the scene: a shearing box with vertical gravity and a z
    /// dimension, an isothermal gas `gas`.
    pub fn new(p: &toml::Table, fluids: &Fluids, cfg: &Config, dom: &Domain) -> Result<Self, RunError> {
        let q: Params = problem_params(p)?;
        let gas = need_fluid(fluids, "stratified", "gas", &[FluidKind::Isothermal])?.clone();
        let Some(sb) = cfg.shearing_box.as_ref().filter(|s| s.vertical_gravity) else {
            return input_err(
                "problem 'stratified' needs [shearing_box] with vertical_gravity = true (the gas's hydrostatic balance)",
            );
        };
        if q.tau_s.is_some() && cfg.particles.is_none() {
            return input_err("problem.tau_s is the particles' Omega t_s: it needs [particles]");
        }
        if !(q.rho0.is_finite() && q.rho0 > 0.0) {
            return input_err(format!("problem.rho0 = {}: must be > 0", q.rho0));
        }
        if cfg.particles.is_some() && !(q.epsilon.is_finite() && q.epsilon > 0.0) {
            return input_err(format!(
                "problem.epsilon = {}: the dust-to-gas mass ratio must be > 0",
                q.epsilon
            ));
        }
        if cfg
            .particles
            .as_ref()
            .is_some_and(|pc| pc.init.mass.is_some() || pc.init.velocity.is_some())
        {
            return input_err(
                "problem 'stratified' sets the particles' mass (from problem.epsilon) and velocity (at rest): leave \
                 particles.init.mass and particles.init.velocity out",
            );
        }
        let h = gas.cs_iso / sb.omega;
        // The gas mass of the box, summed over the cells as they are set.
        let cells: f64 = dom.n[0] as f64 * dom.n[1] as f64;
        let col: f64 = (0..dom.n[2])
            .map(|k| {
                let z = dom.lo[2] + (k as f64 + 0.5) * dom.dx[2];
                q.rho0 * crate::disk::hydrostatic::density(h, z)
            })
            .sum();
        Ok(Stratified {
            gas_mass: col * cells * dom.cell_volume(),
            u: [0.0, -sb.eta_vk, 0.0],
            q,
            gas,
            h,
        })
    }
}

impl Problem for Stratified {
    fn init_block(&self, dom: &Domain, _fluids: &Fluids, b: &mut Block) {
        let mut cells = vec![];
        b.for_interior(|_, _, k, c| cells.push((k, c)));
        for (k, c) in cells {
            let z = b.geom.x_centre(dom, 2, k);
            let rho = self.q.rho0 * crate::disk::hydrostatic::density(self.h, z);
            set_primitive(b, &self.gas, c, rho, self.u, 1.0);
        }
    }

    fn init_particles(&self, _dom: &Domain, particles: &mut Vec<Particle>) -> Result<(), RunError> {
        let m = self.q.epsilon * self.gas_mass / particles.len().max(1) as f64;
        for p in particles.iter_mut() {
            if p.grain_mass == p.mass {
                p.grain_mass = m;
            }
            p.mass = m;
            p.v = [0.0; 3];
        }
        Ok(())
    }
}
