//! Dimensional splitting: lines of cells are taken out of the blocks into pencil bundles, the
//! RTVD kernel advances them, and the interior is put back.
//!
//! x sweeps take one row at a time (a contiguous line, W = 1); y and z sweeps take a tile of
//! [`TILE`] neighbouring x cells at once (W = TILE), so every copy moves contiguous runs and
//! the kernel's inner loops run along x. Floors are applied when the interior is put back.

use crate::config::FluidKind;
use crate::fluid::{Block, Fluid, EN, MX, RHO};
use crate::mesh::Domain;
use crate::rtvd::{rtvd_step, Adiabatic, Dust, Isothermal, Limiter, Workspace};

/// Width of the pencil bundles of y and z sweeps (x cells side by side).
pub const TILE: usize = 16;

/// Scratch space of the sweeps: the bundle and the kernel's work arrays.
#[derive(Debug, Default)]
pub struct SweepWork {
    buf: Vec<f64>,
    ws: Workspace,
}

/// Floors applied during a sweep, per fluid (density, pressure).
#[derive(Debug, Default, Clone, Copy)]
pub struct FloorCount {
    /// Cells whose density was raised to the floor.
    pub density: u64,
    /// Cells whose pressure was raised to the floor.
    pub pressure: u64,
}

/// Block variable of sweep-order variable `v` (density, normal and transverse momenta,
/// energy) for a sweep along `d`.
#[inline]
fn var_map(fl: &Fluid, d: usize, v: usize) -> usize {
    fl.var0
        + match v {
            0 => RHO,
            1 => MX + d,
            2 => MX + (d + 1) % 3,
            3 => MX + (d + 2) % 3,
            _ => EN,
        }
}

/// Advances fluid `fl` of block `b` along `d` by `dt` (ghosts along `d` must be current).
pub fn sweep_block(
    dom: &Domain,
    b: &mut Block,
    fl: &Fluid,
    d: usize,
    dt: f64,
    limiter: Limiter,
    work: &mut SweepWork,
    floors: &mut FloorCount,
) {
    let smooth = fl.freezing_smooth;
    match fl.kind {
        FluidKind::Adiabatic => {
            let e = Adiabatic {
                gamma: fl.gamma,
                smooth,
            };
            sweep_generic::<5, _>(dom, b, fl, d, dt, work, floors, |u, l, w, dtdx, ws| {
                rtvd_step::<5, _>(&e, limiter, u, l, w, dtdx, ws)
            })
        }
        FluidKind::Isothermal => {
            let e = Isothermal { cs: fl.cs_iso, smooth };
            sweep_generic::<4, _>(dom, b, fl, d, dt, work, floors, |u, l, w, dtdx, ws| {
                rtvd_step::<4, _>(&e, limiter, u, l, w, dtdx, ws)
            })
        }
        FluidKind::Dust => sweep_generic::<4, _>(dom, b, fl, d, dt, work, floors, |u, l, w, dtdx, ws| {
            rtvd_step::<4, _>(&Dust, limiter, u, l, w, dtdx, ws)
        }),
    }
}

#[allow(clippy::too_many_arguments)]
fn sweep_generic<const N: usize, K>(
    dom: &Domain,
    b: &mut Block,
    fl: &Fluid,
    d: usize,
    dt: f64,
    work: &mut SweepWork,
    floors: &mut FloorCount,
    kernel: K,
) where
    K: Fn(&mut [f64], usize, usize, f64, &mut Workspace),
{
    let g = b.geom.clone();
    let len = g.len;
    let dtdx = dt / dom.dx[d];
    let l = g.nt[d];
    let ng = g.ng[d];
    let vars: [usize; N] = std::array::from_fn(|v| var_map(fl, d, v));
    let st = g.strides()[d];
    // The two transverse loops, and the tile width along x.
    let (w_max, outer): (usize, [usize; 2]) = match d {
        0 => (1, [1, 2]),
        1 => (TILE, [0, 2]),
        _ => (TILE, [0, 1]),
    };
    let SweepWork { buf, ws } = work;
    if buf.len() < N * l * w_max {
        buf.resize(N * l * w_max, 0.0);
    }
    let (o1, o2) = (outer[0], outer[1]);
    // For d = 0 the loops are (j, k); for d = 1, 2 the first loop runs over x tiles.
    let mut a = g.ng[o1];
    while a < g.ng[o1] + g.n[o1] {
        let w = if d == 0 { 1 } else { TILE.min(g.ng[0] + g.n[0] - a) };
        for c in g.ng[o2]..g.ng[o2] + g.n[o2] {
            // First cell of the bundle (line index 0, lane 0).
            let mut ijk = [0usize; 3];
            ijk[o1] = a;
            ijk[o2] = c;
            ijk[d] = 0;
            let base = g.idx(ijk[0], ijk[1], ijk[2]);
            let m = l * w;
            let bb = &mut buf[..N * m];
            // Gather.
            for (v, &bv) in vars.iter().enumerate() {
                let src = &b.u[bv * len..(bv + 1) * len];
                let dstv = &mut bb[v * m..(v + 1) * m];
                for li in 0..l {
                    let s = base + li * st;
                    dstv[li * w..(li + 1) * w].copy_from_slice(&src[s..s + w]);
                }
            }
            kernel(bb, l, w, dtdx, ws);
            // Scatter the interior.
            for (v, &bv) in vars.iter().enumerate() {
                let dst = &mut b.u[bv * len..(bv + 1) * len];
                let srcv = &bb[v * m..(v + 1) * m];
                for li in ng..ng + g.n[d] {
                    let s = base + li * st;
                    dst[s..s + w].copy_from_slice(&srcv[li * w..(li + 1) * w]);
                }
            }
            if fl.density_floor > 0.0 || fl.pressure_floor > 0.0 {
                for li in ng..ng + g.n[d] {
                    for q in 0..w {
                        apply_floors(b, fl, base + li * st + q, floors);
                    }
                }
            }
        }
        a += w;
    }
}

/// Raises density and pressure of cell `c` of block `b` to the fluid's floors, counting each.
fn apply_floors(b: &mut Block, fl: &Fluid, c: usize, floors: &mut FloorCount) {
    let len = b.geom.len;
    let r = fl.var0 + RHO;
    if fl.density_floor > 0.0 && b.u[r * len + c] < fl.density_floor {
        // A floored cell is set at rest: its velocity, m / rho with rho at the round-off
        // level, carries no information.
        b.u[r * len + c] = fl.density_floor;
        for q in 0..3 {
            b.u[(fl.var0 + MX + q) * len + c] = 0.0;
        }
        floors.density += 1;
    }
    if fl.pressure_floor > 0.0 && fl.kind == FluidKind::Adiabatic {
        let rho = b.u[r * len + c];
        let m = [0, 1, 2].map(|q| b.u[(fl.var0 + MX + q) * len + c]);
        let e = b.u[(fl.var0 + EN) * len + c];
        let p = fl.pressure(rho, m, e);
        if p < fl.pressure_floor {
            let ek = 0.5 * (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]) / rho;
            b.u[(fl.var0 + EN) * len + c] = ek + fl.pressure_floor / (fl.gamma - 1.0);
            floors.pressure += 1;
        }
    }
}
