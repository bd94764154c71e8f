//! Dimensional splitting: one directional sweep of one fluid over one block.
//!
//! The sweep hands the RTVD kernel its lines in place in the block array (see
//! [`crate::rtvd::Lines`]), in tiles sized for the L2 cache: an x sweep a few interior rows
//! of a plane as one line, a y or z sweep lanes of interior x cells of a plane or row of
//! planes. Floors, when the fluid has any, act on each tile as the kernel advances it. A
//! sweep may advance only a part of the block ([`Part`]), for the overlapped exchange.

use crate::config::FluidKind;
use crate::fluid::{Block, Fluid, Solver, EN, MX, RHO};
use crate::godunov::{godunov_lines, AdiabaticGas, GodunovWork, IsothermalGas};
use crate::mesh::{BlockGeom, Domain};
use crate::rtvd::{rtvd_lines, Adiabatic, Dust, Ionized, Isothermal, Limiter, Lines, Workspace};
use smallvec::SmallVec;
use std::ops::Range;

/// Scratch space of the sweeps: the RTVD kernel's and the HLLC sweeps'.
#[derive(Debug, Default, Clone)]
pub struct SweepWork {
    /// Scratch of the RTVD kernel.
    pub rtvd: Workspace,
    /// Scratch of the HLLC sweeps of the gas fluids.
    pub godunov: GodunovWork,
    /// When set (a block-layout array of every block variable), an x sweep records there the
    /// fluxes its update used through the two x faces of the block, per row: the low face's
    /// of variable v at the row's first interior cell, the high face's at its last (the
    /// shear-periodic faces' flux correction reads them).
    pub faces: Option<Vec<f64>>,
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

/// The interior cells of a block that a sweep advances. Lines along the sweep direction are
/// independent of each other, so a sweep done in parts gives the same bits as a whole one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    /// Every interior cell.
    All,
    /// The cells within `depth` of the two block faces normal to `e` (the ones a ghost
    /// exchange along `e` sends to the neighbours).
    Faces { e: usize, depth: usize },
    /// The other cells: more than `depth` away from both faces normal to `e`.
    Inner { e: usize, depth: usize },
}

impl Part {
    /// The index ranges (counted from the first interior cell) of the part along dimension
    /// `q`, which has `n` interior cells.
    fn ranges(self, q: usize, n: usize) -> SmallVec<[Range<usize>; 2]> {
        let mut r = SmallVec::new();
        match self {
            Part::Faces { e, depth } if e == q => {
                let a = depth.min(n);
                let b = n.saturating_sub(depth).max(a);
                r.push(0..a);
                if b < n {
                    r.push(b..n);
                }
            }
            Part::Inner { e, depth } if e == q => {
                if n > 2 * depth {
                    r.push(depth..n - depth);
                }
            }
            _ => r.push(0..n),
        }
        r
    }
}

/// Advances fluid `fl` of block `b` along `d` by `dt` (ghosts along `d` must be current),
/// in the cells of `part` (which must not restrict `d` itself). `bcen` is the cell-centred
/// magnetic field of the block (3 components of block layout), which the ionized fluid
/// needs. `poll` is called after each set of lines (to let messages progress).
///
/// The floors are applied to each set of lines right after the kernel advanced it, while
/// its cells are in cache (the same cells and the same rule as a pass over the block after
/// the sweep: every cell is read by its own set of lines only). With `floors_before`, they
/// are applied to the lines' cells, and the three ghost cells at each end, before the kernel
/// too: after a field step, which changes the thermal pressure (see [`mhd_floors`]; only the
/// interior cells are counted).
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
    part: Part,
    poll: &mut dyn FnMut(),
    floors_before: bool,
) {
    debug_assert!(!matches!(part, Part::Faces { e, .. } | Part::Inner { e, .. } if e == d));
    let smooth = fl.freezing_smooth;
    let fs = FloorSet {
        fl,
        d,
        bcen,
        on: fl.density_floor > 0.0 || fl.pressure_floor > 0.0,
        before: floors_before,
    };
    let mut ghost = FloorCount::default();
    let mut s = LineSweep {
        limiter,
        dtdx: dt / dom.dx[d],
        work,
        fs,
        floors,
        ghost: &mut ghost,
    };
    let dtdx = s.dtdx;
    match fl.kind {
        FluidKind::Adiabatic if fl.solver == Solver::Hllc => {
            let g = AdiabaticGas { gamma: fl.gamma };
            for_lines::<5>(b, fl, d, part, poll, |b, vars, lines| {
                s.run_with(b, vars, lines, true, |u, len, work| {
                    godunov_lines(&g, limiter, u, len, vars, lines, dtdx, &mut work.godunov)
                })
            })
        }
        FluidKind::Isothermal if fl.solver == Solver::Hllc => {
            let g = IsothermalGas { cs: fl.cs_iso };
            for_lines::<4>(b, fl, d, part, poll, |b, vars, lines| {
                s.run_with(b, vars, lines, true, |u, len, work| {
                    godunov_lines(&g, limiter, u, len, vars, lines, dtdx, &mut work.godunov)
                })
            })
        }
        FluidKind::Adiabatic => {
            let e = Adiabatic {
                gamma: fl.gamma,
                smooth,
            };
            for_lines::<5>(b, fl, d, part, poll, |b, vars, lines| s.run(&e, b, vars, lines, None))
        }
        FluidKind::Isothermal => {
            let e = Isothermal { cs: fl.cs_iso, smooth };
            for_lines::<4>(b, fl, d, part, poll, |b, vars, lines| s.run(&e, b, vars, lines, None))
        }
        FluidKind::Dust => for_lines::<4>(b, fl, d, part, poll, |b, vars, lines| {
            s.run(&Dust, b, vars, lines, None)
        }),
        FluidKind::Ionized => {
            let e = Ionized {
                gamma: fl.gamma,
                smooth,
            };
            let bc = bcen.expect("the ionized fluid needs the cell-centred field");
            let avars = [d, (d + 1) % 3, (d + 2) % 3];
            // With mhd.flux = "hlld" the ionized fluid takes the unsplit step instead.
            debug_assert!(fl.solver != Solver::Hlld, "HLLD runs in the unsplit step");
            for_lines::<5>(b, fl, d, part, poll, |b, vars, lines| {
                s.run(&e, b, vars, lines, Some((bc, avars)))
            })
        }
    }
}

/// The floors a sweep applies, and where.
#[derive(Clone, Copy)]
struct FloorSet<'a> {
    fl: &'a Fluid,
    d: usize,
    bcen: Option<&'a [f64]>,
    /// Whether the fluid has floors.
    on: bool,
    /// Whether they also act before the kernel.
    before: bool,
}

/// One sweep's kernel settings and floor counters, applied set of lines by set of lines.
struct LineSweep<'a> {
    limiter: Limiter,
    dtdx: f64,
    work: &'a mut SweepWork,
    fs: FloorSet<'a>,
    floors: &'a mut FloorCount,
    ghost: &'a mut FloorCount,
}

impl LineSweep<'_> {
    /// Floors before (if asked), the RTVD kernel, floors after, on the set of lines `lines`.
    fn run<const N: usize, E: crate::rtvd::LineFlux<N>>(
        &mut self,
        eos: &E,
        b: &mut Block,
        vars: &[usize; N],
        lines: &Lines,
        aux: Option<(&[f64], [usize; 3])>,
    ) {
        let (limiter, dtdx) = (self.limiter, self.dtdx);
        self.run_with(b, vars, lines, false, |u, len, work| {
            rtvd_lines(eos, limiter, u, len, vars, lines, dtdx, &mut work.rtvd, aux)
        });
    }

    /// Floors before (if asked), `kernel(u, vstride, work)`, floors after, on the set of
    /// lines `lines` (of block variables `vars`); the face fluxes recorded if asked
    /// ([`SweepWork::faces`]) from the HLLC kernel's scratch (`godunov`) or the RTVD one's.
    fn run_with(
        &mut self,
        b: &mut Block,
        vars: &[usize],
        lines: &Lines,
        godunov: bool,
        kernel: impl FnOnce(&mut [f64], usize, &mut SweepWork),
    ) {
        let fs = self.fs;
        let g = b.geom.clone();
        if fs.on && fs.before {
            tile_runs(&g, fs.d, lines, 3, |r, inside| {
                let count = if inside { &mut *self.floors } else { &mut *self.ghost };
                floor_cells(b, fs.fl, r, fs.bcen, count)
            });
        }
        kernel(&mut b.u, g.len, self.work);
        if fs.d == 0 && self.work.faces.is_some() {
            record_faces(&g, vars, lines, godunov, self.work);
        }
        if fs.on {
            tile_runs(&g, fs.d, lines, 0, |r, _| {
                floor_cells(b, fs.fl, r, fs.bcen, self.floors)
            });
        }
    }
}

/// Copies the fluxes through the x faces of the rows of an x sweep's set of lines `lines`
/// from the kernel's scratch into [`SweepWork::faces`].
fn record_faces(g: &BlockGeom, vars: &[usize], lines: &Lines, godunov: bool, work: &mut SweepWork) {
    let (n0, nt0, len) = (g.n[0], g.nt[0], g.len);
    let first = lines.base + lines.l0;
    let rows = (lines.l1 - lines.l0 + nt0 - n0) / nt0;
    let faces = work.faces.as_mut().expect("asked for");
    for m in 0..rows {
        let r = first + m * nt0;
        // Lines count from `base`: the low face is the upper face of the cell before r.
        let (lo, hi) = (r - 1 - lines.base, r + n0 - 1 - lines.base);
        for (v, &bv) in vars.iter().enumerate() {
            let f = |l: usize| {
                if godunov {
                    work.godunov.face_flux(v, l)
                } else {
                    work.rtvd.face_flux(v, l)
                }
            };
            faces[bv * len + r] = f(lo);
            faces[bv * len + r + n0 - 1] = f(hi);
        }
    }
}

/// Calls `f(run, interior)` for the runs of contiguous cells of the set of lines `lines` of
/// a sweep along `d`, widened by `ext` ghost cells along `d` at both ends (`interior` tells
/// the runs of interior cells from those of ghosts). An x sweep's set is whole interior rows
/// passed as one line; a y or z sweep's set is lanes of interior x cells.
fn tile_runs(g: &BlockGeom, d: usize, lines: &Lines, ext: usize, mut f: impl FnMut(Range<usize>, bool)) {
    if d == 0 {
        let (n0, nt0) = (g.n[0], g.nt[0]);
        let first = lines.base + lines.l0;
        let rows = (lines.l1 - lines.l0 + nt0 - n0) / nt0;
        for m in 0..rows {
            let r = first + m * nt0;
            if ext > 0 {
                f(r - ext..r, false);
            }
            f(r..r + n0, true);
            if ext > 0 {
                f(r + n0..r + n0 + ext, false);
            }
        }
    } else {
        for l in lines.l0 - ext..lines.l1 + ext {
            let s = lines.base + l * lines.stride;
            f(s..s + lines.lanes, (lines.l0..lines.l1).contains(&l));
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

/// Calls `kernel` on every set of lines of a sweep of block `b` along `d` in `part`, and
/// `poll` after each.
fn for_lines<const N: usize>(
    b: &mut Block,
    fl: &Fluid,
    d: usize,
    part: Part,
    poll: &mut dyn FnMut(),
    mut kernel: impl FnMut(&mut Block, &[usize; N], &Lines),
) {
    let g = b.geom.clone();
    let vars: [usize; N] = std::array::from_fn(|v| var_map(fl, d, v));
    let (nt0, s2) = (g.nt[0], g.nt[0] * g.nt[1]);
    let ks = part
        .ranges(2, g.n[2])
        .into_iter()
        .flat_map(|r| r.start + g.ng[2]..r.end + g.ng[2]);
    match d {
        0 => {
            let rows = tile_rows(g.nt[0], g.n[1]);
            let js = part.ranges(1, g.n[1]);
            for k in ks {
                for j0 in js.iter().flat_map(|r| r.clone().step_by(rows)) {
                    let jr = js.iter().find(|r| r.contains(&j0)).expect("j0 is in a range");
                    let j1 = (j0 + rows).min(jr.end);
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
                    kernel(b, &vars, &lines);
                    poll();
                }
            }
        }
        _ => {
            // Lines along d (stride `st`), one set per plane (y sweep) or row (z sweep) of
            // interior cells across d (`rows`, `across`: their first elements' distance),
            // in tiles of `w` lanes.
            let (st, rq, across) = if d == 1 { (nt0, 2, s2) } else { (s2, 1, nt0) };
            let rows = part
                .ranges(rq, g.n[rq])
                .into_iter()
                .flat_map(|r| r.start + g.ng[rq]..r.end + g.ng[rq]);
            let qs = part.ranges(0, g.n[0]);
            for r in rows {
                for q in qs.iter() {
                    let w = tile_lanes(q.len(), g.nt[d]);
                    for q0 in q.clone().step_by(w) {
                        let lines = Lines {
                            base: r * across + g.ng[0] + q0,
                            stride: st,
                            lanes: w.min(q.end - q0),
                            l0: g.ng[d],
                            l1: g.ng[d] + g.n[d],
                        };
                        kernel(b, &vars, &lines);
                        poll();
                    }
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

/// Raises the ionized fluid `fl` of block `b` to its floors in its interior cells after a
/// field step (which changes the thermal pressure E - rho v^2/2 - B^2/2); `bcen` is the
/// cell-centred field, complete in those cells.
pub fn mhd_floors(b: &mut Block, fl: &Fluid, bcen: &[f64], floors: &mut FloorCount) {
    if fl.density_floor <= 0.0 && fl.pressure_floor <= 0.0 {
        return;
    }
    let g = b.geom.clone();
    for k in g.ng[2]..g.ng[2] + g.n[2] {
        for j in g.ng[1]..g.ng[1] + g.n[1] {
            let r = g.idx(g.ng[0], j, k);
            floor_cells(b, fl, r..r + g.n[0], Some(bcen), floors);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{Decomposition, NG};

    /// A block of `n` cells (one block of a periodic unit box) holding a random adiabatic
    /// state, ghosts included, and its domain and fluid.
    fn random_block(n: [usize; 3], seed: u64) -> (Domain, Block, Fluid) {
        let dom = Domain::periodic_unit_box(n);
        let dec = Decomposition::new(&dom, Some(&[1, 1, 1]), 1).unwrap();
        let mut b = Block::new(dec.blocks[0].clone(), 5);
        let mut x = seed;
        let mut r = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        let len = b.geom.len;
        for c in 0..len {
            let rho = 0.5 + r();
            let v = [r() - 0.5, r() - 0.5, r() - 0.5];
            let p = 0.5 + r();
            b.u[c] = rho;
            for q in 0..3 {
                b.u[(MX + q) * len + c] = rho * v[q];
            }
            let ek = 0.5 * rho * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
            b.u[EN * len + c] = ek + p / (5.0 / 3.0 - 1.0);
        }
        let fl = Fluid {
            name: "gas".into(),
            kind: FluidKind::Adiabatic,
            gamma: 5.0 / 3.0,
            cs_iso: 0.0,
            var0: 0,
            nvar: 5,
            density_floor: 0.0,
            pressure_floor: 0.0,
            freezing_smooth: 0.1,
            solver: Solver::Rtvd,
        };
        (dom, b, fl)
    }

    /// A sweep done as the cells near the faces normal to `e` and then the others (the
    /// order of the overlapped exchange) gives the bits of the whole sweep, and the two
    /// parts cover every interior cell once; also for blocks thinner than twice the depth.
    #[test]
    fn a_sweep_in_two_parts_is_the_whole_sweep() {
        for n in [[24, 20, 16], [40, 7, 9], [5, 12, 6]] {
            for d in 0..3 {
                for e in (0..3).filter(|&e| e != d) {
                    let (dom, b0, fl) = random_block(n, 0x9e37_79b9_7f4a_7c15 ^ (n[1] * 10 + d * 3 + e) as u64);
                    let mut work = SweepWork::default();
                    let mut fc = FloorCount::default();
                    let dt = 0.1 / n[d] as f64;
                    let mut sweep = |b: &mut Block, part: Part, poll: &mut dyn FnMut()| {
                        sweep_block(
                            &dom,
                            b,
                            &fl,
                            d,
                            dt,
                            Limiter::VanLeer,
                            &mut work,
                            &mut fc,
                            None,
                            part,
                            poll,
                            false,
                        )
                    };
                    let mut whole = b0.clone();
                    sweep(&mut whole, Part::All, &mut || {});
                    let mut parts = b0.clone();
                    let mut calls = 0;
                    for part in [Part::Faces { e, depth: NG }, Part::Inner { e, depth: NG }] {
                        sweep(&mut parts, part, &mut || calls += 1);
                    }
                    assert!(calls > 0);
                    // Interior cells: the same bits (an x sweep passes rows as one long
                    // line and leaves scratch values in the ghosts between them).
                    let mut changed = 0;
                    b0.for_interior(|i, j, k, c| {
                        for v in 0..5 {
                            let (a, p) = (whole.u[v * whole.geom.len + c], parts.u[v * whole.geom.len + c]);
                            assert_eq!(
                                a.to_bits(),
                                p.to_bits(),
                                "n {n:?} d {d} e {e}: var {v} cell {i} {j} {k}"
                            );
                            changed += (a != b0.u[v * whole.geom.len + c]) as usize;
                        }
                    });
                    assert!(changed > 0, "the sweep changed nothing");
                    // The faces part alone changes exactly the cells within NG of the faces.
                    let mut faces = b0.clone();
                    sweep(&mut faces, Part::Faces { e, depth: NG }, &mut || {});
                    let g = &b0.geom;
                    b0.for_interior(|i, j, k, c| {
                        let l = [i, j, k][e] - g.ng[e];
                        let near = l < NG || l + NG >= g.n[e];
                        let same = (0..5).all(|v| faces.u[v * g.len + c] == b0.u[v * g.len + c]);
                        let done = (0..5).all(|v| faces.u[v * g.len + c] == whole.u[v * g.len + c]);
                        assert!(if near { done } else { same }, "n {n:?} d {d} e {e}: cell {i} {j} {k}");
                    });
                }
            }
        }
    }

    /// The floors of a sweep, applied set of lines by set of lines (before the kernel for the
    /// ionized fluid, after it for all), give the bits and floor counts of the passes over
    /// the whole block they replace: the ionized fluid's pass over the interior and 3 ghost
    /// layers along d before the sweep, then a sweep without floors, then a pass over the
    /// interior. Also for a sweep in the two parts of the overlapped exchange.
    #[test]
    fn floors_per_set_of_lines_are_the_floors_of_whole_passes() {
        for kind in [
            FluidKind::Adiabatic,
            FluidKind::Ionized,
            FluidKind::Dust,
            FluidKind::Isothermal,
        ] {
            for n in [[24, 20, 16], [40, 7, 9], [5, 12, 6], [150, 9, 5], [30, 1, 1]] {
                for d in (0..3).filter(|&d| n[d] > 1) {
                    let (dom, mut b0, mut fl) = random_block(n, 0x1234_5678 ^ (n[0] * 7 + d) as u64);
                    fl.kind = kind;
                    if kind == FluidKind::Isothermal {
                        fl.cs_iso = 0.7;
                    }
                    // Floors that fire in a good part of the cells.
                    fl.density_floor = 0.8;
                    fl.pressure_floor = if kind.has_energy() { 0.9 } else { 0.0 };
                    let g = b0.geom.clone();
                    let len = g.len;
                    let mut x = 99u64 + d as u64;
                    let bc: Vec<f64> = (0..3 * len)
                        .map(|_| {
                            x ^= x << 13;
                            x ^= x >> 7;
                            x ^= x << 17;
                            0.6 * ((x >> 11) as f64 / (1u64 << 53) as f64 - 0.5)
                        })
                        .collect();
                    let ionized = kind == FluidKind::Ionized;
                    if ionized {
                        for c in 0..len {
                            b0.u[EN * len + c] += 0.5 * (bc[c].powi(2) + bc[len + c].powi(2) + bc[2 * len + c].powi(2));
                        }
                    }
                    let bcen = ionized.then_some(&bc[..]);
                    let dt = 0.3 / n[d] as f64;
                    let mut work = SweepWork::default();
                    let mut sweep = |b: &mut Block, fl: &Fluid, fc: &mut FloorCount, part: Part, before: bool| {
                        sweep_block(
                            &dom,
                            b,
                            fl,
                            d,
                            dt,
                            Limiter::VanLeer,
                            &mut work,
                            fc,
                            bcen,
                            part,
                            &mut || {},
                            before,
                        )
                    };
                    let mut tiles = b0.clone();
                    let mut ft = FloorCount::default();
                    sweep(&mut tiles, &fl, &mut ft, Part::All, ionized);
                    // The whole-block passes.
                    let mut whole = b0.clone();
                    let (mut fw, mut ghost) = (FloorCount::default(), FloorCount::default());
                    if ionized {
                        for k in g.ng[2]..g.ng[2] + g.n[2] {
                            for j in g.ng[1]..g.ng[1] + g.n[1] {
                                for l in g.ng[d] - 3..g.ng[d] + g.n[d] + 3 {
                                    let inside = l >= g.ng[d] && l < g.ng[d] + g.n[d];
                                    let count = if inside { &mut fw } else { &mut ghost };
                                    if d == 0 {
                                        let c = g.idx(l, j, k);
                                        floor_cells(&mut whole, &fl, c..c + 1, bcen, count);
                                    } else if d == 1 && j == g.ng[1] {
                                        let r = g.idx(g.ng[0], l, k);
                                        floor_cells(&mut whole, &fl, r..r + g.n[0], bcen, count);
                                    } else if d == 2 && k == g.ng[2] {
                                        let r = g.idx(g.ng[0], j, l);
                                        floor_cells(&mut whole, &fl, r..r + g.n[0], bcen, count);
                                    }
                                }
                            }
                        }
                    }
                    let mut bare = fl.clone();
                    (bare.density_floor, bare.pressure_floor) = (0.0, 0.0);
                    sweep(&mut whole, &bare, &mut FloorCount::default(), Part::All, false);
                    for k in g.ng[2]..g.ng[2] + g.n[2] {
                        for j in g.ng[1]..g.ng[1] + g.n[1] {
                            let r = g.idx(g.ng[0], j, k);
                            floor_cells(&mut whole, &fl, r..r + g.n[0], bcen, &mut fw);
                        }
                    }
                    assert!(
                        ft.density > 0 && (ft.pressure > 0 || !kind.has_energy()),
                        "{kind:?}: {ft:?}"
                    );
                    assert_eq!(
                        (ft.density, ft.pressure),
                        (fw.density, fw.pressure),
                        "{kind:?} n {n:?} d {d}"
                    );
                    let same = |a: &Block, what: &str| {
                        b0.for_interior(|i, j, k, c| {
                            for v in 0..5 {
                                let (p, q) = (a.u[v * len + c], whole.u[v * len + c]);
                                assert_eq!(
                                    p.to_bits(),
                                    q.to_bits(),
                                    "{what} {kind:?} n {n:?} d {d}: var {v} cell {i} {j} {k}"
                                );
                            }
                        })
                    };
                    same(&tiles, "per set of lines");
                    if !ionized {
                        for e in (0..3).filter(|&e| e != d && n[e] > 1) {
                            let mut parts = b0.clone();
                            let mut fp = FloorCount::default();
                            for part in [Part::Faces { e, depth: NG }, Part::Inner { e, depth: NG }] {
                                sweep(&mut parts, &fl, &mut fp, part, false);
                            }
                            assert_eq!((fp.density, fp.pressure), (fw.density, fw.pressure));
                            same(&parts, "in two parts");
                        }
                    }
                }
            }
        }
    }
}
