//! The drag with back-reaction on the gas: each half kick is the exact solution of the
//! two-fluid drag between a particle and the gas around it,
//!
//!   dv/dt = -(v - u)/t_s + a,   du/dt = eps (v - u)/t_s,   eps = rho_dust / rho_gas,
//!
//! with eps, u and t_s held fixed over the kick: the relative velocity w = v - u relaxes as
//! w_inf + (w - w_inf) exp(-(1+eps) h/t_s), w_inf = a t_s/(1+eps), while the pair's centre of
//! mass moves at eps a/(1+eps). The update is stable and exact (for a uniform mixture) for
//! any h/t_s, also for eps >> 1. The momentum the particle gains, -m dv, and the kinetic
//! energy it loses go to the gas with the same kernel, so total momentum (and, for an
//! adiabatic gas, total energy) is conserved to round-off.
//!
//! Deposits are sums over particles; to give the same bits on any decomposition, each block
//! sums into its interior cells only, over its own particles and halo copies of those of
//! its neighbours whose kernels reach in, always in the order of (the stencil's first
//! cell, id) ([`super::kick_list`]).

use super::kernel::{Stencil1, FLAT};
use super::Kernel;
use crate::mesh::{BlockGeom, Domain};
use crate::numerics::decay_pair;

/// The velocity of a particle after a back-reacting kick of length `h` (one component).
#[inline]
pub fn coupled_kick(v: f64, u: f64, a: f64, t_s: f64, eps: f64, h: f64) -> f64 {
    let k = 1.0 + eps;
    let w0 = v - u;
    let w_inf = a * t_s / k;
    let x = k * h / t_s;
    let w = if x < 1.0 {
        w0 + (w_inf - w0) * (-(-x).exp_m1())
    } else {
        w_inf + (w0 - w_inf) * (-x).exp()
    };
    let vcm = (u + eps * v) / k + eps * a * h / k;
    vcm + w / k
}

/// The velocity of a particle after a back-reacting kick of length `h` (one component) when
/// the dust around it moves with the mass-weighted mean velocity `vbar` (the dust momentum
/// and density deposited with the kernel, interpolated at the particle), not all with `v`.
///
/// The mean dust velocity and the gas relax as the two-fluid pair of [`coupled_kick`]; the
/// particle's deviation from the mean, whose drag toward the gas is not shared by the rest of
/// the dust, decays as exp(-h/t_s) (d(v - vbar)/dt = -(v - vbar)/t_s). For a uniform mixture
/// of particles with different velocities this is the exact solution of the N + 1 coupled
/// equations; in the stiff limit every particle takes the centre-of-mass velocity (plus the
/// terminal drift a t_s/(1 + eps)) in one kick. With all particles at one velocity it is
/// [`coupled_kick`].
#[inline]
pub fn coupled_kick_dispersed(v: f64, vbar: f64, u: f64, a: f64, t_s: f64, eps: f64, h: f64) -> f64 {
    coupled_kick(vbar, u, a, t_s, eps, h) + (v - vbar) * (-h / t_s).exp()
}

/// The mean over a kick of length `h` of the velocity of [`coupled_kick_dispersed`] (one
/// component), (1/h) ∫ v dt: the external acceleration does the work m a ⟨v⟩ h on the
/// particle.
#[inline]
pub fn kick_mean_velocity(v: f64, vbar: f64, u: f64, a: f64, t_s: f64, eps: f64, h: f64) -> f64 {
    // (1 - exp(-x))/x, the mean of exp(-t/t) over the kick.
    let g = |x: f64| if x > 0.0 { -(-x).exp_m1() / x } else { 1.0 };
    let k = 1.0 + eps;
    let w_inf = a * t_s / k;
    let w = w_inf + (vbar - u - w_inf) * g(k * h / t_s);
    let vcm = (u + eps * vbar) / k + 0.5 * eps * a * h / k;
    vcm + w / k + (v - vbar) * g(h / t_s)
}

/// The momentum (3 components) and kinetic energy the drag gave a particle of mass `m` in a
/// kick of length `h` from `v0` to `v1` under the external acceleration `a`, `vmean` the mean
/// velocity over the kick ([`kick_mean_velocity`]): the change of the particle's momentum
/// and kinetic energy less the impulse m a h and the work m a·vmean h of the acceleration.
/// The gas receives the opposite (without acceleration: exactly the particle's change).
#[inline]
pub fn drag_gain(m: f64, v0: [f64; 3], v1: [f64; 3], a: [f64; 3], h: f64, vmean: [f64; 3]) -> [f64; 4] {
    let dp = [0, 1, 2].map(|q| m * (v1[q] - v0[q] - a[q] * h));
    let de =
        0.5 * m * ((v1[0] * v1[0] + v1[1] * v1[1] + v1[2] * v1[2]) - (v0[0] * v0[0] + v0[1] * v0[1] + v0[2] * v0[2]))
            - m * h * (a[0] * vmean[0] + a[1] * vmean[1] + a[2] * vmean[2]);
    [dp[0], dp[1], dp[2], de]
}

/// [`coupled_kick_dispersed`] and [`kick_mean_velocity`] of the three components at once,
/// with what does not depend on the particle formed once per kick: the deviation's decay
/// exp(−h/t_s) and its mean. Per particle only the pair's rate (1 + eps)/t_s needs an
/// exponential, one for all components.
#[derive(Debug, Clone, Copy)]
pub struct DispersedKick {
    t_s: f64,
    h: f64,
    /// h/t_s.
    rate: f64,
    /// exp(−h/t_s).
    dev: f64,
    /// (1 − exp(−h/t_s))/(h/t_s).
    dev_mean: f64,
}

/// (exp(−x), 1 − exp(−x), (1 − exp(−x))/x) from one exponential (x ≥ 0), accurate for small x.
#[inline(always)]
fn decay(x: f64) -> (f64, f64, f64) {
    let (e, one_minus) = decay_pair(x);
    let mean = if x > 0.0 { one_minus / x } else { 1.0 };
    (e, one_minus, mean)
}

impl DispersedKick {
    /// The kick of length `h` with stopping time `t_s`.
    pub fn new(t_s: f64, h: f64) -> DispersedKick {
        let rate = h / t_s;
        let (dev, _, dev_mean) = decay(rate);
        DispersedKick {
            t_s,
            h,
            rate,
            dev,
            dev_mean,
        }
    }

    /// The velocity after the kick and the mean velocity over it of a particle at `v`, the
    /// dust around it at `vbar` (dust-to-gas ratio `eps`), the gas at `u`, under the
    /// acceleration `a`.
    #[inline(always)]
    pub fn kick(&self, v: [f64; 3], vbar: [f64; 3], u: [f64; 3], a: [f64; 3], eps: f64) -> ([f64; 3], [f64; 3]) {
        let (t_s, h) = (self.t_s, self.h);
        let k = 1.0 + eps;
        let ik = 1.0 / k;
        let x = k * self.rate;
        let (e, one_minus, mean) = decay(x);
        let mut v1 = [0.0; 3];
        let mut vm = [0.0; 3];
        for q in 0..3 {
            let w0 = vbar[q] - u[q];
            let w_inf = a[q] * t_s * ik;
            let w = if x < 1.0 {
                w0 + (w_inf - w0) * one_minus
            } else {
                w_inf + (w0 - w_inf) * e
            };
            let base = (u[q] + eps * vbar[q]) * ik;
            let d = v[q] - vbar[q];
            let drift = eps * a[q] * h * ik;
            v1[q] = base + drift + w * ik + d * self.dev;
            let wm = w_inf + (w0 - w_inf) * mean;
            vm[q] = base + 0.5 * drift + wm * ik + d * self.dev_mean;
        }
        (v1, vm)
    }

    /// The kicks of the entries of a chunk: velocities `v` and masses `mass` of its entries,
    /// `at` what they read, `a` the external acceleration; each entry's new velocity into
    /// `v1` and what the drag took from the gas ([`drag_gain`]) into `gain`. One loop
    /// without calls or branches, so that it vectorizes.
    #[inline]
    pub fn kick_chunk(
        &self,
        v: &[[f64; 3]],
        mass: &[f64],
        at: &super::kick_list::AtChunk,
        a: [f64; 3],
        v1: &mut [[f64; 3]],
        gain: &mut [[f64; 4]],
    ) {
        let n = v.len();
        let (v1, gain, mass) = (&mut v1[..n], &mut gain[..n], &mass[..n]);
        for j in 0..n {
            let eps = at.rho_d[j] / at.rho_g[j];
            let vbar = at.vbar(j, v[j]);
            let u = [at.u[0][j], at.u[1][j], at.u[2][j]];
            let (w, vm) = self.kick(v[j], vbar, u, a, eps);
            v1[j] = w;
            gain[j] = drag_gain(mass[j], v[j], w, a, self.h, vm);
        }
    }
}

/// Number of deposited dust fields of the back-reaction: density and the three momentum
/// components, each a block-layout array, one after the other.
pub const DUST_VARS: usize = 4;

/// The reflection signs of the deposited dust fields ([`DUST_VARS`]) across a face normal to
/// dimension `d`: the normal momentum changes sign.
pub fn dust_signs(d: usize) -> [f64; DUST_VARS] {
    let mut s = [1.0; DUST_VARS];
    s[1 + d] = -1.0;
    s
}

/// The stencil of a particle at `x`, in local (ghost-inclusive) cell indices of `g`.
#[inline]
pub fn local_stencils(dom: &Domain, k: Kernel, x: [f64; 3], g: &BlockGeom) -> [Stencil1; 3] {
    std::array::from_fn(|d| {
        if dom.active[d] {
            let mut s = k.stencil(x[d], dom.lo[d], dom.dx[d]);
            s.first += g.ng[d] as i64 - g.off[d] as i64;
            s
        } else {
            FLAT
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coupled_kick_conserves_and_relaxes() {
        let (v, u, ts, eps) = (1.0, 0.0, 0.1, 2.0);
        for &h in &[1e-3, 0.05, 1.0, 1e4] {
            let v1 = coupled_kick(v, u, 0.0, ts, eps, h);
            // Gas velocity from momentum conservation (rho_g u + rho_d v const).
            let u1 = u + eps * (v - v1);
            let w = v1 - u1;
            let exact = (v - u) * (-(1.0 + eps) * h / ts).exp();
            assert!((w - exact).abs() < 1e-14, "h = {h}: {w} vs {exact}");
        }
        // Without dispersion it is the kick of the pair; in the stiff limit each particle
        // takes the centre-of-mass velocity of the mixture whatever its own velocity.
        assert_eq!(
            coupled_kick_dispersed(v, v, u, 0.0, ts, eps, 0.3),
            coupled_kick(v, u, 0.0, ts, eps, 0.3)
        );
        let (vbar, h) = (1.0, 1e6 * ts);
        for vi in [0.0, 1.0, 2.0] {
            let v1 = coupled_kick_dispersed(vi, vbar, u, 0.0, ts, eps, h);
            assert!((v1 - (u + eps * vbar) / (1.0 + eps)).abs() < 1e-15, "v = {vi}: {v1}");
        }
        // The mean velocity over a kick: the displacement of many short kicks of the particle,
        // the mean dust and the gas (which gets the drag's momentum).
        let (a, h) = (0.7, 0.2);
        let (n, mut x, mut vi, mut vb, mut ug) = (20000, 0.0, 2.0, 1.5, u);
        let dh = h / n as f64;
        for _ in 0..n {
            let v1 = coupled_kick_dispersed(vi, vb, ug, a, ts, eps, dh);
            let vb1 = coupled_kick(vb, ug, a, ts, eps, dh);
            ug -= eps * (vb1 - vb - a * dh);
            x += 0.5 * (vi + v1) * dh;
            (vi, vb) = (v1, vb1);
        }
        let vm = kick_mean_velocity(2.0, 1.5, u, a, ts, eps, h);
        assert!((x / h - vm).abs() < 1e-8, "{} vs {vm}", x / h);
        // Without dust mass it is the plain drag kick.
        let a = coupled_kick(0.3, 1.0, 0.2, 0.5, 0.0, 0.1);
        let b = super::super::drag::kick(0.3, 1.0, 0.2, 0.5, 0.1);
        assert!((a - b).abs() < 1e-15);
    }

    #[test]
    fn dispersed_kick_is_the_componentwise_kick() {
        // Soft and stiff kicks, with and without dust loading and acceleration.
        for &(ts, h, eps) in &[
            (0.1, 0.01, 0.0),
            (0.1, 0.05, 3.0),
            (1e-3, 0.2, 0.5),
            (2.0, 1e-6, 10.0),
            (0.3, 0.3, 1.0),
        ] {
            let dk = DispersedKick::new(ts, h);
            let (v, vbar, u, a) = ([0.3, -1.2, 2.0], [0.1, -1.0, 1.5], [-0.4, 0.2, 0.0], [0.0, 0.7, -2.5]);
            let (v1, vm) = dk.kick(v, vbar, u, a, eps);
            for q in 0..3 {
                let want = coupled_kick_dispersed(v[q], vbar[q], u[q], a[q], ts, eps, h);
                let want_m = kick_mean_velocity(v[q], vbar[q], u[q], a[q], ts, eps, h);
                let tol = 1e-14 * (1.0 + want.abs());
                assert!(
                    (v1[q] - want).abs() <= tol,
                    "ts {ts} h {h} eps {eps}: {} vs {want}",
                    v1[q]
                );
                assert!(
                    (vm[q] - want_m).abs() <= tol,
                    "ts {ts} h {h} eps {eps}: {} vs {want_m}",
                    vm[q]
                );
            }
        }
    }
}
