//! Constrained transport of the face-centred magnetic field by the advection–constraint steps
//! of Pen, Arras & Wong (2003), the magnetic part of the RTVD MHD scheme.
//!
//! Layout: component q of the field is stored at the lower q-face of each cell, in an array
//! of the block layout: `b[q * len + c]` is B_q at the face between cell c − e_q and cell c.
//! The faces of a block's interior are its cells' lower faces; the upper face of the last
//! interior cell belongs to the next block (it is that block's first lower face) and arrives
//! with the ghost exchange, so a face shared by two blocks has one owner and both hold the
//! same value.
//!
//! The step along direction d moves each transverse component B_t with the velocity v_d:
//! the flux w = v_d B_t on the edges between the t-faces of neighbouring cells along d is the
//! same number for the two updates it enters,
//!
//!   B_t -= dt/dx_d (w(c + e_d) − w(c)),     B_d += dt/dx_t (w(c + e_t) − w(c)),
//!
//! so the discrete divergence of every cell is unchanged (up to round-off): the terms of the
//! two updates cancel pairwise. Along d the flux is upwinded, second order in space and time
//! as in the RTVD kernel: a first-order half step, then the full step with the limited
//! linear extrapolation of the half-step values to the edge. The velocity on an edge is the
//! average of the velocities of the four cells around it (two along an inactive dimension).
//! Along an inactive d the field does not move, but the constraint part still acts: in a 1-D
//! run the step "along y" adds d(v_y B_x)/dx to B_y.

use crate::mesh::BlockGeom;
use crate::rtvd::{Lim, Limiter};

/// Scratch of the step, sized once and reused (block layout).
#[derive(Debug, Default, Clone)]
pub struct CtWork {
    /// Velocity v_d on the edges.
    ve: Vec<f64>,
    /// First-order edge fluxes.
    w1: Vec<f64>,
    /// Half-step field.
    bh: Vec<f64>,
    /// Second-order edge fluxes w.
    w: Vec<f64>,
}

/// One advection–constraint step of `dt` along `d` for the face field `b` (3 components of
/// block layout) with the cell-centred velocity component `vd` = v_d (block layout). The
/// ghosts of `b` and `vd` must be current to the depth of the stencil (3 cells along d, 1
/// along the others). Updates the faces the block owns (the lower faces of its interior
/// cells).
///
/// Every pass runs over one flat range of the block array with fixed offsets to the
/// neighbours (`sd` along d, `stt` along t), so that it vectorises; the range spans the
/// interior cells and the upper faces, and the ghost-row positions inside it are computed
/// and never used. The blocks' four ghost layers keep every offset inside the array.
#[allow(clippy::too_many_arguments)]
pub fn ct_step(
    g: &BlockGeom,
    active: [bool; 3],
    dx: [f64; 3],
    b: &mut [f64],
    vd: &[f64],
    d: usize,
    dt: f64,
    lim: Limiter,
    work: &mut CtWork,
) {
    use crate::rtvd::{MinmodL, MoncenL, SuperbeeL, VanLeerL};
    match lim {
        Limiter::VanLeer => ct_step_lim::<VanLeerL>(g, active, dx, b, vd, d, dt, work),
        Limiter::Minmod => ct_step_lim::<MinmodL>(g, active, dx, b, vd, d, dt, work),
        Limiter::Moncen => ct_step_lim::<MoncenL>(g, active, dx, b, vd, d, dt, work),
        Limiter::Superbee => ct_step_lim::<SuperbeeL>(g, active, dx, b, vd, d, dt, work),
    }
}

#[allow(clippy::too_many_arguments)]
fn ct_step_lim<L: Lim>(
    g: &BlockGeom,
    active: [bool; 3],
    dx: [f64; 3],
    b: &mut [f64],
    vd: &[f64],
    d: usize,
    dt: f64,
    work: &mut CtWork,
) {
    let len = g.len;
    assert!(b.len() >= 3 * len && vd.len() >= len);
    let st = g.strides();
    let CtWork { ve, w1, bh, w } = work;
    for a in [&mut *ve, &mut *w1, &mut *bh, &mut *w] {
        a.resize(len, 0.0);
    }
    // The interior as one flat range.
    let lo = g.idx(g.ng[0], g.ng[1], g.ng[2]);
    let hi = g.idx(g.ng[0] + g.n[0] - 1, g.ng[1] + g.n[1] - 1, g.ng[2] + g.n[2] - 1) + 1;
    let sd = if active[d] { st[d] } else { 0 };
    for t in (0..3).filter(|&t| t != d) {
        let stt = if active[t] { st[t] } else { 0 };
        // Edge fluxes on [lo, whi): the interior edges and those of the upper faces.
        let whi = hi + sd.max(stt);
        // The velocity on the t-faces: the average across the face (along an inactive t,
        // the cell's own).
        let vf = |c: usize| if stt > 0 { 0.5 * (vd[c - stt] + vd[c]) } else { vd[c] };
        let (cd, ct) = (dt / dx[d], dt / dx[t]);
        let (bt0, bd0) = (t * len, d * len);
        // The interior rows, in the order of the flat index; `upd` applies the updates of
        // the rows that end before `limit` (their fluxes are complete).
        let rows = (g.ng[2]..g.ng[2] + g.n[2])
            .flat_map(|k| (g.ng[1]..g.ng[1] + g.n[1]).map(move |j| (j, k)))
            .map(|(j, k)| g.idx(g.ng[0], j, k));
        let mut rows = rows.peekable();
        let n0 = g.n[0];
        let mut upd = |b: &mut [f64], w: &[f64], limit: usize| {
            while let Some(&r) = rows.peek() {
                if r + n0 + sd.max(stt) > limit {
                    break;
                }
                rows.next();
                let w0 = &w[r..r + n0];
                if sd > 0 {
                    let wp = &w[r + sd..r + sd + n0];
                    let out = &mut b[bt0 + r..bt0 + r + n0];
                    for i in 0..n0 {
                        out[i] -= cd * (wp[i] - w0[i]);
                    }
                }
                if stt > 0 {
                    let wp = &w[r + stt..r + stt + n0];
                    let out = &mut b[bd0 + r..bd0 + r + n0];
                    for i in 0..n0 {
                        out[i] += ct * (wp[i] - w0[i]);
                    }
                }
            }
        };
        if sd == 0 {
            let bt = &b[t * len..(t + 1) * len];
            for c in lo..whi {
                w[c] = vf(c) * bt[c];
            }
            upd(b, w, usize::MAX);
            continue;
        }
        assert!(lo >= 3 * sd + stt && whi + 2 * sd <= len);
        let hdt = 0.5 * dt / dx[d];
        // The passes run as a pipeline over windows of CHUNK cells, each pass behind the
        // one it reads by the reach of its stencil, so that the scratch arrays are read
        // while still in cache; the updates of B_t trail every read of it. Inner loops run
        // over equal-length slices (no bounds checks) and select instead of branching, so
        // that they vectorise.
        const CHUNK: usize = 2048;
        let clip = |a: usize, b: usize, lo: usize, hi: usize| (a.max(lo), b.min(hi));
        let mut pos = lo - 2 * sd;
        while pos < whi + 4 * sd {
            let bt = &b[t * len..(t + 1) * len];
            // Edge velocity and first-order upwind fluxes on [lo - 2 sd, whi + 2 sd).
            let (a0, a1) = clip(pos, pos + CHUNK, lo - 2 * sd, whi + 2 * sd);
            if a1 > a0 {
                let n = a1 - a0;
                let (bm, b0) = (&bt[a0 - sd..a1 - sd], &bt[a0..a1]);
                let (ve, w1) = (&mut ve[a0..a1], &mut w1[a0..a1]);
                let (v0, vm) = (&vd[a0..a1], &vd[a0 - sd..a1 - sd]);
                if stt > 0 {
                    let (v0t, vmt) = (&vd[a0 - stt..a1 - stt], &vd[a0 - sd - stt..a1 - sd - stt]);
                    for i in 0..n {
                        let v = 0.5 * (0.5 * (vmt[i] + vm[i]) + 0.5 * (v0t[i] + v0[i]));
                        ve[i] = v;
                        w1[i] = v * if v > 0.0 { bm[i] } else { b0[i] };
                    }
                } else {
                    for i in 0..n {
                        let v = 0.5 * (vm[i] + v0[i]);
                        ve[i] = v;
                        w1[i] = v * if v > 0.0 { bm[i] } else { b0[i] };
                    }
                }
            }
            // Half step on [lo - 2 sd, whi + sd).
            let (a0, a1) = clip(pos.saturating_sub(sd), pos + CHUNK - sd, lo - 2 * sd, whi + sd);
            if a1 > a0 {
                let n = a1 - a0;
                let (b0, f0, fp) = (&bt[a0..a1], &w1[a0..a1], &w1[a0 + sd..a1 + sd]);
                let h = &mut bh[a0..a1];
                for i in 0..n {
                    h[i] = b0[i] - hdt * (fp[i] - f0[i]);
                }
            }
            // Second-order fluxes from the limited half-step field on [lo, whi).
            let c1 = (pos + CHUNK).saturating_sub(2 * sd);
            let (a0, a1) = clip(pos.saturating_sub(2 * sd), c1, lo, whi);
            if a1 > a0 {
                let n = a1 - a0;
                let (hmm, hm, h0, hp) = (
                    &bh[a0 - 2 * sd..a1 - 2 * sd],
                    &bh[a0 - sd..a1 - sd],
                    &bh[a0..a1],
                    &bh[a0 + sd..a1 + sd],
                );
                let (ve, w) = (&ve[a0..a1], &mut w[a0..a1]);
                for i in 0..n {
                    let right = hm[i] + 0.5 * L::lim(h0[i] - hm[i], hm[i] - hmm[i]);
                    let left = h0[i] - 0.5 * L::lim(hp[i] - h0[i], h0[i] - hm[i]);
                    let v = ve[i];
                    w[i] = v * if v > 0.0 { right } else { left };
                }
            }
            // B_t along d, then the constraint: B_d along t, for the rows whose fluxes are
            // all there.
            upd(b, w, c1.min(whi));
            pos += CHUNK;
        }
        upd(b, w, usize::MAX);
    }
}

/// The largest |div B| dx / |B| over the interior cells of a block (|B| the largest face
/// value of the block; 0 for a zero field): the measure of how well the field is kept
/// solenoidal.
pub fn max_rel_divergence(g: &BlockGeom, active: [bool; 3], dx: [f64; 3], b: &[f64]) -> f64 {
    let (d, bmax) = max_divergence(g, active, dx, b);
    if bmax > 0.0 {
        d / bmax
    } else {
        0.0
    }
}

/// The largest |div B| dx (dx the smallest cell width) over the interior cells of a block,
/// and the largest |face value| there, to be combined over blocks.
pub fn max_divergence(g: &BlockGeom, active: [bool; 3], dx: [f64; 3], b: &[f64]) -> (f64, f64) {
    let len = g.len;
    let st = g.strides();
    let mut bmax = 0.0f64;
    let mut dmax = 0.0f64;
    let h = (0..3)
        .filter(|&e| active[e])
        .map(|e| dx[e])
        .fold(f64::INFINITY, f64::min);
    for k in g.ng[2]..g.ng[2] + g.n[2] {
        for j in g.ng[1]..g.ng[1] + g.n[1] {
            for i in g.ng[0]..g.ng[0] + g.n[0] {
                let c = g.idx(i, j, k);
                let mut div = 0.0;
                for e in (0..3).filter(|&e| active[e]) {
                    div += (b[e * len + c + st[e]] - b[e * len + c]) / dx[e];
                    bmax = bmax.max(b[e * len + c].abs());
                }
                dmax = dmax.max(div.abs());
            }
        }
    }
    (dmax * h, bmax)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{Decomposition, Domain};

    /// A periodic unit-spaced domain with `n` cells per dimension on [lo, hi].
    fn domain(n: [usize; 3], lo: [f64; 3], hi: [f64; 3]) -> (Domain, BlockGeom) {
        let dom = Domain {
            ndim: n.iter().filter(|&&x| x > 1).count().max(1),
            n,
            lo,
            hi,
            dx: [0, 1, 2].map(|d| (hi[d] - lo[d]) / n[d] as f64),
            active: n.map(|x| x > 1),
            bc: [[crate::mesh::Boundary::Periodic; 2]; 3],
            shear_periodic: false,
        };
        let dec = Decomposition::new(&dom, Some(&[1, 1, 1][..dom.ndim]), 1).unwrap();
        let g = dec.blocks[0].clone();
        (dom, g)
    }

    /// Periodic ghost fill of `nv` arrays of block layout.
    fn periodic_fill(g: &BlockGeom, a: &mut [f64], nv: usize) {
        let wrap = |e: usize, l: usize| -> usize {
            if g.n[e] == 1 {
                return l;
            }
            let n = g.n[e] as i64;
            let i = l as i64 - g.ng[e] as i64;
            (i.rem_euclid(n) + g.ng[e] as i64) as usize
        };
        for v in 0..nv {
            for k in 0..g.nt[2] {
                for j in 0..g.nt[1] {
                    for i in 0..g.nt[0] {
                        let src = g.idx(wrap(0, i), wrap(1, j), wrap(2, k));
                        let dst = g.idx(i, j, k);
                        a[v * g.len + dst] = a[v * g.len + src];
                    }
                }
            }
        }
    }

    /// Face coordinate of the lower e-face of local cell index l, or the centre along other
    /// dimensions.
    fn coord(dom: &Domain, g: &BlockGeom, e: usize, l: usize, face: bool) -> f64 {
        let x = g.x_centre(dom, e, l);
        if face {
            x - 0.5 * dom.dx[e]
        } else {
            x
        }
    }

    /// Runs split steps (alternating x-y-z / z-y-x) with a uniform or given velocity.
    fn run(dom: &Domain, g: &BlockGeom, b: &mut [f64], v: &[f64], t_end: f64, cfl: f64) {
        let vmax: f64 = v.iter().fold(0.0, |a, x| a.max(x.abs()));
        let h = (0..3)
            .filter(|&e| dom.active[e])
            .map(|e| dom.dx[e])
            .fold(f64::INFINITY, f64::min);
        let steps = (t_end / (cfl * h / vmax.max(1e-30))).ceil() as usize;
        let dt = t_end / steps as f64;
        let mut work = CtWork::default();
        let mut vb = v.to_vec();
        for s in 0..steps {
            let order: [usize; 3] = if s % 2 == 0 { [0, 1, 2] } else { [2, 1, 0] };
            for d in order {
                periodic_fill(g, b, 3);
                periodic_fill(g, &mut vb, 3);
                let vd = &vb[d * g.len..(d + 1) * g.len];
                ct_step(g, dom.active, dom.dx, b, vd, d, dt, Limiter::VanLeer, &mut work);
            }
        }
        periodic_fill(g, b, 3);
    }

    /// By = sin(2 pi x) carried by v_x = 1 once across a periodic line: second order.
    #[test]
    fn advection_along_x_second_order() {
        let mut errs = vec![];
        for n in [32usize, 64, 128, 256] {
            let (dom, g) = domain([n, 1, 1], [0.0; 3], [1.0; 3]);
            let mut b = vec![0.0; 3 * g.len];
            let mut v = vec![0.0; 3 * g.len];
            let mut b0 = vec![];
            for i in 0..g.nt[0] {
                let c = g.idx(i, 0, 0);
                let x = coord(&dom, &g, 0, i, false);
                b[c] = 0.7; // Bx, constant
                b[g.len + c] = (2.0 * std::f64::consts::PI * x).sin();
                v[c] = 1.0;
            }
            for i in g.ng[0]..g.ng[0] + n {
                b0.push(b[g.len + g.idx(i, 0, 0)]);
            }
            run(&dom, &g, &mut b, &v, 1.0, 0.5);
            let e: f64 = (0..n)
                .map(|i| (b[g.len + g.idx(i + g.ng[0], 0, 0)] - b0[i]).abs())
                .sum::<f64>()
                / n as f64;
            // Bx stays constant in 1D.
            assert!((g.ng[0]..g.ng[0] + n).all(|i| (b[g.idx(i, 0, 0)] - 0.7).abs() < 1e-15));
            errs.push(e);
        }
        let orders: Vec<f64> = errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
        assert!(orders.iter().all(|&o| o > 1.8), "errors {errs:?}, orders {orders:?}");
    }

    /// In 1D, v_y = V sin(2 pi x) shearing a constant Bx: dBy/dt = Bx dv_y/dx exactly (the
    /// constraint part of the step along the inactive y), second order.
    #[test]
    fn shear_of_bx_grows_by_in_1d() {
        let (v0, bx, t) = (0.3, 0.8, 0.1);
        let mut errs = vec![];
        for n in [32usize, 64, 128] {
            let (dom, g) = domain([n, 1, 1], [0.0; 3], [1.0; 3]);
            let mut b = vec![0.0; 3 * g.len];
            let mut v = vec![0.0; 3 * g.len];
            for i in 0..g.nt[0] {
                let c = g.idx(i, 0, 0);
                b[c] = bx;
                v[g.len + c] = v0 * (2.0 * std::f64::consts::PI * coord(&dom, &g, 0, i, false)).sin();
            }
            // v_x = 0: no step length from it; take dt from v_y.
            run(&dom, &g, &mut b, &v, t, 0.5);
            let k = 2.0 * std::f64::consts::PI;
            let e: f64 = (g.ng[0]..g.ng[0] + n)
                .map(|i| {
                    let x = coord(&dom, &g, 0, i, false);
                    (b[g.len + g.idx(i, 0, 0)] - bx * v0 * k * (k * x).cos() * t).abs()
                })
                .sum::<f64>()
                / n as f64;
            errs.push(e);
        }
        let orders: Vec<f64> = errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
        assert!(
            errs[0] < 1e-3 && orders.iter().all(|&o| o > 1.8),
            "errors {errs:?}, orders {orders:?}"
        );
    }

    /// The field loop of Gardiner & Stone (2005) carried by v = (2, 1) once across the
    /// periodic box [-1, 1] x [-0.5, 0.5] at 64x32, 128x64 and 256x128: div B stays at
    /// round-off, the loop returns, and the magnetic energy lost to numerical dissipation (at
    /// the loop's edge and centre) halves with each doubling of the resolution.
    #[test]
    fn field_loop_keeps_div_b_and_returns() {
        let (a0, r0) = (1e-3, 0.3);
        let az = |x: f64, y: f64| {
            let r = (x * x + y * y).sqrt();
            if r < r0 {
                a0 * (r0 - r)
            } else {
                0.0
            }
        };
        let (mut errs, mut loss): (Vec<f64>, Vec<f64>) = (vec![], vec![]);
        for n in [32usize, 64, 128] {
            let (dom, g) = domain([2 * n, n, 1], [-1.0, -0.5, 0.0], [1.0, 0.5, 1.0]);
            let (dx, dy) = (dom.dx[0], dom.dx[1]);
            let mut b = vec![0.0; 3 * g.len];
            let mut v = vec![0.0; 3 * g.len];
            for j in 0..g.nt[1] {
                for i in 0..g.nt[0] {
                    let c = g.idx(i, j, 0);
                    let (xf, yf) = (coord(&dom, &g, 0, i, true), coord(&dom, &g, 1, j, true));
                    // Bx = dA/dy on x-faces, By = -dA/dx on y-faces, from corner values.
                    b[c] = (az(xf, yf + dy) - az(xf, yf)) / dy;
                    b[g.len + c] = -(az(xf + dx, yf) - az(xf, yf)) / dx;
                    v[c] = 2.0;
                    v[g.len + c] = 1.0;
                }
            }
            let b0 = b.clone();
            assert!(max_rel_divergence(&g, dom.active, dom.dx, &b) < 1e-12);
            let energy = |b: &[f64]| -> f64 {
                let mut s = 0.0;
                for j in g.ng[1]..g.ng[1] + g.n[1] {
                    for i in g.ng[0]..g.ng[0] + g.n[0] {
                        let c = g.idx(i, j, 0);
                        let bxc = 0.5 * (b[c] + b[c + 1]);
                        let byc = 0.5 * (b[g.len + c] + b[g.len + c + g.nt[0]]);
                        s += 0.5 * (bxc * bxc + byc * byc) * dx * dy;
                    }
                }
                s
            };
            let e0 = energy(&b0);
            run(&dom, &g, &mut b, &v, 1.0, 0.4);
            let div = max_rel_divergence(&g, dom.active, dom.dx, &b);
            assert!(div < 1e-12, "N = {n}: |div B| dx / |B| = {div:e}");
            let e1 = energy(&b);
            let err: f64 = (0..2 * g.len).map(|c| (b[c] - b0[c]).abs()).sum::<f64>() / (2 * g.len) as f64;
            println!(
                "field loop {}x{n}: E/E0 = {:.4}, L1(B) = {err:.3e}, div = {div:.1e}",
                2 * n,
                e1 / e0
            );
            assert!(e1 < e0, "N = {n}: magnetic energy {e1} of {e0}");
            errs.push(err);
            loss.push(1.0 - e1 / e0);
        }
        // Measured: energy lost 34%, 16%, 8.6% (first order: the field jumps to zero at the
        // loop's edge); L1 error of the face field 2.5e-5, 1.7e-5, 1.0e-5.
        assert!(loss[2] < 0.1, "energy lost at 256x128: {loss:?}");
        assert!(
            loss.windows(2).all(|w| w[1] < 0.6 * w[0]),
            "energy loss does not halve: {loss:?}"
        );
        assert!(errs.windows(2).all(|w| w[1] < 0.8 * w[0]), "loop errors {errs:?}");
    }
}
