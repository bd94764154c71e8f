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
//! its neighbours whose kernels reach in, always in the order of particle ids.

use super::kernel::{Stencil1, FLAT};
use super::{Kernel, Particle};
use crate::mesh::{BlockGeom, Domain};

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

/// Adds `value × weight` of a particle's stencil to the interior cells of `g` in `arr`
/// (cells outside the interior belong to other blocks and are skipped).
#[inline]
pub fn deposit(g: &BlockGeom, st: &[Stencil1; 3], value: f64, arr: &mut [f64]) {
    for kz in 0..st[2].n {
        let lz = st[2].first + kz as i64;
        if lz < g.ng[2] as i64 || lz >= (g.ng[2] + g.n[2]) as i64 {
            continue;
        }
        for ky in 0..st[1].n {
            let ly = st[1].first + ky as i64;
            if ly < g.ng[1] as i64 || ly >= (g.ng[1] + g.n[1]) as i64 {
                continue;
            }
            let wzy = st[2].w[kz] * st[1].w[ky];
            for kx in 0..st[0].n {
                let lx = st[0].first + kx as i64;
                if lx < g.ng[0] as i64 || lx >= (g.ng[0] + g.n[0]) as i64 {
                    continue;
                }
                let c = g.idx(lx as usize, ly as usize, lz as usize);
                arr[c] += value * (wzy * st[0].w[kx]);
            }
        }
    }
}

/// Interpolates `arr` at a particle's stencil.
#[inline]
pub fn interpolate(g: &BlockGeom, st: &[Stencil1; 3], arr: &[f64]) -> f64 {
    let mut s = 0.0;
    for kz in 0..st[2].n {
        for ky in 0..st[1].n {
            let wzy = st[2].w[kz] * st[1].w[ky];
            for kx in 0..st[0].n {
                let c = g.idx(
                    (st[0].first + kx as i64) as usize,
                    (st[1].first + ky as i64) as usize,
                    (st[2].first + kz as i64) as usize,
                );
                s += wzy * st[0].w[kx] * arr[c];
            }
        }
    }
    s
}

/// Indices of `list` in increasing id order.
pub fn id_order(list: &[Particle], order: &mut Vec<usize>) {
    order.clear();
    order.extend(0..list.len());
    order.sort_unstable_by_key(|&i| list[i].id);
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
        // Without dust mass it is the plain drag kick.
        let a = coupled_kick(0.3, 1.0, 0.2, 0.5, 0.0, 0.1);
        let b = super::super::drag::kick(0.3, 1.0, 0.2, 0.5, 0.1);
        assert!((a - b).abs() < 1e-15);
    }
}
