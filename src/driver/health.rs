//! The health of a step's end state and the redo of a failed step: the scan of every
//! interior cell for the CFL step and for unphysical states (NaN, non-positive density,
//! negative pressure), the copy of the state before each step that a redo with a smaller dt
//! starts from, and the dump of a state that failed for good.

use std::path::PathBuf;

use super::{RunState, Sim};
use crate::config::FluidKind;
use crate::error::RunError;
use crate::fluid::{Block, Solver, EN, MX, RHO};
use crate::output;
use crate::particles::Particles;
use crate::rtvd::freezing;
use crate::sweep::FloorCount;

/// Fault injection for the tests of the redo: with `PIERNIK_MPI_FAULT=redo:R:S` rank `R`
/// reports, once, twice the Courant number that step `S` reached, so that the step is redone
/// with a smaller dt. `redo-copy:R:S` does the same, and the particles of every step's start
/// are kept by whole copies ([`plain_copies`]): the reference the kept buffers and logs of
/// [`Sim::advance_keeping`] are tested against.
pub(super) fn redo_fault(rank: usize, step: u64) -> bool {
    static SPEC: std::sync::OnceLock<Option<(i32, u64)>> = std::sync::OnceLock::new();
    static FIRED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);
    let spec = SPEC.get_or_init(|| output::fault_spec("redo").or_else(|| output::fault_spec("redo-copy")));
    *spec == Some((rank as i32, step)) && !FIRED.swap(true, std::sync::atomic::Ordering::Relaxed)
}

/// Whether the particles of a step's start are kept by whole copies only
/// (`PIERNIK_MPI_FAULT=redo-copy:R:S`, see [`redo_fault`]).
pub(super) fn plain_copies() -> bool {
    static SPEC: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *SPEC.get_or_init(|| output::fault_spec("redo-copy").is_some())
}

/// The state before a step, kept so that a step that failed can be redone with a smaller dt.
#[derive(Default)]
pub(super) struct Snapshot {
    u: Vec<Vec<f64>>,
    pub(super) parts: Vec<Particles>,
    counters: (u64, u64, u64, u64),
    t: f64,
    step: u64,
    run: RunState,
    floors: Vec<FloorCount>,
    vmax: Vec<f64>,
    /// Whether the step after the last save keeps the particles itself: `parts` then holds
    /// their positions and velocities (as [`Sim::advance_keeping`] leaves them) and the
    /// lists' logs the rest; otherwise `parts` is a whole copy.
    pub(super) logged: bool,
}

impl Snapshot {
    /// Copies the state of `sim` (reusing the buffers of the previous copy). The particles
    /// are copied here only if the step cannot keep them itself ([`Sim::keeps_particles`]):
    /// otherwise [`Sim::advance_keeping`] leaves them in [`Snapshot::parts`] as it moves them.
    pub(super) fn save(&mut self, sim: &mut Sim) {
        self.u.resize_with(sim.blocks.len(), Vec::new);
        for (a, b) in self.u.iter_mut().zip(&sim.blocks) {
            a.clone_from(&b.u);
        }
        self.logged = sim.keeps_particles();
        if let Some(ps) = &mut sim.parts {
            self.parts.resize_with(ps.blocks.len(), Particles::default);
            for b in ps.blocks.iter_mut() {
                b.stop_log();
            }
            if !self.logged {
                for (a, b) in self.parts.iter_mut().zip(&ps.blocks) {
                    a.copy_from(b);
                }
            }
            self.counters = (ps.lost, ps.pushes, ps.merges, ps.stick_rounds);
        }
        self.t = sim.t;
        self.step = sim.step;
        self.run.clone_from(&sim.run);
        self.floors.clone_from(&sim.floors);
        self.vmax.clone_from(&sim.vmax);
    }

    /// Puts the copied state back into `sim`.
    pub(super) fn restore(&self, sim: &mut Sim) {
        for (a, b) in self.u.iter().zip(sim.blocks.iter_mut()) {
            b.u.copy_from_slice(a);
        }
        if let Some(ps) = sim.parts.as_mut() {
            let active = sim.setup.dom.active;
            for (a, b) in self.parts.iter().zip(ps.blocks.iter_mut()) {
                if self.logged {
                    b.undo_log();
                    b.copy_motion_from(a, active);
                    assert_eq!(b.x[0].len(), b.len(), "restored particle arrays differ in length");
                } else {
                    b.copy_from(a);
                }
            }
            (ps.lost, ps.pushes, ps.merges, ps.stick_rounds) = self.counters;
            ps.forget_lists();
            ps.stray = 0;
            ps.coag_runaway = 0;
        }
        sim.t = self.t;
        sim.step = self.step;
        sim.run.clone_from(&self.run);
        sim.floors.clone_from(&self.floors);
        sim.vmax.clone_from(&self.vmax);
    }
}

/// A cell that failed the health check.
pub(super) struct Failure {
    pub(super) block: usize,
    pub(super) cell: [usize; 3],
    pub(super) fluid: String,
    pub(super) what: String,
}

impl Sim<'_> {
    /// The largest stable step of this rank's cells (CFL over every fluid and sweep
    /// direction), the largest |velocity component| per fluid, and the first cell that is
    /// not physical, if any.
    pub(super) fn scan(&self, vmax: &mut [f64]) -> (f64, Option<Failure>) {
        let dom = &self.setup.dom;
        let inv_dx = dom.dx.map(|x| 1.0 / x);
        let mut max_rate = 0.0f64;
        vmax.fill(0.0);
        for b in &self.blocks {
            let g = &b.geom;
            let len = g.len;
            for (fi, fl) in self.setup.fluids.list.iter().enumerate() {
                let var = |q: usize| &b.u[(fl.var0 + q) * len..(fl.var0 + q + 1) * len];
                let (rho, mx, my, mz) = (var(RHO), var(MX), var(MX + 1), var(MX + 2));
                let en = if fl.nvar > EN { var(EN) } else { rho };
                let par = ScanPar {
                    gm1: fl.gamma - 1.0,
                    gamma: fl.gamma,
                    cs_iso: fl.cs_iso,
                    // The HLLC sweeps' signal speed is |v| + c_s; the freezing speed of the
                    // RTVD kernel is a smoothed bound of it.
                    smooth: if fl.solver == Solver::Hllc {
                        0.0
                    } else {
                        fl.freezing_smooth
                    },
                    act_inv_dx: [0, 1, 2].map(|q| if dom.active[q] { inv_dx[q] } else { 0.0 }),
                };
                let mut ok = true;
                let (mut rate, mut vm) = (0.0f64, 0.0f64);
                for k in g.ng[2]..g.ng[2] + g.n[2] {
                    for j in g.ng[1]..g.ng[1] + g.n[1] {
                        let a = g.idx(g.ng[0], j, k);
                        let r = a..a + g.n[0];
                        let row = [&rho[r.clone()], &mx[r.clone()], &my[r.clone()], &mz[r.clone()], &en[r]];
                        let (r1, v1, ok1) = match fl.kind {
                            FluidKind::Adiabatic => scan_row::<0>(&par, row),
                            FluidKind::Isothermal => scan_row::<1>(&par, row),
                            FluidKind::Dust => scan_row::<2>(&par, row),
                            FluidKind::Ionized => {
                                scan_row_mhd(&par, b, fl.var0, self.setup.fluids.mhd.unwrap(), a, g.n[0])
                            }
                        };
                        rate = rate.max(r1);
                        vm = vm.max(v1);
                        ok &= ok1;
                    }
                }
                if !ok {
                    let (ijk, what) = self.find_failure(b, fl);
                    let cell = [0, 1, 2].map(|d| g.off[d] + ijk[d] - g.ng[d]);
                    return (
                        0.0,
                        Some(Failure {
                            block: g.id,
                            cell,
                            fluid: fl.name.clone(),
                            what,
                        }),
                    );
                }
                max_rate = max_rate.max(rate);
                vmax[fi] = vmax[fi].max(vm);
            }
        }
        if let Some(sb) = self.setup.cfg.shearing_box.as_ref().filter(|_| dom.shear_periodic) {
            // The advection by the shear flow, its own split operator: at most cfl cells.
            let frame = crate::disk::Frame::from_config(sb);
            max_rate = max_rate.max(crate::disk::orbital::shear_rate(&frame, dom));
        }
        let dt = if max_rate > 0.0 {
            self.setup.cfg.time.cfl / max_rate
        } else {
            f64::INFINITY
        };
        (dt, None)
    }

    /// The first interior cell of fluid `fl` in block `b` that is not physical, and why.
    fn find_failure(&self, b: &Block, fl: &crate::fluid::Fluid) -> ([usize; 3], String) {
        let len = b.geom.len;
        let mut found = None;
        b.for_interior(|i, j, k, c| {
            if found.is_some() {
                return;
            }
            let rho = b.u[(fl.var0 + RHO) * len + c];
            let m = [0, 1, 2].map(|q| b.u[(fl.var0 + MX + q) * len + c]);
            let e = if fl.nvar > EN {
                b.u[(fl.var0 + EN) * len + c]
            } else {
                0.0
            };
            let eb = if fl.kind == FluidKind::Ionized {
                b.magnetic_energy(self.setup.fluids.mhd, c)
            } else {
                0.0
            };
            let p = fl.pressure(rho, m, e - eb);
            let bad = if !rho.is_finite() || !m.iter().all(|x| x.is_finite()) || !p.is_finite() {
                Some("a NaN or infinite value".to_string())
            } else if rho <= 0.0 {
                Some(format!("non-positive density {rho:e}"))
            } else if p < 0.0 {
                Some(format!("negative pressure {p:e}"))
            } else {
                None
            };
            if let Some(w) = bad {
                found = Some(([i, j, k], w));
            }
        });
        found.unwrap_or(([b.geom.ng[0], b.geom.ng[1], b.geom.ng[2]], "an unphysical state".into()))
    }

    /// Writes the state that failed the health check beside the outputs.
    pub(super) fn failure_dump(&mut self) -> Result<PathBuf, RunError> {
        let path = self.out_dir.join(format!("{}_failed.h5", self.base));
        self.write_output(&path)?;
        Ok(path)
    }
}

/// Constants of the health and CFL scan of one fluid.
struct ScanPar {
    gm1: f64,
    gamma: f64,
    cs_iso: f64,
    smooth: f64,
    /// 1/dx per dimension, 0 for inactive ones.
    act_inv_dx: [f64; 3],
}

/// Largest signal rate c/dx, largest |v| and "all cells physical" over one row of cells
/// (`row` = density, three momenta, energy; `K` 0 adiabatic, 1 isothermal, 2 dust). Eight
/// lanes are accumulated separately so that the loop vectorises.
#[inline(always)]
fn scan_row<const K: u8>(p: &ScanPar, row: [&[f64]; 5]) -> (f64, f64, bool) {
    let n = row[0].len();
    let mut rate = [0.0f64; 8];
    let mut vmax = [0.0f64; 8];
    let mut ok = [true; 8];
    assert!(row.iter().all(|r| r.len() == n));
    let cell = |i: usize| -> (f64, f64, bool) {
        // SAFETY: i < n, and every row slice has length n (asserted above).
        let (d, px, py, pz, e) = unsafe {
            (
                *row[0].get_unchecked(i),
                *row[1].get_unchecked(i),
                *row[2].get_unchecked(i),
                *row[3].get_unchecked(i),
                *row[4].get_unchecked(i),
            )
        };
        let ir = 1.0 / d;
        let v = [px * ir, py * ir, pz * ir];
        let (pr, cs) = match K {
            0 => {
                let pr = p.gm1 * (e - 0.5 * (px * v[0] + py * v[1] + pz * v[2]));
                (pr, (p.gamma * pr * ir).max(0.0).sqrt())
            }
            1 => (0.0, p.cs_iso),
            _ => (0.0, 0.0),
        };
        let c = [0, 1, 2].map(|q| p.act_inv_dx[q] * freezing(v[q], cs, p.smooth));
        let sel = |a: f64, b: f64| if a > b { a } else { b };
        let cr = sel(sel(c[0], c[1]), c[2]);
        let vv = sel(sel(v[0].abs(), v[1].abs()), v[2].abs());
        // Comparisons are false for NaN, so a NaN anywhere clears the flag.
        let good = (d > 0.0) & (pr >= 0.0) & (cr < f64::INFINITY) & (e.abs() < f64::INFINITY) & (vv < f64::INFINITY);
        (cr, vv, good)
    };
    let chunks = n / 8;
    for c in 0..chunks {
        for l in 0..8 {
            let (cr, vv, good) = cell(c * 8 + l);
            rate[l] = if cr > rate[l] { cr } else { rate[l] };
            vmax[l] = if vv > vmax[l] { vv } else { vmax[l] };
            ok[l] &= good;
        }
    }
    for i in chunks * 8..n {
        let (cr, vv, good) = cell(i);
        rate[0] = rate[0].max(cr);
        vmax[0] = vmax[0].max(vv);
        ok[0] &= good;
    }
    let r = rate.iter().fold(0.0f64, |a, &b| a.max(b));
    let v = vmax.iter().fold(0.0f64, |a, &b| a.max(b));
    (r, v, ok.iter().all(|&x| x))
}

/// [`scan_row`] for the ionized fluid: the freezing speed bounds the fast magnetosonic speed
/// sqrt((gamma p + B^2)/rho), the pressure is the thermal one. Cells `a .. a + n` of `b`.
fn scan_row_mhd(p: &ScanPar, b: &Block, var0: usize, bv: usize, a: usize, n: usize) -> (f64, f64, bool) {
    let len = b.geom.len;
    let (mut rate, mut vmax, mut ok) = (0.0f64, 0.0f64, true);
    for c in a..a + n {
        let d = b.u[(var0 + RHO) * len + c];
        let m = [0, 1, 2].map(|q| b.u[(var0 + MX + q) * len + c]);
        let e = b.u[(var0 + EN) * len + c];
        let bc = b.b_centre(bv, c);
        let ir = 1.0 / d;
        let v = m.map(|x| x * ir);
        let b2 = bc[0] * bc[0] + bc[1] * bc[1] + bc[2] * bc[2];
        let pr = p.gm1 * (e - 0.5 * (m[0] * v[0] + m[1] * v[1] + m[2] * v[2]) - 0.5 * b2);
        let cf = ((p.gamma * pr + b2) * ir).max(0.0).sqrt();
        let cr = (0..3)
            .map(|q| p.act_inv_dx[q] * freezing(v[q], cf, p.smooth))
            .fold(0.0f64, |x, y| if y > x { y } else { x });
        let vv = v.iter().fold(0.0f64, |x, y| if y.abs() > x { y.abs() } else { x });
        ok &= (d > 0.0) & (pr >= 0.0) & (cr < f64::INFINITY) & (e.abs() < f64::INFINITY) & (vv < f64::INFINITY);
        rate = rate.max(cr);
        vmax = vmax.max(vv);
    }
    (rate, vmax, ok)
}
