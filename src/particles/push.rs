//! The particle push of one block: gas quantities interpolated to the particles, the drag
//! kick, the drift, and the placement of a particle after its drift (domain boundaries and
//! the block that owns it).

use super::drag::{epstein, kick, KickFactors};
use super::kernel::{Stencil1, FLAT};
use super::{DragLaw, Kernel, Particles};
use crate::config::FluidKind;
use crate::fluid::{Block, Fluid, EN, MX, RHO};
use crate::mesh::{Boundary, Decomposition, Domain};

/// What a kick needs besides the particles and the gas.
#[derive(Debug, Clone)]
pub struct KickPar {
    /// Interpolation kernel.
    pub kernel: Kernel,
    /// Stopping-time law.
    pub law: DragLaw,
    /// Constant stopping time (drag = constant).
    pub t_stop: f64,
    /// Grain material density and radius (Epstein).
    pub grain: (f64, f64),
    /// External acceleration.
    pub accel: [f64; 3],
    /// The gas fluid of the drag.
    pub gas: Option<Fluid>,
}

/// The three components of `vel` interpolated at a particle's stencil (one walk over the
/// stencil for all three).
#[inline(always)]
fn interpolate3(g: &crate::mesh::BlockGeom, st: &[Stencil1; 3], vel: &[Vec<f64>; 3]) -> [f64; 3] {
    let mut s = [0.0; 3];
    let (sy, sz) = (g.nt[0], g.nt[0] * g.nt[1]);
    let base = st[0].first as usize + sy * st[1].first as usize + sz * st[2].first as usize;
    let (u0, u1, u2) = (&vel[0][..g.len], &vel[1][..g.len], &vel[2][..g.len]);
    for kz in 0..st[2].n {
        for ky in 0..st[1].n {
            let wzy = st[2].w[kz] * st[1].w[ky];
            let row = base + kz * sz + ky * sy;
            for kx in 0..st[0].n {
                let w = wzy * st[0].w[kx];
                let c = row + kx;
                s[0] += w * u0[c];
                s[1] += w * u1[c];
                s[2] += w * u2[c];
            }
        }
    }
    s
}

#[inline(always)]
fn stencils(dom: &Domain, k: Kernel, x: [f64; 3], off: [usize; 3], ng: [usize; 3]) -> [Stencil1; 3] {
    std::array::from_fn(|d| {
        if dom.active[d] {
            let mut s = k.stencil(x[d], dom.lo[d], dom.dx[d]);
            // Global to local (ghost-inclusive) cell index.
            s.first += ng[d] as i64 - off[d] as i64;
            s
        } else {
            FLAT
        }
    })
}

/// Gas density, velocity and sound speed interpolated at a particle.
#[inline]
pub fn gas_at(b: &Block, gas: &Fluid, st: &[Stencil1; 3], want_cs: bool) -> (f64, [f64; 3], f64) {
    let g = &b.geom;
    let len = g.len;
    let (mut rho, mut u, mut cs) = (0.0, [0.0; 3], 0.0);
    for kz in 0..st[2].n {
        for ky in 0..st[1].n {
            let wzy = st[2].w[kz] * st[1].w[ky];
            for kx in 0..st[0].n {
                let w = wzy * st[0].w[kx];
                let c = g.idx(
                    (st[0].first + kx as i64) as usize,
                    (st[1].first + ky as i64) as usize,
                    (st[2].first + kz as i64) as usize,
                );
                let r = b.u[(gas.var0 + RHO) * len + c];
                let ir = 1.0 / r;
                let m = [0, 1, 2].map(|q| b.u[(gas.var0 + MX + q) * len + c]);
                for q in 0..3 {
                    u[q] += w * m[q] * ir;
                }
                if want_cs {
                    rho += w * r;
                    let c2 = match gas.kind {
                        FluidKind::Adiabatic => {
                            let e = b.u[(gas.var0 + EN) * len + c];
                            (gas.gamma * gas.pressure(r, m, e) * ir).max(0.0).sqrt()
                        }
                        _ => gas.cs_iso,
                    };
                    cs += w * c2;
                }
            }
        }
    }
    (rho, u, cs)
}

/// The gas velocity of every cell of `b` (ghosts included), per component, into `vel`.
pub fn gas_velocity(b: &Block, gas: &Fluid, vel: &mut [Vec<f64>; 3]) {
    let len = b.geom.len;
    let rho = &b.u[(gas.var0 + RHO) * len..(gas.var0 + RHO + 1) * len];
    for q in 0..3 {
        let m = &b.u[(gas.var0 + MX + q) * len..(gas.var0 + MX + q + 1) * len];
        vel[q].resize(len, 0.0);
        for ((u, &mq), &r) in vel[q].iter_mut().zip(m).zip(rho) {
            *u = mq / r;
        }
    }
}

/// Kicks every particle of `p` (in block `b`) by `h`: drag toward the interpolated gas
/// velocity with the exact exponential update, plus the external acceleration. `vel` is
/// scratch for the gas velocity field.
pub fn kick_block(dom: &Domain, b: &Block, p: &mut Particles, par: &KickPar, h: f64, vel: &mut [Vec<f64>; 3]) {
    let (off, ng) = (b.geom.off, b.geom.ng);
    match (&par.gas, par.law) {
        (Some(gas), DragLaw::Constant) => {
            // The velocity field once per block, and the kick factors once for all.
            gas_velocity(b, gas, vel);
            let g = &b.geom;
            let ts = par.t_stop;
            let fac = KickFactors::new(h, ts);
            for i in 0..p.len() {
                let st = stencils(dom, par.kernel, [p.x[0][i], p.x[1][i], p.x[2][i]], off, ng);
                let u3 = interpolate3(g, &st, vel);
                for q in 0..3 {
                    p.v[q][i] = fac.apply(p.v[q][i], u3[q] + par.accel[q] * ts);
                }
            }
        }
        (Some(gas), DragLaw::Epstein) => {
            for i in 0..p.len() {
                let st = stencils(dom, par.kernel, [p.x[0][i], p.x[1][i], p.x[2][i]], off, ng);
                let (rho, u, cs) = gas_at(b, gas, &st, true);
                let ts = epstein(par.grain.0, par.grain.1, rho, cs);
                for q in 0..3 {
                    p.v[q][i] = kick(p.v[q][i], u[q], par.accel[q], ts, h);
                }
            }
        }
        _ => {
            for q in 0..3 {
                for v in p.v[q].iter_mut() {
                    *v = kick(*v, 0.0, par.accel[q], f64::INFINITY, h);
                }
            }
        }
    }
}

/// Moves every particle of `p` by `dt` along the active dimensions.
pub fn drift(dom: &Domain, p: &mut Particles, dt: f64) {
    for d in 0..3 {
        if dom.active[d] {
            for (x, v) in p.x[d].iter_mut().zip(&p.v[d]) {
                *x += v * dt;
            }
        }
    }
}

/// Where a particle goes after its drift.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Place {
    /// It belongs to this block.
    Block(usize),
    /// It left through an outflow face.
    Lost,
}

/// Applies the domain boundaries to a particle (periodic: wrap; reflecting: mirror position
/// and velocity; outflow: lost) and returns the block that owns it.
pub fn place(dom: &Domain, dec: &Decomposition, x: &mut [f64; 3], v: &mut [f64; 3]) -> Place {
    let mut bidx = [0usize; 3];
    for d in 0..3 {
        if !dom.active[d] {
            continue;
        }
        let (lo, hi) = (dom.lo[d], dom.hi[d]);
        if x[d] < lo || x[d] >= hi {
            let side = if x[d] < lo { 0 } else { 1 };
            match dom.bc[d][side] {
                Boundary::Outflow => return Place::Lost,
                Boundary::Periodic => {
                    let l = hi - lo;
                    if side == 0 {
                        x[d] += l;
                        if x[d] >= hi {
                            x[d] = lo;
                        }
                    } else {
                        x[d] -= l;
                        if x[d] < lo {
                            x[d] = lo;
                        }
                    }
                }
                Boundary::Reflecting => {
                    x[d] = if side == 0 { 2.0 * lo - x[d] } else { 2.0 * hi - x[d] };
                    v[d] = -v[d];
                    // A particle exactly on the high face belongs to the last cell.
                    if x[d] >= hi {
                        x[d] = hi - (hi - lo) * f64::EPSILON;
                    }
                    if x[d] < lo {
                        x[d] = lo;
                    }
                }
            }
        }
        let c = (((x[d] - lo) / dom.dx[d]).floor() as i64).clamp(0, dom.n[d] as i64 - 1) as usize;
        bidx[d] = c / dec.bsize[d];
    }
    Place::Block(bidx[0] + dec.nb[0] * (bidx[1] + dec.nb[1] * bidx[2]))
}

/// The block that owns a particle at `x` inside the domain.
pub fn owner_block(dom: &Domain, dec: &Decomposition, x: [f64; 3]) -> usize {
    let mut bidx = [0usize; 3];
    for d in 0..3 {
        if dom.active[d] {
            let c = (((x[d] - dom.lo[d]) / dom.dx[d]).floor() as i64).clamp(0, dom.n[d] as i64 - 1) as usize;
            bidx[d] = c / dec.bsize[d];
        }
    }
    bidx[0] + dec.nb[0] * (bidx[1] + dec.nb[1] * bidx[2])
}

/// Largest |v_d| per dimension over the particles of `p` (0 along inactive dimensions), and
/// whether all positions and velocities are finite.
pub fn max_speeds(dom: &Domain, p: &Particles) -> ([f64; 3], bool) {
    let mut vmax = [0.0f64; 3];
    let mut ok = true;
    for d in 0..3 {
        let mut r = 0.0f64;
        for (x, v) in p.x[d].iter().zip(&p.v[d]) {
            ok &= x.is_finite() && v.is_finite();
            let a = v.abs();
            r = if a > r { a } else { r };
        }
        if dom.active[d] {
            vmax[d] = r;
        }
    }
    (vmax, ok)
}

/// The particle step limit: the largest step in which no particle moves more than `frac`
/// of a cell along any active dimension, for particles whose speeds at the start of the
/// step are at most `vmax` (per dimension) under the constant acceleration `accel`.
///
/// A step moves a particle by dt times its velocity after the first half kick, at most
/// |v| + |a| dt/2 (the drag only pulls toward the gas velocity, which the gas CFL limits).
/// Along a dimension with a = 0 the limit is frac dx / |v|; with a != 0 it is the root of
/// |a| dt^2/2 + |v| dt = frac dx, dt = 2 frac dx / (|v| + sqrt(v^2 + 2 |a| frac dx)), finite
/// also for particles at rest. Infinite when nothing limits the step.
pub fn step_limit(dom: &Domain, vmax: [f64; 3], accel: [f64; 3], frac: f64) -> f64 {
    // Rate of the dimensions without acceleration (as frac / max |v|/dx).
    let mut r = 0.0f64;
    let mut dt = f64::INFINITY;
    for d in 0..3 {
        if !dom.active[d] {
            continue;
        }
        let a = accel[d].abs();
        if a == 0.0 {
            r = r.max(vmax[d] * (1.0 / dom.dx[d]));
        } else {
            let s = frac * dom.dx[d];
            let v = vmax[d];
            dt = dt.min(2.0 * s / (v + (v * v + 2.0 * a * s).sqrt()));
        }
    }
    if r > 0.0 {
        dt = dt.min(frac / r);
    }
    dt
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_domain_1d(n: usize) -> Domain {
        Domain {
            ndim: 1,
            n: [n, 1, 1],
            lo: [0.0; 3],
            hi: [1.0; 3],
            dx: [1.0 / n as f64, 1.0, 1.0],
            active: [true, false, false],
            bc: [[Boundary::Periodic; 2]; 3],
        }
    }

    #[test]
    fn step_limit_bounds_the_move() {
        let dom = unit_domain_1d(16);
        let dx = dom.dx[0];
        assert_eq!(step_limit(&dom, [0.0; 3], [0.0; 3], 0.5), f64::INFINITY);
        assert_eq!(
            step_limit(&dom, [2.0, 0.0, 0.0], [0.0, 7.0, 0.0], 0.5),
            0.5 / (2.0 / dx)
        );
        for v in [0.0, 0.1, 1.0, 30.0] {
            for a in [-100.0, -1.0, 1e-3, 5.0] {
                let dt = step_limit(&dom, [v, 0.0, 0.0], [a, 0.0, 0.0], 0.5);
                let mv = (v + 0.5 * a.abs() * dt) * dt;
                assert!(
                    dt.is_finite() && (mv / (0.5 * dx) - 1.0).abs() < 1e-12,
                    "v {v} a {a}: {mv}"
                );
            }
        }
    }
}
