//! The particles' part of a step: the kicks (with the drag, and with back-reaction the
//! deposits of dust density and momentum and the gas's share of the drag), the drift, the
//! migration of particles that left their block, the halo copies of neighbouring particles
//! (`halos.rs`), and the hit-and-stick collisions.
//!
//! The kernels (`crate::particles`) move and merge the particles of one block; this module
//! gives them their blocks' gas and halos and hands particles between blocks through the
//! exchange (`crate::exchange::particles`).

use crate::particles::coagulation::{coagulate_block, CoagGas, CoagWork, Coagulation};
use std::time::Instant;

use mpi::collective::SystemOperation;
use mpi::traits::*;

use super::health::plain_copies;
use super::Sim;
use crate::config::FluidKind;
use crate::exchange::particles::Peers;
use crate::fluid::{EN, MX};
use crate::particles::backreaction as br;
use crate::particles::kick_list::{AtChunk, CellTable, KickList, CHUNK};
use crate::particles::push::{
    drift_sheared, kick_block, kick_drift_block, kick_drift_block_from, mark_stays, owner_block, place, KickPar,
    KickScratch, Place,
};
use crate::particles::sticking::{stick_cells, sticking_radius, Halo, StickWork, Sticking};
use crate::particles::{Particle, Particles, RECORD};
use crate::scene::Setup;
use halos::HaloLinks;

mod halos;

/// The particle state of this rank and what moving it needs.
pub struct PartSim {
    /// Kick parameters.
    pub par: KickPar,
    /// Largest fraction of a cell a particle may move per step.
    pub frac: f64,
    /// Whether the kicks read the gas (so its ghosts must be current).
    pub needs_gas: bool,
    /// The particles of each local block.
    pub blocks: Vec<Particles>,
    /// Global ids of the local blocks.
    pub block_ids: Vec<usize>,
    peers: Peers,
    out: Vec<Vec<f64>>,
    inp: Vec<Vec<f64>>,
    moves: Vec<(usize, Particle)>,
    /// Particles removed at outflow faces (this rank).
    pub lost: u64,
    /// Particle pushes done (this rank).
    pub pushes: u64,
    /// Particles that moved farther than a neighbour rank (a failure).
    pub stray: u64,
    /// Whether the gas feels the drag.
    pub backreaction: bool,
    /// Per local block: neighbour blocks and the shift of positions into their frame.
    targets: Vec<Vec<(usize, [f64; 3])>>,
    /// The y shift of the images across shear-periodic x faces at the particles' time
    /// (0 without such faces).
    pub(super) shear_dy: f64,
    /// Scratch: the halo targets of one particle across those faces.
    shear_targets: Vec<(usize, [f64; 3])>,
    /// Per local block: halo copies of neighbouring particles (unshifted, with the shift).
    halos: Vec<Vec<Halo>>,
    /// Hit-and-stick collisions (None: off).
    pub(super) sticking: Option<StickMode>,
    stick_work: StickWork,
    /// Particles merged away by collisions (this rank).
    pub merges: u64,
    /// Collision rounds done (radius mode; the same on every rank).
    pub stick_rounds: u64,
    /// Wall seconds in the collision passes (this rank).
    pub stick_s: f64,
    /// Monte Carlo coagulation (None: off).
    pub(super) coag: Option<Coagulation>,
    coag_work: CoagWork,
    /// Coagulation events (this rank).
    pub coag_events: u64,
    /// Coagulation events that fragmented or eroded a grain (this rank).
    pub coag_fragmentations: u64,
    /// Wall seconds in the coagulation passes (this rank).
    pub coag_s: f64,
    /// Per local block: wall seconds of its coagulation since the last check of the load
    /// balance (the part of a block's cost that grows with the square of its swarms).
    pub(super) coag_block_s: Vec<f64>,
    /// Cells whose coagulation ran away in the last step (a failure).
    pub coag_runaway: u64,
    /// Per local block: dust density and momentum deposited by the particles (block layout,
    /// [`br::DUST_VARS`] arrays).
    rho_d: Vec<Vec<f64>>,
    /// Per local block: own particles and the halo copies in the deposit order.
    kick_lists: Vec<KickList>,
    /// Whether the kick lists and halo copies are those of the particles as they are but
    /// for their velocities: set by a closing kick that nothing after it in the step
    /// changes (no collisions), taken by the next opening kick, and forgotten whenever the
    /// particles or the blocks change otherwise (a redo, blocks moved).
    lists_current: bool,
    /// Where the halo copies of the last [`Sim::collect_halos`] came from.
    links: HaloLinks,
    /// Scratch of [`Sim::collect_halos`]: per particle of a block, whether it may be near a face.
    near: Vec<u8>,
    /// The gas and dust per cell of the block being kicked.
    table: CellTable,
    order: Vec<usize>,
    vel: KickScratch,
    keys: Vec<u64>,
}

impl PartSim {
    pub(super) fn new(setup: &Setup, rank: usize) -> PartSim {
        let pc = setup.cfg.particles.as_ref().unwrap();
        let dom = &setup.dom;
        let gas = if pc.drag == crate::particles::DragLaw::None {
            None
        } else {
            setup.fluids.get(pc.gas.as_deref().unwrap_or("gas")).cloned()
        };
        let mut accel = [0.0; 3];
        if let Some(a) = &pc.acceleration {
            accel[..a.len()].copy_from_slice(a);
        }
        let par = KickPar {
            kernel: pc.kernel,
            law: pc.drag,
            t_stop: pc.stopping_time.unwrap_or(f64::INFINITY),
            grain: match pc.coagulation.material_density {
                Some(rho_s) => (rho_s, 0.0),
                None => (pc.grain_density.unwrap_or(0.0), pc.grain_size.unwrap_or(0.0)),
            },
            size_from_mass: pc.coagulation.material_density.is_some()
                || (pc.drag == crate::particles::DragLaw::Epstein && pc.grain_size.is_none()),
            accel,
            field: gas
                .as_ref()
                .filter(|f| f.kind == FluidKind::Ionized)
                .and(setup.fluids.mhd),
            gas,
            frame: setup.cfg.shearing_box.as_ref().map(crate::disk::Frame::from_config),
        };
        let nl = setup.dec.local_blocks(rank).len();
        let mut blocks = vec![Particles::default(); nl];
        for p in &setup.particles {
            let b = owner_block(dom, &setup.dec, p.x);
            if setup.dec.owner[b] == rank {
                blocks[setup.dec.local_index[b]].push(p);
            }
        }
        let sticking = match pc.sticking.mode {
            crate::config::StickingMode::None => None,
            crate::config::StickingMode::Cell => Some(StickMode::Cell),
            crate::config::StickingMode::Radius => {
                Some(StickMode::Radius(Sticking::new(dom, sticking_radius(dom, pc))))
            }
        };
        let coag = (pc.coagulation.mode == crate::config::CoagMode::MonteCarlo)
            .then(|| Coagulation::from_config(&pc.coagulation, setup.cfg.units.as_ref()));
        let mut ps = PartSim {
            coag,
            coag_work: CoagWork::default(),
            coag_events: 0,
            coag_fragmentations: 0,
            coag_s: 0.0,
            coag_runaway: 0,
            sticking,
            stick_work: StickWork::default(),
            merges: 0,
            stick_rounds: 0,
            stick_s: 0.0,
            backreaction: pc.backreaction,
            targets: Vec::new(),
            shear_dy: 0.0,
            shear_targets: Vec::new(),
            halos: Vec::new(),
            rho_d: Vec::new(),
            kick_lists: Vec::new(),
            lists_current: false,
            links: HaloLinks::default(),
            near: Vec::new(),
            coag_block_s: Vec::new(),
            table: CellTable::default(),
            order: Vec::new(),
            keys: Vec::new(),
            vel: Default::default(),
            needs_gas: par.gas.is_some(),
            par,
            frac: pc.max_cell_fraction,
            blocks: Vec::new(),
            block_ids: Vec::new(),
            peers: Peers::default(),
            out: Vec::new(),
            inp: Vec::new(),
            moves: Vec::new(),
            lost: 0,
            pushes: 0,
            stray: 0,
        };
        ps.set_layout(setup, rank, blocks);
        ps
    }

    /// Takes the particles of the local blocks `blocks` (one per block of
    /// `setup.dec.local_blocks(rank)`, in that order) and rebuilds what depends on where the
    /// blocks are: the neighbour ranks, the halo targets, and the per-block scratch of the
    /// kicks and collisions (emptied: it is rebuilt by each kick).
    pub(super) fn set_layout(&mut self, setup: &Setup, rank: usize, blocks: Vec<Particles>) {
        let (dom, dec) = (&setup.dom, &setup.dec);
        self.block_ids = dec.local_blocks(rank);
        let nl = self.block_ids.len();
        assert_eq!(blocks.len(), nl, "particles for every local block");
        self.blocks = blocks;
        self.peers = Peers::new(dom, dec, rank);
        let n = self.peers.ranks.len();
        self.out = vec![Vec::new(); n];
        self.inp = vec![Vec::new(); n];
        self.targets = self
            .block_ids
            .iter()
            .map(|&b| crate::exchange::particles::halo_targets(dom, dec, b))
            .collect();
        self.halos = vec![Vec::new(); nl];
        self.rho_d = if self.backreaction {
            vec![vec![0.0; br::DUST_VARS * dec.blocks[0].len]; nl]
        } else {
            Vec::new()
        };
        self.kick_lists = vec![KickList::default(); nl];
        self.lists_current = false;
        self.links = HaloLinks::new(n);
        self.coag_block_s = vec![0.0; nl];
    }

    /// Forgets the kick lists (the particles were changed by something other than a kick).
    pub(super) fn forget_lists(&mut self) {
        self.lists_current = false;
    }

    /// The particles of the local blocks, taken out (to be given back with
    /// [`PartSim::set_layout`]).
    pub(super) fn take_blocks(&mut self) -> Vec<Particles> {
        std::mem::take(&mut self.blocks)
    }

    /// Number of particles on this rank.
    pub fn count(&self) -> usize {
        self.blocks.iter().map(|b| b.len()).sum()
    }
}

/// The inputs of a chunk's kicks in a rotating frame, and the integrals of their velocities.
struct FrameChunk {
    eps: [f64; CHUNK],
    vbar: [[f64; 3]; CHUNK],
    u: [[f64; 3]; CHUNK],
    a: [[f64; 3]; CHUNK],
    f: [[f64; 3]; CHUNK],
    iv: [[f64; 3]; CHUNK],
}

impl Default for FrameChunk {
    fn default() -> FrameChunk {
        FrameChunk {
            eps: [0.0; CHUNK],
            vbar: [[0.0; 3]; CHUNK],
            u: [[0.0; 3]; CHUNK],
            a: [[0.0; 3]; CHUNK],
            f: [[0.0; 3]; CHUNK],
            iv: [[0.0; 3]; CHUNK],
        }
    }
}

/// The collision variant of a run.
pub(super) enum StickMode {
    Cell,
    Radius(Sticking),
}

impl Sim<'_> {
    /// Whether [`Sim::advance_keeping`] can keep the particles of the step's start as it
    /// moves them: the opening kick and drift fused (no back-reaction), and the step changes
    /// the particle lists only by migration and the sort by cell, which their logs take back
    /// (no collisions).
    pub(super) fn keeps_particles(&self) -> bool {
        self.parts
            .as_ref()
            .is_some_and(|p| !p.backreaction && p.sticking.is_none() && p.coag.is_none() && p.par.frame.is_none())
            && !plain_copies()
    }

    /// Whether this step sorts the particles by cell (every 16th).
    fn sorts_particles(&self) -> bool {
        self.step.is_multiple_of(16)
    }

    /// The particles' opening half of a step: the first half kick with the gas at t (its
    /// ghosts are current from the end of the previous step), the drift, the hand-over of
    /// those that left their block, and every 16th step the sort by cell. With `keep` see
    /// [`Sim::advance_keeping`].
    pub(super) fn open_particles(&mut self, dt: f64, keep: Option<&mut Vec<Particles>>) {
        let (dy0, dy1) = (self.shear_dy(self.t), self.shear_dy(self.t + dt));
        self.parts.as_mut().unwrap().shear_dy = dy0;
        let ps = self.parts.as_ref().unwrap();
        if ps.backreaction || ps.par.frame.is_some() {
            if ps.backreaction {
                // The previous kick changed the gas: its ghosts must be refreshed.
                let t0 = Instant::now();
                self.fill_all_ghosts();
                self.exchange_s += t0.elapsed().as_secs_f64();
            }
            // (In a rotating frame the kick is not fused with the drift.)
            self.kick_all(0.5 * dt);
            let shear = match (&self.setup.cfg.shearing_box, self.setup.dom.shear_periodic) {
                (Some(sb), true) => sb.q * sb.omega,
                _ => 0.0,
            };
            let ps = self.parts.as_mut().unwrap();
            for (b, p) in self.blocks.iter().zip(ps.blocks.iter_mut()) {
                drift_sheared(&self.setup.dom, p, dt, shear);
                mark_stays(&self.setup.dom, &b.geom, p);
            }
        } else {
            // Kick (the gas at the particles kept from the closing kick) and drift in one.
            let ps = self.parts.as_mut().unwrap();
            let dom = &self.setup.dom;
            match keep {
                Some(old) => {
                    old.resize_with(ps.blocks.len(), Particles::default);
                    for ((b, p), o) in self.blocks.iter().zip(ps.blocks.iter_mut()).zip(old.iter_mut()) {
                        p.swap_motion(o, dom.active);
                        kick_drift_block_from(dom, b, o, p, &ps.par, 0.5 * dt, dt, &mut ps.vel);
                        p.start_log();
                    }
                }
                None => {
                    for (b, p) in self.blocks.iter().zip(ps.blocks.iter_mut()) {
                        kick_drift_block(dom, b, p, &ps.par, 0.5 * dt, dt, &mut ps.vel);
                    }
                }
            }
        }
        // Positions at t + dt from here on.
        self.parts.as_mut().unwrap().shear_dy = dy1;
        self.migrate();
        if self.sorts_particles() {
            self.sort_particles_by_cell();
        }
    }

    /// The y shift of the images across shear-periodic x faces at time `t`, a length in
    /// [0, L_y) (0 without such faces).
    fn shear_dy(&self, t: f64) -> f64 {
        self.shear_offset(t) * self.setup.dom.dx[1]
    }

    /// The particles' closing half of a step: the second half kick with the gas at t + dt
    /// and the collisions.
    pub(super) fn close_particles(&mut self, dt: f64) {
        // Second half kick with the gas at t + dt: the ghost layers the kernel reaches (all of
        // them with back-reaction, whose deposits and next fill start from complete ghosts).
        if let Some(ps) = self.parts.as_ref().filter(|p| p.needs_gas) {
            let t0 = Instant::now();
            if ps.backreaction {
                self.fill_all_ghosts();
            } else {
                let nvar = self.setup.fluids.nvar;
                for d in 0..3 {
                    self.exch.exchange_vars(
                        self.comm,
                        d,
                        true,
                        &mut self.blocks,
                        0..nvar,
                        self.kick_depth,
                        &self.signs[d],
                    );
                }
            }
            self.exchange_s += t0.elapsed().as_secs_f64();
        }
        self.kick_all(0.5 * dt);
        let ps = self.parts.as_mut().unwrap();
        ps.pushes += ps.count() as u64;
        // Nothing changes the particles before the next opening kick but collisions.
        ps.lists_current = ps.backreaction && ps.sticking.is_none() && ps.coag.is_none();
        // Collisions between the particles where the step left them (velocities at t + dt).
        self.stick();
        self.coagulate(dt);
    }

    /// The Monte Carlo coagulation of every local block over `dt` (the step's number keys
    /// the random streams).
    fn coagulate(&mut self, dt: f64) {
        let t0 = Instant::now();
        let (dom, step) = (&self.setup.dom, self.step);
        let ps = self.parts.as_mut().unwrap();
        let Some(c) = ps.coag else {
            return;
        };
        for ((b, p), cs) in self
            .blocks
            .iter()
            .zip(ps.blocks.iter_mut())
            .zip(ps.coag_block_s.iter_mut())
        {
            let gas = ps.par.gas.as_ref().map(|gas| CoagGas {
                block: b,
                gas,
                field: ps.par.field,
            });
            let tb = Instant::now();
            let n = coagulate_block(dom, p, &c, gas, step, dt, &mut ps.coag_work);
            let s = tb.elapsed().as_secs_f64();
            *cs += s;
            self.bal.coag_work(s);
            ps.coag_events += n.events;
            ps.coag_fragmentations += n.fragmentations;
            ps.coag_runaway += n.runaway;
        }
        ps.coag_s += t0.elapsed().as_secs_f64();
    }

    /// Orders each block's particles by cell, so that the kicks walk the grid in memory
    /// order. (Only the storage order changes: no result depends on it.)
    fn sort_particles_by_cell(&mut self) {
        let dom = &self.setup.dom;
        let ps = self.parts.as_mut().unwrap();
        let keys = &mut ps.keys;
        for (li, p) in ps.blocks.iter_mut().enumerate() {
            let g = &self.blocks[li].geom;
            keys.clear();
            keys.extend((0..p.len()).map(|i| {
                let c = [0, 1, 2].map(|d| {
                    if dom.active[d] {
                        ((((p.x[d][i] - dom.lo[d]) / dom.dx[d]).floor() as i64 - g.off[d] as i64).max(0)) as u64
                    } else {
                        0
                    }
                });
                c[0] + g.n[0] as u64 * (c[1] + g.n[1] as u64 * c[2])
            }));
            p.sort_by_keys(keys, &mut ps.order);
        }
    }

    /// Kicks every particle by `h`; with back-reaction also the gas (see
    /// [`crate::particles::backreaction`]).
    fn kick_all(&mut self, h: f64) {
        let dom = &self.setup.dom;
        let ps = self.parts.as_mut().unwrap();
        if !ps.backreaction {
            for (b, p) in self.blocks.iter().zip(ps.blocks.iter_mut()) {
                kick_block(dom, b, p, &ps.par, h, &mut ps.vel);
            }
            return;
        }
        // The lists of the previous kick serve again if the particles have only been kicked
        // since (a closing kick and the next opening one): their velocities are taken again.
        let reuse = std::mem::take(&mut self.parts.as_mut().unwrap().lists_current);
        if reuse {
            self.refresh_halo_velocities();
        } else {
            let w = self.parts.as_ref().unwrap().par.kernel.reach() as i64;
            self.collect_halos([0, 1, 2].map(|d| if self.setup.dom.active[d] { w } else { 0 }));
        }
        let (dom, comm) = (&self.setup.dom, self.comm);
        let PartSim {
            par,
            blocks,
            halos,
            rho_d,
            kick_lists,
            table,
            ..
        } = self.parts.as_mut().unwrap();
        let gas = par.gas.as_ref().expect("back-reaction needs a gas");
        let vol = dom.cell_volume();
        let epstein = par.law == crate::particles::DragLaw::Epstein;
        // (Heights for the frame's forces, grain masses for the Epstein drag.)
        let extras = par.frame.is_some() || epstein;
        // 1. Per block: own particles then halo copies in the deposit order with their
        // stencils (positions do not change during the kick); the dust density and momentum
        // they deposit into the interior cells; then their ghosts.
        for li in 0..blocks.len() {
            let g = &self.blocks[li].geom;
            let kl = &mut kick_lists[li];
            if reuse {
                kl.refresh_velocities(&blocks[li], &halos[li]);
            } else {
                kl.build(dom, par.kernel, g, &blocks[li], &halos[li], extras);
            }
            kl.deposit_dust(g, vol, &mut rho_d[li]);
        }
        for d in 0..3 {
            self.exch
                .exchange(comm, d, true, rho_d, br::DUST_VARS, &br::dust_signs(d));
        }
        // 2. Kicks of own and halo particles from the same gas state; 3. deposits of what
        // they gained, with the opposite sign, into the gas, in the list's order.
        // In a shearing box (one stopping time: Epstein drag with back-reaction is refused
        // there) the kick's constants once per kick.
        let ck = par
            .frame
            .map(|fr| (fr, crate::disk::kicks::CoupledKick::new(&fr, par.t_stop, h)));
        let dk = br::DispersedKick::new(par.t_stop, h);
        let mut v1s = [[0.0; 3]; CHUNK];
        let mut frame_scratch = FrameChunk::default();
        for li in 0..blocks.len() {
            let b = &mut self.blocks[li];
            let kl = &kick_lists[li];
            table.fill(b, gas, par.field, &rho_d[li], epstein, par.kernel.reach());
            if let Some(fr) = &par.frame {
                // The frame's forces on the gas, coupled to the cell's dust, from the state the
                // kicks read (the table holds it).
                crate::disk::source::gas_frame_kick(
                    fr,
                    dom,
                    b,
                    gas,
                    &rho_d[li],
                    [par.accel[0], par.accel[1]],
                    par.t_stop,
                    h,
                );
            }
            let own = &mut blocks[li];
            let g = b.geom.clone();
            let kick = |r: std::ops::Range<usize>, at: &AtChunk, gain: &mut [[f64; 4]]| {
                if let Some((fr, ck)) = &ck {
                    // The frame's terms act on particle, dust and gas within the kick; the gas
                    // gets only the drag's share (its own frame forces come with the kick).
                    // The kicks of the chunk at once, from its inputs gathered first.
                    let s = &mut frame_scratch;
                    for (j, e) in r.clone().enumerate() {
                        let (v, z) = (kl.v[e], kl.z[e]);
                        s.eps[j] = at.rho_d[j] / at.rho_g[j];
                        s.vbar[j] = at.vbar(j, v);
                        s.u[j] = [at.u[0][j], at.u[1][j], at.u[2][j]];
                        s.a[j] = crate::particles::rotating::accel_at(par, fr, z);
                        s.f[j] = [fr.pressure_force(), 0.0, fr.gravity_z(z)];
                    }
                    let v = &kl.v[r.clone()];
                    ck.kick_many(v, &s.vbar, &s.u, &s.a, &s.f, &s.eps, &mut v1s, &mut s.iv);
                    for (j, e) in r.clone().enumerate() {
                        let mass = kl.mass[e];
                        let (jd, work) = crate::disk::kicks::drag_share(fr, v[j], v1s[j], s.iv[j], s.a[j], h);
                        gain[j] = [mass * jd[0], mass * jd[1], mass * jd[2], mass * work];
                    }
                } else if !epstein {
                    // The plain kick, vectorized over the chunk.
                    dk.kick_chunk(&kl.v[r.clone()], &kl.mass[r.clone()], at, par.accel, &mut v1s, gain);
                } else {
                    for (j, e) in r.clone().enumerate() {
                        let (v, mass) = (kl.v[e], kl.mass[e]);
                        let at = at.at(j, v);
                        let eps = at.rho_d / at.rho_g;
                        let ts = par.epstein_time(kl.grain_mass[e], at.rho_g, at.cs);
                        let (v1, vm) = br::DispersedKick::new(ts, h).kick(v, at.vbar, at.u, par.accel, eps);
                        // What the drag took from the gas: the particle's gain less the
                        // external acceleration's impulse and work.
                        (v1s[j], gain[j]) = (v1, br::drag_gain(mass, v, v1, par.accel, h, vm));
                    }
                }
                for (j, e) in r.enumerate() {
                    if let Some(i) = kl.own_index(e) {
                        for q in 0..3 {
                            own.v[q][i] = v1s[j][q];
                        }
                    }
                }
            };
            // (The momenta and the energy are consecutive variables.)
            if gas.nvar > EN {
                kl.kick_each::<4>(&g, table, vol, &mut b.u, gas.var0 + MX, kick);
            } else {
                kl.kick_each::<3>(&g, table, vol, &mut b.u, gas.var0 + MX, kick);
            }
        }
    }

    /// Hit-and-stick collisions at the end of a step (see [`crate::particles::sticking`]):
    /// the cell rule in one pass, the radius rule in rounds (halo copies, mutual nearest
    /// pairs merged, aggregates migrated) until no rank finds a pair.
    fn stick(&mut self) {
        let t0 = Instant::now();
        let dom = &self.setup.dom;
        let ps = self.parts.as_mut().unwrap();
        let halo_w = match &ps.sticking {
            None => return,
            Some(StickMode::Cell) => {
                for p in ps.blocks.iter_mut() {
                    ps.merges += stick_cells(dom, p, &mut ps.stick_work);
                }
                None
            }
            Some(StickMode::Radius(st)) => Some(st.halo),
        };
        if let Some(w) = halo_w {
            loop {
                self.collect_halos(w);
                let ps = self.parts.as_mut().unwrap();
                let Some(StickMode::Radius(st)) = &ps.sticking else {
                    unreachable!()
                };
                let mut merged = 0u64;
                let dom = &self.setup.dom;
                for li in 0..ps.blocks.len() {
                    let g = &self.setup.dec.blocks[ps.block_ids[li]];
                    merged += st.radius_round(dom, g, &mut ps.blocks[li], &ps.halos[li], &mut ps.stick_work);
                }
                ps.merges += merged;
                ps.stick_rounds += 1;
                self.migrate();
                let mut total = 0u64;
                self.comm.all_reduce_into(&merged, &mut total, SystemOperation::sum());
                if total == 0 {
                    break;
                }
            }
        } else {
            // An aggregate's centre of mass may round into the next cell, even the next block.
            self.migrate();
        }
        self.parts.as_mut().unwrap().stick_s += t0.elapsed().as_secs_f64();
    }

    /// Hands every particle that left its block to the block that owns it now: a move on
    /// this rank, one message per neighbouring rank otherwise. Outflow faces remove
    /// particles (counted), periodic ones wrap them, reflecting ones mirror them.
    fn migrate(&mut self) {
        let ps = self.parts.as_mut().unwrap();
        let (dom, dec) = (&self.setup.dom, &self.setup.dec);
        for o in ps.out.iter_mut() {
            o.clear();
        }
        ps.moves.clear();
        for (li, p) in ps.blocks.iter_mut().enumerate() {
            let gid = ps.block_ids[li];
            let mut i = 0;
            while i < p.len() {
                if p.stays(i) {
                    i += 1;
                    continue;
                }
                let mut x = [p.x[0][i], p.x[1][i], p.x[2][i]];
                let mut v = [p.v[0][i], p.v[1][i], p.v[2][i]];
                match place(dom, dec, &mut x, &mut v, ps.shear_dy) {
                    Place::Lost => {
                        p.swap_remove(i);
                        ps.lost += 1;
                    }
                    Place::Block(nb) => {
                        for q in 0..3 {
                            p.x[q][i] = x[q];
                            p.v[q][i] = v[q];
                        }
                        if nb == gid {
                            i += 1;
                            continue;
                        }
                        let owner = dec.owner[nb];
                        if owner == self.rank {
                            ps.moves.push((nb, p.get(i)));
                            p.swap_remove(i);
                        } else if let Some(k) = ps.peers.index(owner) {
                            ps.out[k].push(f64::from_bits(nb as u64));
                            ps.out[k].extend_from_slice(&p.get(i).to_words());
                            p.swap_remove(i);
                        } else {
                            // Farther than a neighbour: cannot be routed; reported as a failure.
                            ps.stray += 1;
                            i += 1;
                        }
                    }
                }
            }
            p.forget_stays();
        }
        // (The messages are timed as exchange; the hand-over above is particle work.)
        let t0 = Instant::now();
        ps.peers.exchange(self.comm, &ps.out, &mut ps.inp);
        self.exchange_s += t0.elapsed().as_secs_f64();
        let local = &self.setup.dec.local_index;
        for buf in &ps.inp {
            for rec in buf.chunks_exact(RECORD + 1) {
                let nb = rec[0].to_bits() as usize;
                ps.blocks[local[nb]].push(&Particle::from_words(&rec[1..]));
            }
        }
        for (nb, p) in ps.moves.drain(..) {
            ps.blocks[local[nb]].push(&p);
        }
    }
}
