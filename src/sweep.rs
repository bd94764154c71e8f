//! Dimensional splitting: one directional sweep of one fluid over one block.
//!
//! The sweep hands the RTVD kernel its lines in place in the block array (see
//! [`crate::rtvd::Lines`]): an x sweep one plane of interior rows at a time, a y sweep the
//! interior x cells of a plane as lanes, a z sweep those of a row of planes. Floors are
//! applied to the interior afterwards, when the fluid has any.

use crate::config::FluidKind;
use crate::fluid::{Block, Fluid, EN, MX, RHO};
use crate::mesh::Domain;
use crate::rtvd::{rtvd_lines, Adiabatic, Dust, Ionized, Isothermal, Limiter, Lines, Workspace};

/// Scratch space of the sweeps.
pub type SweepWork = Workspace;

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
/// `bcen` is the cell-centred magnetic field of the block (3 components of block layout),
/// which the ionized fluid needs.
#[allow(clippy::too_many_arguments)]
pub fn sweep_block(
    dom: &Domain,
    b: &mut Block,
    fl: &Fluid,
    d: usize,
    dt: f64,
    limiter: Limiter,
    work: &mut SweepWork,
    floors: &mut FloorCount,
    bcen: Option<&[f64]>,
) {
    let smooth = fl.freezing_smooth;
    let dtdx = dt / dom.dx[d];
    match fl.kind {
        FluidKind::Adiabatic => {
            let e = Adiabatic {
                gamma: fl.gamma,
                smooth,
            };
            for_lines::<5>(b, fl, d, |u, len, vars, lines| {
                rtvd_lines(&e, limiter, u, len, vars, lines, dtdx, work, None)
            })
        }
        FluidKind::Isothermal => {
            let e = Isothermal { cs: fl.cs_iso, smooth };
            for_lines::<4>(b, fl, d, |u, len, vars, lines| {
                rtvd_lines(&e, limiter, u, len, vars, lines, dtdx, work, None)
            })
        }
        FluidKind::Dust => for_lines::<4>(b, fl, d, |u, len, vars, lines| {
            rtvd_lines(&Dust, limiter, u, len, vars, lines, dtdx, work, None)
        }),
        FluidKind::Ionized => {
            let e = Ionized {
                gamma: fl.gamma,
                smooth,
            };
            let bc = bcen.expect("the ionized fluid needs the cell-centred field");
            let avars = [d, (d + 1) % 3, (d + 2) % 3];
            for_lines::<5>(b, fl, d, |u, len, vars, lines| {
                rtvd_lines(&e, limiter, u, len, vars, lines, dtdx, work, Some((bc, avars)))
            })
        }
    }
    if fl.density_floor > 0.0 || fl.pressure_floor > 0.0 {
        let g = b.geom.clone();
        for k in g.ng[2]..g.ng[2] + g.n[2] {
            for j in g.ng[1]..g.ng[1] + g.n[1] {
                let r = g.idx(g.ng[0], j, k);
                floor_cells(b, fl, r..r + g.n[0], bcen, floors);
            }
        }
    }
}

/// Applies the floors to cells `cells` of block `b` (one run of a row): a branch-free scan
/// of the run (it vectorises) for any cell below a floor, with the pressure computed as
/// [`apply_floors`] computes it, and only then [`apply_floors`] cell by cell.
fn floor_cells(
    b: &mut Block,
    fl: &Fluid,
    cells: std::ops::Range<usize>,
    bcen: Option<&[f64]>,
    floors: &mut FloorCount,
) {
    let len = b.geom.len;
    let (dfl, pfl) = (fl.density_floor, fl.pressure_floor);
    let check_p = pfl > 0.0 && fl.kind.has_energy();
    let eb = |c: usize| {
        bcen.map_or(0.0, |a| {
            0.5 * (a[c].powi(2) + a[len + c].powi(2) + a[2 * len + c].powi(2))
        })
    };
    let (lo, hi) = (cells.start, cells.end);
    let var = |q: usize| &b.u[(fl.var0 + q) * len + lo..(fl.var0 + q) * len + hi];
    let rho = var(RHO);
    let mut low = 0u32;
    if dfl > 0.0 {
        low += rho.iter().map(|&r| (r < dfl) as u32).sum::<u32>();
    }
    if check_p {
        let (mx, my, mz, e) = (var(MX), var(MX + 1), var(MX + 2), var(EN));
        let gm1 = fl.gamma - 1.0;
        let zero = [0.0; 0];
        let (bx, by, bz): (&[f64], &[f64], &[f64]) = match bcen {
            Some(a) => (&a[lo..hi], &a[len + lo..len + hi], &a[2 * len + lo..2 * len + hi]),
            None => (&zero, &zero, &zero),
        };
        for i in 0..rho.len() {
            let eb = if bcen.is_some() {
                0.5 * (bx[i].powi(2) + by[i].powi(2) + bz[i].powi(2))
            } else {
                0.0
            };
            let p = gm1 * ((e[i] - eb) - 0.5 * (mx[i] * mx[i] + my[i] * my[i] + mz[i] * mz[i]) / rho[i]);
            low += (p < pfl) as u32;
        }
    }
    if low == 0 {
        return;
    }
    for c in cells {
        apply_floors(b, fl, c, floors, eb(c));
    }
}

/// Cells per call of the kernel in an x sweep: whole rows, as many as fit. The kernel's
/// scratch arrays (split fluxes of the initial and the half-step state, face fluxes: five
/// per variable) then stay in the core's L2 cache; a whole plane of a 128^3 block (3.5 MB of
/// scratch) does not, and was measured 1.6x slower.
const TILE_X: usize = 4096;

/// Cells per call of the kernel in a y or z sweep (lanes times line length), about.
const TILE_YZ: usize = 3072;

/// Rows of an x sweep per call of the kernel, rows being `nt0` cells long, `n1` in all.
fn tile_rows(nt0: usize, n1: usize) -> usize {
    (TILE_X / nt0).clamp(1, n1.max(1))
}

/// Lanes of a y or z sweep per call of the kernel, for `n0` lanes in all and lines `nl`
/// cells long: equal tiles, each a multiple of 8 lanes (whole cache lines) where `n0` allows.
fn tile_lanes(n0: usize, nl: usize) -> usize {
    let w = (TILE_YZ / nl).max(8).min(n0);
    let t = n0.div_ceil(w);
    n0.div_ceil(t).next_multiple_of(8).min(n0)
}

/// Calls `kernel` on every set of lines of a sweep of block `b` along `d`.
fn for_lines<const N: usize>(
    b: &mut Block,
    fl: &Fluid,
    d: usize,
    mut kernel: impl FnMut(&mut [f64], usize, &[usize; N], &Lines),
) {
    let g = b.geom.clone();
    let vars: [usize; N] = std::array::from_fn(|v| var_map(fl, d, v));
    let (nt0, s2) = (g.nt[0], g.nt[0] * g.nt[1]);
    let ks = g.ng[2]..g.ng[2] + g.n[2];
    match d {
        0 => {
            let rows = tile_rows(g.nt[0], g.n[1]);
            for k in ks {
                for j0 in (0..g.n[1]).step_by(rows) {
                    let j1 = (j0 + rows).min(g.n[1]);
                    let start = g.idx(g.ng[0], g.ng[1] + j0, k);
                    let end = g.idx(g.ng[0] + g.n[0] - 1, g.ng[1] + j1 - 1, k) + 1;
                    // The lines start 4 cells before the first interior cell of the tile
                    // (its row's ghosts), as far as the kernel may read.
                    let lines = Lines {
                        base: start - 4,
                        stride: 1,
                        lanes: 1,
                        l0: 4,
                        l1: 4 + end - start,
                    };
                    kernel(&mut b.u, g.len, &vars, &lines);
                }
            }
        }
        _ => {
            // Lines along d (stride `st`), one set per plane (y sweep) or row (z sweep) of
            // interior cells across d (`rows`, `across`: their first elements' distance),
            // in tiles of `w` lanes.
            let (st, rows, across) = if d == 1 {
                (nt0, ks, s2)
            } else {
                (s2, g.ng[1]..g.ng[1] + g.n[1], nt0)
            };
            let w = tile_lanes(g.n[0], g.nt[d]);
            for r in rows {
                for q0 in (0..g.n[0]).step_by(w) {
                    let lines = Lines {
                        base: r * across + g.ng[0] + q0,
                        stride: st,
                        lanes: w.min(g.n[0] - q0),
                        l0: g.ng[d],
                        l1: g.ng[d] + g.n[d],
                    };
                    kernel(&mut b.u, g.len, &vars, &lines);
                }
            }
        }
    }
}

/// Raises density and pressure of cell `c` of block `b` to the fluid's floors, counting each
/// (`eb`: the magnetic energy density of the cell, part of the ionized fluid's energy).
pub fn apply_floors(b: &mut Block, fl: &Fluid, c: usize, floors: &mut FloorCount, eb: f64) {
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
    if fl.pressure_floor > 0.0 && fl.kind.has_energy() {
        let rho = b.u[r * len + c];
        let m = [0, 1, 2].map(|q| b.u[(fl.var0 + MX + q) * len + c]);
        let e = b.u[(fl.var0 + EN) * len + c] - eb;
        let p = fl.pressure(rho, m, e);
        if p < fl.pressure_floor {
            let ek = 0.5 * (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]) / rho;
            b.u[(fl.var0 + EN) * len + c] = ek + eb + fl.pressure_floor / (fl.gamma - 1.0);
            floors.pressure += 1;
        }
    }
}

/// Raises the ionized fluid `fl` of block `b` to its floors in its interior cells and, with
/// `along = Some(d)`, the three ghost layers along d that a sweep along d reads: the
/// constrained-transport step changes the field, and with it the thermal pressure
/// E - rho v^2/2 - B^2/2, after the fluid sweep that applied the floors. `bcen` is the
/// cell-centred field, complete in those cells. Ghost cells hold copies of their owners'
/// cells, so the same rule gives them the same values; only interior cells are counted.
pub fn mhd_floors(
    b: &mut Block,
    fl: &Fluid,
    active: [bool; 3],
    along: Option<usize>,
    bcen: &[f64],
    floors: &mut FloorCount,
) {
    if fl.density_floor <= 0.0 && fl.pressure_floor <= 0.0 {
        return;
    }
    let g = b.geom.clone();
    let range = |e: usize| {
        let x = if along == Some(e) && active[e] { 3 } else { 0 };
        g.ng[e] - x..g.ng[e] + g.n[e] + x
    };
    let interior = |e: usize, i: usize| i >= g.ng[e] && i < g.ng[e] + g.n[e];
    let mut ghost = FloorCount::default();
    let xr = range(0);
    for k in range(2) {
        for j in range(1) {
            let r = g.idx(0, j, k);
            let row = r + xr.start..r + xr.end;
            if interior(1, j) && interior(2, k) {
                let i = r + g.ng[0]..r + g.ng[0] + g.n[0];
                floor_cells(b, fl, row.start..i.start, Some(bcen), &mut ghost);
                floor_cells(b, fl, i.clone(), Some(bcen), floors);
                floor_cells(b, fl, i.end..row.end, Some(bcen), &mut ghost);
            } else {
                floor_cells(b, fl, row, Some(bcen), &mut ghost);
            }
        }
    }
}
