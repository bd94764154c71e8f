//! The operator order of one step: the split fluid sweeps x-y-z on even steps and z-y-x on
//! odd ones, with a magnetic field the constrained-transport field step after (before) each
//! fluid sweep, the particles' opening and closing halves around them, and the ghost
//! exchanges each operator needs, overlapped with work where the data allow. With HLLD
//! (`mhd.flux = "hlld"`) the ionized fluid and the field take one unsplit step instead, and
//! the other fluids their split sweeps.

use std::time::Instant;

use mpi::topology::SimpleCommunicator;
use smallvec::SmallVec;

use super::Sim;
use crate::config::FluidKind;
use crate::exchange::GhostExchange;
use crate::fluid::{Block, MX, RHO};
use crate::mesh::NG;
use crate::particles::Particles;
use crate::scene::Setup;
use crate::sweep::{mhd_floors, sweep_block, FloorCount, Part, SweepWork};

impl Sim<'_> {
    /// Advances every block by one split step of `dt`: sweeps x-y-z on even steps, z-y-x on
    /// odd ones, each after the exchange of the ghosts it needs.
    pub fn advance(&mut self, dt: f64) {
        self.advance_keeping(dt, None);
    }

    /// [`Sim::advance`], and with `keep` (when [`Sim::keeps_particles`]) the positions and
    /// velocities of the step's start left in `keep` (one per local block, the buffers
    /// reused) and the changes to the lists logged ([`Particles::start_log`]): the opening
    /// kick and drift write the moved particles into the buffers of `keep` swapped in, so
    /// that the state a redo of the step needs costs no copy of its own.
    pub(super) fn advance_keeping(&mut self, dt: f64, keep: Option<&mut Vec<Particles>>) {
        // Shear-periodic faces: their images are shifted by the shear accumulated to the
        // state's time (t until the shear advection of this step, t + dt after it).
        self.exch.set_shear_offset(self.shear_offset(self.t));
        if self.parts.is_some() {
            // Particles: first half kick with the gas at t, drift, migration.
            let (t0, ex0) = (Instant::now(), self.exchange_s);
            self.open_particles(dt, keep);
            self.bal
                .particle_work(t0.elapsed().as_secs_f64() - (self.exchange_s - ex0));
        }
        let order = if self.step.is_multiple_of(2) {
            [0, 1, 2]
        } else {
            [2, 1, 0]
        };
        // A shearing box: the frame's forces on the fluids for half the step on each side of
        // the sweeps (between the particles' kicks: the step stays symmetric).
        self.frame_forces(0.5 * dt);
        if self.setup.unsplit_mhd() {
            self.unsplit_mhd_step(order, dt);
        } else if self.setup.fluids.mhd.is_some() {
            self.mhd_ops(order, dt);
        } else {
            self.gas_sweeps(order, dt);
        }
        self.frame_forces(0.5 * dt);
        if self.parts.is_some() {
            // Particles: second half kick with the gas at t + dt, collisions.
            let (t0, ex0) = (Instant::now(), self.exchange_s);
            self.close_particles(dt);
            self.bal
                .particle_work(t0.elapsed().as_secs_f64() - (self.exchange_s - ex0));
        }
        // A stratified box: the change of the hydrostatic column over the step subtracted
        // (after the kicks, which with back-reaction give the gas its frame forces).
        self.balance_hydrostatic(dt);
    }

    /// The forces of a shearing box's frame on the interior cells of every fluid over `h`
    /// ([`crate::disk::source::frame_forces`]); nothing without `[shearing_box]`. The ghosts
    /// are refreshed by the exchange that the next operator starts with. The gas of a
    /// back-reacting drag is left to the kicks ([`crate::disk::source::gas_with_dust`]).
    fn frame_forces(&mut self, h: f64) {
        let Some(sb) = &self.setup.cfg.shearing_box else {
            return;
        };
        let frame = crate::disk::Frame::from_config(sb);
        // With back-reaction the drag gas gets them with the kicks, coupled to its dust.
        let skip = self
            .parts
            .as_ref()
            .filter(|p| p.backreaction)
            .and_then(|p| p.par.gas.as_ref())
            .map(|g| g.var0);
        for b in self.blocks.iter_mut() {
            crate::disk::source::frame_forces(&frame, &self.setup.dom, &self.setup.fluids, b, h, skip);
        }
    }

    /// The fluid sweeps and field steps of a step with a magnetic field, along the
    /// directions of `order`.
    fn mhd_ops(&mut self, order: [usize; 3], dt: f64) {
        // Fluid and field steps per direction, in the adjoint order on odd steps
        // (F_x M_x F_y M_y F_z M_z, then M_z F_z M_y F_y M_x F_x): second order.
        // A field step followed by a fluid sweep (along its own direction on odd steps,
        // along the next one on even steps) runs while the fluid's ghosts for that sweep
        // travel: it does not change the fluid.
        let even = self.step.is_multiple_of(2);
        let active = self.setup.dom.active;
        let mut ops: SmallVec<[(bool, usize); 6]> = SmallVec::new();
        for d in order {
            if even {
                ops.extend([(true, d), (false, d)]);
            } else {
                ops.extend([(false, d), (true, d)]);
            }
        }
        ops.retain(|&mut (fluid, d)| !fluid || active[d]);
        for (i, &(fluid, d)) in ops.iter().enumerate() {
            let prev = i.checked_sub(1).map(|j| ops[j]);
            if fluid {
                // After a field step, which exchanged the fluids' ghosts for this sweep.
                self.mhd_fluid_sweep(d, dt, prev.is_some_and(|p| !p.0));
            } else {
                // After a fluid sweep along d the field's ghosts are current.
                let next_fluid = ops.get(i + 1).filter(|op| op.0).map(|op| op.1);
                self.ct_sweep(d, dt, prev == Some((true, d)), next_fluid);
            }
        }
        if ops.last().is_some_and(|op| !op.0) {
            // The step ended with a field step (every even step; an odd one when x is
            // inactive, its field step along x coming last): the upper faces of each block's last
            // cells (owned by the next block) are brought up to date and the floors
            // applied to the new field, so that the time step, the outputs and the next
            // step see the same state on any decomposition.
            let t0 = Instant::now();
            let bv = self.setup.fluids.mhd.unwrap();
            for e in 0..3 {
                self.exch
                    .exchange_vars(self.comm, e, false, &mut self.blocks, bv..bv + 3, 1, &self.signs[e]);
            }
            self.exchange_s += t0.elapsed().as_secs_f64();
            self.floor_field_changes();
        }
    }

    /// The step of a scene with a magnetic field and HLLD (`mhd.flux = "hlld"`): the ionized
    /// fluid and the field by one unsplit step ([`crate::mhd::unsplit`]) after the ghosts of
    /// every variable to the full depth, edges and corners included; then the upper faces of
    /// each block's last cells brought up to date and the floors applied, as after a split
    /// field step; then the other fluids' sweeps along the directions of `order`.
    fn unsplit_mhd_step(&mut self, order: [usize; 3], dt: f64) {
        let t0 = Instant::now();
        self.fill_all_ghosts();
        let t1 = Instant::now();
        let (dom, bv) = (&self.setup.dom, self.setup.fluids.mhd.unwrap());
        let gas = self
            .setup
            .fluids
            .list
            .iter()
            .find(|f| f.kind == FluidKind::Ionized)
            .expect("[mhd] has an ionized fluid");
        let par = crate::mhd::unsplit::UnsplitPar {
            active: dom.active,
            dx: dom.dx,
            gamma: gas.gamma,
            limiter: self.setup.cfg.scheme.limiter(),
            floors: crate::mhd::unsplit::HalfStepFloors {
                density: gas.density_floor,
                pressure: gas.pressure_floor,
            },
        };
        for b in self.blocks.iter_mut() {
            crate::mhd::unsplit::unsplit_step(&b.geom, &par, &mut b.u, gas.var0, bv, dt, &mut self.unsplit_work);
        }
        let t2 = Instant::now();
        for e in 0..3 {
            self.exch
                .exchange_vars(self.comm, e, false, &mut self.blocks, bv..bv + 3, 1, &self.signs[e]);
        }
        self.floor_field_changes();
        // The time of the unsplit step shared among the active directions.
        let dom = &self.setup.dom;
        let nact = dom.active.iter().filter(|&&a| a).count() as f64;
        for d in (0..3).filter(|&d| dom.active[d]) {
            self.sweep_s[d] += (t2 - t1).as_secs_f64() / nact;
        }
        self.exchange_s += (t1 - t0).as_secs_f64() + t2.elapsed().as_secs_f64();
        // The other fluids (neutral gas, dust): split sweeps, the first direction's ghosts
        // current from the fill above.
        let others: SmallVec<[usize; 4]> = (0..self.setup.fluids.list.len())
            .filter(|&fi| self.setup.fluids.list[fi].kind != FluidKind::Ionized)
            .collect();
        if others.is_empty() {
            return;
        }
        let dirs: SmallVec<[usize; 3]> = order.into_iter().filter(|&d| self.setup.dom.active[d]).collect();
        for (i, &d) in dirs.iter().enumerate() {
            let t0 = Instant::now();
            if i > 0 {
                self.exch
                    .exchange_vars(self.comm, d, false, &mut self.blocks, 0..bv, NG, &self.signs[d]);
            }
            let t1 = Instant::now();
            let (setup, lim) = (&self.setup, self.setup.cfg.scheme.limiter());
            for b in self.blocks.iter_mut() {
                for &fi in &others {
                    let fl = &setup.fluids.list[fi];
                    let (fc, work) = (&mut self.floors[fi], &mut self.work);
                    sweep_block(
                        &setup.dom,
                        b,
                        fl,
                        d,
                        dt,
                        lim,
                        work,
                        fc,
                        None,
                        Part::All,
                        &mut || {},
                        false,
                    );
                }
            }
            self.exchange_s += (t1 - t0).as_secs_f64();
            self.sweep_s[d] += t1.elapsed().as_secs_f64();
        }
    }

    /// The sweep of every fluid along `d` in a scene with a magnetic field, after the ghosts
    /// it needs: the fluids' along `d`, the field's along `d` with edges and corners (the
    /// cell-centred field of a ghost cell reads faces of its neighbours), the ionized fluid
    /// reading the cell-centred field.
    /// With `fluid_ghosts` the fluids' ghosts along `d` are current (exchanged during the
    /// field step before): only the field's are exchanged. It leaves the ghosts of the face
    /// field that a field step along `d` reads current (the sweep does not change the
    /// field). Only for an active `d`.
    fn mhd_fluid_sweep(&mut self, d: usize, dt: f64, fluid_ghosts: bool) {
        debug_assert!(self.setup.dom.active[d] && self.setup.fluids.nvar > 0);
        let t0 = Instant::now();
        let bv = self
            .setup
            .fluids
            .mhd
            .expect("the sweeps without a field are gas_sweeps");
        // The cell-centred field of the ghosts along d reads their upper transverse faces:
        // one layer of face ghosts across d first, then everything along d (the kernel reads
        // three ghost layers, the field of the third its fourth face).
        self.field_ghosts_across(d, bv..bv + 3);
        let vars = if fluid_ghosts { bv..bv + 3 } else { 0..bv + 3 };
        self.exch
            .exchange_vars(self.comm, d, true, &mut self.blocks, vars, NG, &self.signs[d]);
        let t1 = Instant::now();
        let (dom, lim) = (&self.setup.dom, self.setup.cfg.scheme.limiter());
        for b in self.blocks.iter_mut() {
            let len = b.geom.len;
            self.bcen.resize(3 * len, 0.0);
            crate::mhd::cell_centred(&b.geom, dom.active, &b.u[bv * len..(bv + 3) * len], &mut self.bcen);
            for (fi, fl) in self.setup.fluids.list.iter().enumerate() {
                let bc = (fl.kind == FluidKind::Ionized).then_some(&self.bcen[..]);
                // For the ionized fluid, floors before the sweep too: the field step since the
                // last sweep changed the thermal pressure.
                let floors_before = bc.is_some();
                let (fc, work) = (&mut self.floors[fi], &mut self.work);
                sweep_block(
                    dom,
                    b,
                    fl,
                    d,
                    dt,
                    lim,
                    work,
                    fc,
                    bc,
                    Part::All,
                    &mut || {},
                    floors_before,
                );
            }
        }
        self.exchange_s += (t1 - t0).as_secs_f64();
        self.sweep_s[d] += t1.elapsed().as_secs_f64();
    }

    /// The fluid sweeps of a step without a magnetic field, along the active directions of
    /// `order`. Each sweep but the last first advances the cells within the ghost depth of
    /// the faces normal to the next direction, then starts that direction's ghost exchange
    /// and advances its other cells while the messages travel (the same bits as whole
    /// sweeps: the lines of a sweep are independent).
    fn gas_sweeps(&mut self, order: [usize; 3], dt: f64) {
        let nvar = self.setup.fluids.nvar;
        let dirs: SmallVec<[usize; 3]> = order.into_iter().filter(|&d| self.setup.dom.active[d]).collect();
        if nvar == 0 || dirs.is_empty() {
            return;
        }
        if self.setup.dom.shear_periodic {
            self.shear_sweeps(&dirs, dt);
            return;
        }
        let t0 = Instant::now();
        self.exch
            .exchange(self.comm, dirs[0], false, &mut self.blocks, nvar, &self.signs[dirs[0]]);
        self.exchange_s += t0.elapsed().as_secs_f64();
        let (setup, work, floors) = (&self.setup, &mut self.work, &mut self.floors);
        for (i, &d) in dirs.iter().enumerate() {
            let t0 = Instant::now();
            let Some(&e) = dirs.get(i + 1) else {
                sweep_blocks(setup, &mut self.blocks, d, dt, Part::All, work, floors, &mut || {});
                self.sweep_s[d] += t0.elapsed().as_secs_f64();
                break;
            };
            let faces = Part::Faces { e, depth: NG };
            sweep_blocks(setup, &mut self.blocks, d, dt, faces, work, floors, &mut || {});
            let t1 = Instant::now();
            let inner_s = fluids_exchange_overlapped(
                &mut self.exch,
                self.comm,
                &mut self.blocks,
                e,
                nvar,
                &self.signs[e],
                |blocks, poll| {
                    let inner = Part::Inner { e, depth: NG };
                    sweep_blocks(setup, blocks, d, dt, inner, work, floors, poll);
                },
            );
            let ex = t1.elapsed().as_secs_f64() - inner_s;
            self.exchange_s += ex;
            self.sweep_s[d] += t0.elapsed().as_secs_f64() - ex;
        }
    }

    /// The sweeps of a shearing box with an azimuthal dimension: along `dirs`, each after
    /// its ghosts, with the advection by the background shear right after the y sweep on
    /// even steps and right before it on odd ones (so that two steps are symmetric).
    fn shear_sweeps(&mut self, dirs: &[usize], dt: f64) {
        let nvar = self.setup.fluids.nvar;
        let even = self.step.is_multiple_of(2);
        for &d in dirs {
            if d == 1 && !even {
                self.shear_advection(dt);
            }
            let t0 = Instant::now();
            self.exch
                .exchange(self.comm, d, false, &mut self.blocks, nvar, &self.signs[d]);
            let t1 = Instant::now();
            let (setup, work, floors) = (&self.setup, &mut self.work, &mut self.floors);
            if d == 0 {
                // The fluxes through the blocks' x faces kept, for the correction below.
                self.shear_flux.resize_with(self.blocks.len(), Vec::new);
                for (b, f) in self.blocks.iter_mut().zip(self.shear_flux.iter_mut()) {
                    f.resize(nvar * b.geom.len, 0.0);
                    work.faces = Some(std::mem::take(f));
                    sweep_blocks(
                        setup,
                        std::slice::from_mut(b),
                        d,
                        dt,
                        Part::All,
                        work,
                        floors,
                        &mut || {},
                    );
                    *f = work.faces.take().expect("set above");
                }
            } else {
                sweep_blocks(setup, &mut self.blocks, d, dt, Part::All, work, floors, &mut || {});
            }
            let t2 = Instant::now();
            if d == 0 {
                // Each shear-periodic face takes the mean of its own flux and the remap of
                // the flux through the opposite face: what leaves one face enters the other.
                self.exch.shear_faces(self.comm, &mut self.shear_flux, 0..nvar);
                let dtdx = dt / self.setup.dom.dx[0];
                let nbx = self.setup.dec.nb[0];
                for (b, f) in self.blocks.iter_mut().zip(&self.shear_flux) {
                    let bx = b.geom.bidx[0];
                    crate::disk::orbital::correct_face_fluxes(b, f, 0..nvar, dtdx, [bx == 0, bx + 1 == nbx]);
                }
            }
            self.exchange_s += (t1 - t0).as_secs_f64() + t2.elapsed().as_secs_f64();
            self.sweep_s[d] += (t2 - t1).as_secs_f64();
            if d == 1 && even {
                self.shear_advection(dt);
            }
        }
    }

    /// Every fluid variable moved along y with the background shear flow over `dt`
    /// ([`crate::disk::orbital`]), after its y ghosts; the images across the shear-periodic
    /// faces then lie at the shift of t + dt.
    fn shear_advection(&mut self, dt: f64) {
        let sb = self.setup.cfg.shearing_box.as_ref().expect("a shearing box");
        let frame = crate::disk::Frame::from_config(sb);
        let nvar = self.setup.fluids.nvar;
        let t0 = Instant::now();
        let depth = crate::disk::orbital::SHEAR_GHOSTS;
        self.exch
            .exchange_vars(self.comm, 1, false, &mut self.blocks, 0..nvar, depth, &self.signs[1]);
        let t1 = Instant::now();
        for b in self.blocks.iter_mut() {
            crate::disk::orbital::advect(&frame, &self.setup.dom, b, 0..nvar, dt, &mut self.shear_col);
        }
        self.exch.set_shear_offset(self.shear_offset(self.t + dt));
        self.exchange_s += (t1 - t0).as_secs_f64();
        self.sweep_s[1] += t1.elapsed().as_secs_f64();
    }

    /// The shift in y, in cells, of the images across shear-periodic x faces at time `t`:
    /// q Ω L_x t over the cell width, modulo the box (0 without such faces).
    pub(super) fn shear_offset(&self, t: f64) -> f64 {
        let dom = &self.setup.dom;
        match &self.setup.cfg.shearing_box {
            Some(sb) if dom.shear_periodic => {
                let lx = dom.hi[0] - dom.lo[0];
                (sb.q * sb.omega * lx * t / dom.dx[1]).rem_euclid(dom.n[1] as f64)
            }
            _ => 0.0,
        }
    }

    /// One ghost layer of variables `vars` across every active direction but `d` (no
    /// corners): the transverse neighbours a sweep or field step along `d` reads.
    fn field_ghosts_across(&mut self, d: usize, vars: std::ops::Range<usize>) {
        for e in (0..3).filter(|&e| e != d) {
            self.exch
                .exchange_vars(self.comm, e, false, &mut self.blocks, vars.clone(), 1, &self.signs[e]);
        }
    }

    /// The floors of the ionized fluid's interior cells after a field step (upper faces
    /// current).
    fn floor_field_changes(&mut self) {
        let (dom, bv) = (&self.setup.dom, self.setup.fluids.mhd.unwrap());
        for (fi, fl) in self.setup.fluids.list.iter().enumerate() {
            if fl.kind != FluidKind::Ionized || (fl.density_floor <= 0.0 && fl.pressure_floor <= 0.0) {
                continue;
            }
            for b in self.blocks.iter_mut() {
                let len = b.geom.len;
                self.bcen.resize(3 * len, 0.0);
                crate::mhd::cell_centred(&b.geom, dom.active, &b.u[bv * len..(bv + 3) * len], &mut self.bcen);
                mhd_floors(b, fl, &self.bcen, &mut self.floors[fi]);
            }
        }
    }

    /// The constrained-transport step of the field along `d` (also along an inactive `d`,
    /// whose constraint part acts), with the velocity of the ionized fluid. With
    /// `field_ghosts` the ghosts of the face field are current to the depth this step reads
    /// (a fluid sweep along `d` just exchanged them, and deeper): only the velocity's are
    /// exchanged. With `next_fluid = Some(e)` a fluid sweep along `e` follows: the fluids'
    /// ghosts along `e` (the step does not change the fluids) are exchanged while it runs.
    fn ct_sweep(&mut self, d: usize, dt: f64, field_ghosts: bool, next_fluid: Option<usize>) {
        let t0 = Instant::now();
        let bv = self.setup.fluids.mhd.unwrap();
        let gas = self
            .setup
            .fluids
            .list
            .iter()
            .find(|f| f.kind == FluidKind::Ionized)
            .expect("[mhd] has an ionized fluid");
        // The velocity v_d of the interior cells into the scratch variable after the field,
        // then the ghosts of both (of the velocity alone after a fluid sweep along d): one
        // layer across d (with corners along d after it), three layers along d (the reach of
        // the limited upwind flux).
        let (rho, m, vs) = (gas.var0 + RHO, gas.var0 + MX + d, bv + 3);
        for b in self.blocks.iter_mut() {
            let g = &b.geom;
            let len = g.len;
            for k in g.ng[2]..g.ng[2] + g.n[2] {
                for j in g.ng[1]..g.ng[1] + g.n[1] {
                    let r = g.idx(g.ng[0], j, k);
                    for c in r..r + g.n[0] {
                        b.u[vs * len + c] = b.u[m * len + c] / b.u[rho * len + c];
                    }
                }
            }
        }
        let vars = if field_ghosts { vs..vs + 1 } else { bv..bv + 4 };
        self.field_ghosts_across(d, vars.clone());
        self.exch
            .exchange_vars(self.comm, d, true, &mut self.blocks, vars, 3, &self.signs[d]);
        let t1 = Instant::now();
        self.exchange_s += (t1 - t0).as_secs_f64();
        let (dom, lim) = (&self.setup.dom, self.setup.cfg.scheme.limiter());
        let ct_work = &mut self.ct_work;
        let mut step_blocks = |blocks: &mut [Block], poll: &mut dyn FnMut()| {
            for b in blocks.iter_mut() {
                let len = b.geom.len;
                let g = b.geom.clone();
                let (faces, vd) = b.u[bv * len..(bv + 4) * len].split_at_mut(3 * len);
                crate::mhd::ct::ct_step(&g, dom.active, dom.dx, faces, vd, d, dt, lim, ct_work);
                poll();
            }
        };
        let Some(e) = next_fluid else {
            step_blocks(&mut self.blocks, &mut || {});
            self.sweep_s[d] += t1.elapsed().as_secs_f64();
            return;
        };
        // The fluids' variables only (0..bv): the field and the velocity after them are this
        // step's own.
        let step_s = fluids_exchange_overlapped(
            &mut self.exch,
            self.comm,
            &mut self.blocks,
            e,
            bv,
            &self.signs[e],
            step_blocks,
        );
        self.sweep_s[d] += step_s;
        self.exchange_s += t1.elapsed().as_secs_f64() - step_s;
    }
}

/// The ghost exchange of variables `0..nvar` (the fluids'; with a field, those before it)
/// along `e` (4 layers, no corners) with `work` running on the blocks while the messages
/// travel ([`GhostExchange::exchange_overlapped`]). Returns the seconds of `work` without
/// its calls of `poll`: the time the MPI library spends moving messages counts as exchange.
fn fluids_exchange_overlapped(
    exch: &mut GhostExchange,
    comm: &SimpleCommunicator,
    blocks: &mut [Block],
    e: usize,
    nvar: usize,
    signs: &[f64],
    work: impl FnOnce(&mut [Block], &mut dyn FnMut()),
) -> f64 {
    let mut work_s = 0.0;
    exch.exchange_overlapped(comm, e, false, blocks, 0..nvar, NG, signs, |blocks, poll| {
        let mut poll_s = 0.0;
        let mut timed_poll = || {
            let t = Instant::now();
            poll();
            poll_s += t.elapsed().as_secs_f64();
        };
        let t = Instant::now();
        work(blocks, &mut timed_poll);
        work_s = t.elapsed().as_secs_f64() - poll_s;
    });
    work_s
}

/// The sweep along `d` of every fluid of `blocks` (no magnetic field) in the cells of
/// `part`, calling `poll` between sets of lines.
#[allow(clippy::too_many_arguments)]
fn sweep_blocks(
    setup: &Setup,
    blocks: &mut [Block],
    d: usize,
    dt: f64,
    part: Part,
    work: &mut SweepWork,
    floors: &mut [FloorCount],
    poll: &mut dyn FnMut(),
) {
    let lim = setup.cfg.scheme.limiter();
    for b in blocks.iter_mut() {
        for (fl, fc) in setup.fluids.list.iter().zip(floors.iter_mut()) {
            sweep_block(&setup.dom, b, fl, d, dt, lim, work, fc, None, part, poll, false);
        }
    }
}
