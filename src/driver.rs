//! The time loop: the CFL step agreed over ranks, the split sweeps with their ghost
//! exchanges, the health check, outputs and the run summary.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use mpi::collective::SystemOperation;
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;

use crate::config::{Config, FluidKind};
use crate::error::RunError;
use crate::exchange::particles::Peers;
use crate::exchange::GhostExchange;
use crate::fluid::{Block, Fluids, EN, MX, RHO};
use crate::mesh::{Decomposition, Domain, NG};
use crate::output::{self, xdmf, OutputMeta};
use crate::particles::backreaction as br;
use crate::particles::kernel::Stencil1;
use crate::particles::push::{
    drift, kick_block, kick_drift_block, kick_drift_block_from, max_speeds, owner_block, place, step_limit, KickPar,
    KickScratch, Place,
};
use crate::particles::sticking::{stick_cells, Halo, StickWork, Sticking};
use crate::particles::{Particle, Particles, RECORD};
use crate::problems::{self, Problem};
use crate::rtvd::freezing;
use crate::sweep::{mhd_floors, sweep_block, FloorCount, Part, SweepWork};
use smallvec::SmallVec;

mod checkpoint;
pub use checkpoint::FORMAT as CHECKPOINT_FORMAT;

/// The sticking radius of a scene in length units (default: the smallest cell width).
pub fn sticking_radius(dom: &Domain, pc: &crate::config::ParticlesCfg) -> f64 {
    let dx_min = (0..3)
        .filter(|&d| dom.active[d])
        .map(|d| dom.dx[d])
        .fold(f64::INFINITY, f64::min);
    pc.sticking.radius_in(dx_min)
}

/// Options of a run that do not belong to the scene.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Rank 0 prints only warnings, errors and the final summary.
    pub quiet: bool,
    /// When the process started (the wall-clock limit counts from there; None: when the
    /// run starts).
    pub started: Option<Instant>,
}

/// Everything a scene resolves to before anything runs (also what `--check` prints).
pub struct Setup {
    /// The scene.
    pub cfg: Config,
    /// The grid.
    pub dom: Domain,
    /// Blocks and owners.
    pub dec: Decomposition,
    /// Fluids and variable layout.
    pub fluids: Fluids,
    /// The initial condition.
    pub problem: Box<dyn Problem>,
    /// The initial particles of the whole domain (empty without `[particles]`).
    pub particles: Vec<Particle>,
}

impl Setup {
    /// Resolves and checks a scene for `nranks` ranks; relative file names in the scene are
    /// taken from `base_dir` (the problem file's folder). No file is written.
    pub fn new(cfg: Config, nranks: usize, base_dir: &Path) -> Result<Setup, RunError> {
        let dom = Domain::from_config(&cfg);
        let dec = Decomposition::new(&dom, cfg.domain.blocks.as_deref(), nranks)?;
        let fluids = Fluids::from_config(&cfg);
        let problem = problems::create(&cfg, &fluids, &dom)?;
        let mut particles = Vec::new();
        if let Some(pc) = &cfg.particles {
            if pc.sticking.mode == crate::config::StickingMode::Radius {
                let st = crate::particles::sticking::Sticking::new(&dom, sticking_radius(&dom, pc));
                for d in (0..3).filter(|&d| dom.active[d]) {
                    let wraps = dom.bc[d][0] == crate::mesh::Boundary::Periodic;
                    if (dec.nb[d] > 1 || wraps) && st.halo[d] > dec.bsize[d] as i64 {
                        return crate::error::input_err(format!(
                            "particles.sticking.radius = {}: the neighbour search needs blocks at least {} cells wide \
                             (2 radii + 1 cell) along dimension {d}, but they are {}; use fewer blocks \
                             (domain.blocks) or ranks, or a smaller radius",
                            st.r, st.halo[d], dec.bsize[d]
                        ));
                    }
                }
            }
            particles = crate::particles::init::initial_particles(&pc.init, &dom, base_dir)?;
            problem.init_particles(&dom, &mut particles)?;
        }
        Ok(Setup {
            particles,
            cfg,
            dom,
            dec,
            fluids,
            problem,
        })
    }

    /// A human-readable description of the resolved set-up.
    pub fn describe(&self) -> String {
        let d = &self.dom;
        let nd = d.ndim;
        let mut s = String::new();
        s += &format!("problem      {}\n", self.cfg.problem.name);
        if !self.cfg.problem.params.is_empty() {
            s += &format!("  parameters {}\n", toml::Value::Table(self.cfg.problem.params.clone()));
        }
        s += &format!(
            "domain       n = {:?}, lo = {:?}, hi = {:?}\n",
            &d.n[..nd],
            &d.lo[..nd],
            &d.hi[..nd]
        );
        s += &format!("  dx         {:?}\n", &d.dx[..nd]);
        s += &format!(
            "  boundary   {}\n",
            (0..nd)
                .map(|i| format!("{:?}/{:?}", d.bc[i][0], d.bc[i][1]).to_lowercase())
                .collect::<Vec<_>>()
                .join(", ")
        );
        s += &format!(
            "blocks       {:?} of {:?} cells ({} blocks, {} ghost cells per side)\n",
            &self.dec.nb[..nd],
            &self.dec.bsize[..nd],
            self.dec.blocks.len(),
            crate::mesh::NG
        );
        for r in 0..self.dec.nranks {
            let lb = self.dec.local_blocks(r);
            s += &format!("  rank {r:<5} blocks {}..={} ({})\n", lb[0], lb[lb.len() - 1], lb.len());
        }
        s += &format!(
            "time         t_end = {}, cfl = {}, max_steps = {}\n",
            self.cfg.time.t_end,
            self.cfg.time.cfl,
            if self.cfg.time.max_steps == u64::MAX {
                "none".to_string()
            } else {
                self.cfg.time.max_steps.to_string()
            }
        );
        s += &format!("scheme       RTVD, limiter = {}\n", self.cfg.scheme.limiter.name());
        if self.fluids.list.iter().any(|f| f.hlld) {
            s += "  ionized    MUSCL-Hancock sweeps with the HLLD flux (mhd.flux = \"hlld\")\n";
        }
        for f in &self.fluids.list {
            s += &format!("fluid        {} ({:?}", f.name, f.kind);
            match f.kind {
                FluidKind::Adiabatic | FluidKind::Ionized => s += &format!(", gamma = {}", f.gamma),
                FluidKind::Isothermal => s += &format!(", c_s = {}", f.cs_iso),
                FluidKind::Dust => {}
            }
            s += &format!(
                ", floors rho {} p {}, freezing_smooth {})\n",
                f.density_floor, f.pressure_floor, f.freezing_smooth
            );
        }
        let o = &self.cfg.output;
        s += &format!(
            "output       dir = {}, name = {}, dt = {}, every = {}\n",
            o.dir.display(),
            o.base_name(&self.cfg.problem.name),
            o.dt.map(|x| x.to_string()).unwrap_or("-".into()),
            o.every.map(|x| x.to_string()).unwrap_or("-".into())
        );
        s
    }
}

/// Figures of a finished run (the content of `summary.json`).
#[derive(Debug, Clone, serde::Serialize)]
pub struct Summary {
    /// Problem name.
    pub problem: String,
    /// Number of ranks.
    pub ranks: usize,
    /// Number of blocks.
    pub blocks: usize,
    /// Steps taken.
    pub steps: u64,
    /// Final simulated time.
    pub t: f64,
    /// Wall seconds of the time loop (outputs included, start-up excluded).
    pub wall_s: f64,
    /// Cells of the domain times steps per wall second (all ranks together).
    pub cell_updates_per_s: f64,
    /// Particle pushes per wall second (0: no particles in this scene).
    pub particle_updates_per_s: f64,
    /// Number of particles at the end.
    pub particles: u64,
    /// Particles removed at outflow faces.
    pub particles_lost: u64,
    /// Largest |div B| dx over the cells at the end of the run, relative to the largest |B|
    /// of the domain (with `[mhd]`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_div_b: Option<f64>,
    /// Hit-and-stick collisions (absent when off).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sticking: Option<StickSummary>,
    /// (M_end - M_0) / M_0, total mass of all fluids.
    pub mass_rel_change: f64,
    /// |P_end - P_0|, total momentum of all fluids (vector norm).
    pub momentum_abs_change: f64,
    /// (E_end - E_0) / E_0, total energy of the adiabatic fluids (0 if none).
    pub energy_rel_change: f64,
    /// Why the run stopped: "t_end", "max_steps", or, with a checkpoint to continue from,
    /// "SIGTERM", "SIGUSR1", "wall_limit", "stop_file".
    pub stop: String,
    /// Steps redone with a smaller dt (over the whole run).
    pub retries: u64,
    /// The last checkpoint written by this run (absent: none).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub checkpoint: Option<String>,
    /// The step this run continued from (absent: it started from the initial condition).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub restarted_at_step: Option<u64>,
    /// Number of output files written.
    pub outputs: u64,
    /// Floors applied, per fluid: [density, pressure].
    pub floors: std::collections::BTreeMap<String, [u64; 2]>,
    /// Largest |velocity component| over the run (checked states), per fluid.
    pub max_velocity: std::collections::BTreeMap<String, f64>,
    /// Wall seconds of rank 0 in ghost exchanges (communication and boundary fills).
    pub exchange_s: f64,
    /// Wall seconds of rank 0 writing outputs.
    pub io_s: f64,
    /// Wall seconds of rank 0 in the sweeps along x, y and z (kernel only).
    pub sweep_s: [f64; 3],
    /// Cell updates per wall second of the steps alone (outputs excluded).
    pub cell_updates_per_s_steps: f64,
}

impl Summary {
    /// Whether the run was stopped before its end by a signal, the wall limit or a `stop`
    /// command (with a checkpoint to continue from).
    pub fn stopped_early(&self) -> bool {
        !matches!(self.stop.as_str(), "t_end" | "max_steps")
    }
}

/// What the collisions did over a run.
#[derive(Debug, Clone, serde::Serialize)]
pub struct StickSummary {
    /// "cell" or "radius".
    pub mode: String,
    /// Sticking radius (radius mode).
    pub radius: Option<f64>,
    /// Particles merged into aggregates (the particle count fell by this much).
    pub merges: u64,
    /// Search rounds (radius mode: at least one per step).
    pub rounds: u64,
    /// Wall seconds in the collision passes (slowest rank).
    pub time_s: f64,
}

/// A simulation in progress on this rank.
pub struct Sim<'c> {
    comm: &'c SimpleCommunicator,
    rank: usize,
    /// The resolved scene.
    pub setup: Setup,
    /// This rank's blocks.
    pub blocks: Vec<Block>,
    exch: GhostExchange,
    /// Scratch of the field steps: cell-centred field, CT work.
    bcen: Vec<f64>,
    ct_work: crate::mhd::ct::CtWork,
    /// Ghost layers the particle kernel reaches (the gas the closing kick reads): the fill
    /// before that kick goes this deep only, cheaper than a full fill.
    kick_depth: usize,
    work: SweepWork,
    signs: [Vec<f64>; 3],
    /// Floors applied so far, per fluid.
    pub floors: Vec<FloorCount>,
    /// Simulated time.
    pub t: f64,
    /// Steps taken.
    pub step: u64,
    outputs: Vec<xdmf::Entry>,
    /// The particles, when the scene has them.
    pub parts: Option<PartSim>,
    /// Largest |velocity component| seen so far, per fluid.
    pub vmax: Vec<f64>,
    /// Wall seconds spent in ghost exchanges.
    pub exchange_s: f64,
    /// Wall seconds spent in the sweeps along x, y, z.
    pub sweep_s: [f64; 3],
    /// Wall seconds spent writing outputs.
    pub io_s: f64,
    /// The fields of this rank's blocks as an output writes them (kept between outputs).
    out_bufs: Vec<Vec<f64>>,
    out_dir: PathBuf,
    base: String,
    /// The run's counters (what a checkpoint keeps besides the fields and particles).
    pub run: RunState,
    /// Buffers of the per-step reduction.
    red_local: Vec<f64>,
    red_global: Vec<f64>,
}

/// The counters of a run that a checkpoint keeps, so that a continued run numbers and times
/// its outputs and checkpoints as the uninterrupted run would.
#[derive(Debug, Clone, Default)]
pub struct RunState {
    /// k of the next output time k · output.dt.
    pub next_out_k: u64,
    /// Step of the last output.
    pub last_output_step: u64,
    /// k of the next checkpoint time k · output.checkpoint_dt.
    pub next_ck_k: u64,
    /// Checkpoints written so far (the number of the next).
    pub checkpoints: u64,
    /// Steps redone with a smaller dt.
    pub retries: u64,
    /// Total mass, momentum and energy at the start of the whole run.
    pub total0: [f64; 5],
    /// dt of the last step (0 before the first).
    pub dt_last: f64,
    /// Whether the state came from a checkpoint.
    pub restarted: bool,
    /// Step of the last checkpoint this run wrote (not kept in checkpoints).
    pub checkpoints_step: Option<u64>,
}

/// Fault injection for the tests of the redo: with `PIERNIK_MPI_FAULT=redo:R:S` rank `R`
/// reports, once, twice the Courant number that step `S` reached, so that the step is redone
/// with a smaller dt. `redo-copy:R:S` does the same, and the particles of every step's start
/// are kept by whole copies ([`plain_copies`]): the reference the kept buffers and logs of
/// [`Sim::advance_keeping`] are tested against.
fn redo_fault(rank: usize, step: u64) -> bool {
    static SPEC: std::sync::OnceLock<Option<(i32, u64)>> = std::sync::OnceLock::new();
    static FIRED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);
    let spec = SPEC.get_or_init(|| output::fault_spec("redo").or_else(|| output::fault_spec("redo-copy")));
    *spec == Some((rank as i32, step)) && !FIRED.swap(true, std::sync::atomic::Ordering::Relaxed)
}

/// Whether the particles of a step's start are kept by whole copies only
/// (`PIERNIK_MPI_FAULT=redo-copy:R:S`, see [`redo_fault`]).
fn plain_copies() -> bool {
    static SPEC: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *SPEC.get_or_init(|| output::fault_spec("redo-copy").is_some())
}

/// The state before a step, kept so that a step that failed can be redone with a smaller dt.
#[derive(Default)]
struct Snapshot {
    u: Vec<Vec<f64>>,
    parts: Vec<Particles>,
    counters: (u64, u64, u64, u64),
    t: f64,
    step: u64,
    run: RunState,
    floors: Vec<FloorCount>,
    vmax: Vec<f64>,
    /// Whether the step after the last save keeps the particles itself: `parts` then holds
    /// their positions and velocities (as [`Sim::advance_keeping`] leaves them) and the
    /// lists' logs the rest; otherwise `parts` is a whole copy.
    logged: bool,
}

impl Snapshot {
    /// Copies the state of `sim` (reusing the buffers of the previous copy). The particles
    /// are copied here only if the step cannot keep them itself ([`Sim::keeps_particles`]):
    /// otherwise [`Sim::advance_keeping`] leaves them in [`Snapshot::parts`] as it moves them.
    fn save(&mut self, sim: &mut Sim) {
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
    fn restore(&self, sim: &mut Sim) {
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
            ps.stray = 0;
        }
        sim.t = self.t;
        sim.step = self.step;
        sim.run.clone_from(&self.run);
        sim.floors.clone_from(&self.floors);
        sim.vmax.clone_from(&self.vmax);
    }
}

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
    /// Per local block: halo copies of neighbouring particles (unshifted, with the shift).
    halos: Vec<Vec<Halo>>,
    /// Hit-and-stick collisions (None: off).
    sticking: Option<StickMode>,
    stick_work: StickWork,
    /// Particles merged away by collisions (this rank).
    pub merges: u64,
    /// Collision rounds done (radius mode; the same on every rank).
    pub stick_rounds: u64,
    /// Wall seconds in the collision passes (this rank).
    pub stick_s: f64,
    /// Per local block: dust density and momentum deposited by the particles (block layout,
    /// [`br::DUST_VARS`] arrays).
    rho_d: Vec<Vec<f64>>,
    /// Per local block: own particles followed by the halo copies, and their id order.
    lists: Vec<Vec<Particle>>,
    orders: Vec<Vec<usize>>,
    stencils: Vec<Vec<[Stencil1; 3]>>,
    order: Vec<usize>,
    dmom: Vec<[f64; 4]>,
    vel: KickScratch,
    keys: Vec<u64>,
}

impl PartSim {
    fn new(setup: &Setup, rank: usize) -> PartSim {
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
            grain: (pc.grain_density.unwrap_or(0.0), pc.grain_size.unwrap_or(0.0)),
            accel,
            field: gas
                .as_ref()
                .filter(|f| f.kind == FluidKind::Ionized)
                .and(setup.fluids.mhd),
            gas,
        };
        let block_ids = setup.dec.local_blocks(rank);
        let mut blocks = vec![Particles::default(); block_ids.len()];
        for p in &setup.particles {
            let b = owner_block(dom, &setup.dec, p.x);
            if setup.dec.owner[b] == rank {
                let li = b - block_ids[0];
                blocks[li].push(p);
            }
        }
        let peers = Peers::new(dom, &setup.dec, rank);
        let n = peers.ranks.len();
        let nl = block_ids.len();
        let targets = block_ids
            .iter()
            .map(|&b| crate::exchange::particles::halo_targets(dom, &setup.dec, b))
            .collect();
        let rho_d = if pc.backreaction {
            vec![vec![0.0; br::DUST_VARS * setup.dec.blocks[0].len]; nl]
        } else {
            Vec::new()
        };
        let sticking = match pc.sticking.mode {
            crate::config::StickingMode::None => None,
            crate::config::StickingMode::Cell => Some(StickMode::Cell),
            crate::config::StickingMode::Radius => {
                Some(StickMode::Radius(Sticking::new(dom, sticking_radius(dom, pc))))
            }
        };
        PartSim {
            sticking,
            stick_work: StickWork::default(),
            merges: 0,
            stick_rounds: 0,
            stick_s: 0.0,
            backreaction: pc.backreaction,
            targets,
            halos: vec![Vec::new(); nl],
            rho_d,
            lists: vec![Vec::new(); nl],
            orders: vec![Vec::new(); nl],
            stencils: vec![Vec::new(); nl],
            order: Vec::new(),
            keys: Vec::new(),
            dmom: Vec::new(),
            vel: Default::default(),
            needs_gas: par.gas.is_some(),
            par,
            frac: pc.max_cell_fraction,
            blocks,
            block_ids,
            peers,
            out: vec![Vec::new(); n],
            inp: vec![Vec::new(); n],
            moves: Vec::new(),
            lost: 0,
            pushes: 0,
            stray: 0,
        }
    }

    /// Number of particles on this rank.
    pub fn count(&self) -> usize {
        self.blocks.iter().map(|b| b.len()).sum()
    }
}

/// The collision variant of a run.
enum StickMode {
    Cell,
    Radius(Sticking),
}

/// What the ranks agreed on after a step.
struct Agreed {
    /// The next step's dt (fluids and particles).
    dt: f64,
    /// The fluids' CFL step alone.
    dt_fluid: f64,
    /// The failure message, if the state is not physical.
    fail: Option<String>,
    /// The control requests of all ranks (max).
    req: crate::control::Request,
}

/// A cell that failed the health check.
struct Failure {
    block: usize,
    cell: [usize; 3],
    fluid: String,
    what: String,
}

impl<'c> Sim<'c> {
    /// Builds this rank's blocks and fills them with the initial condition.
    pub fn new(comm: &'c SimpleCommunicator, setup: Setup, out_dir: PathBuf) -> Sim<'c> {
        let rank = comm.rank() as usize;
        let nvar = setup.fluids.nvar;
        let mut blocks: Vec<Block> = setup
            .dec
            .local_blocks(rank)
            .into_iter()
            .map(|b| Block::new(setup.dec.blocks[b].clone(), nvar))
            .collect();
        for b in blocks.iter_mut() {
            setup.problem.init_block(&setup.dom, &setup.fluids, b);
        }
        let exch = GhostExchange::new(&setup.dom, &setup.dec, rank);
        // The kernel's reach; one layer more when the drag reads the cell-centred field,
        // whose outermost cell needs its upper face.
        let kick_depth = setup.cfg.particles.as_ref().map_or(0, |p| {
            let field = p.drag == crate::particles::DragLaw::Epstein && setup.fluids.mhd.is_some();
            p.kernel.reach() + field as usize
        });
        let signs = [0, 1, 2].map(|d| setup.fluids.reflect_signs(d));
        let base = setup.cfg.output.base_name(&setup.cfg.problem.name).to_string();
        let nf = setup.fluids.list.len();
        let parts = setup.cfg.particles.as_ref().map(|_| PartSim::new(&setup, rank));
        Sim {
            comm,
            rank,
            setup,
            blocks,
            exch,
            bcen: Vec::new(),
            ct_work: Default::default(),
            kick_depth,
            work: SweepWork::default(),
            signs,
            floors: vec![FloorCount::default(); nf],
            t: 0.0,
            step: 0,
            outputs: Vec::new(),
            parts,
            vmax: vec![0.0; nf],
            exchange_s: 0.0,
            sweep_s: [0.0; 3],
            io_s: 0.0,
            out_bufs: Vec::new(),
            out_dir,
            base,
            run: RunState::default(),
            red_local: Vec::new(),
            red_global: Vec::new(),
        }
    }

    /// Fills the ghosts of every active dimension, edges and corners included.
    pub fn fill_all_ghosts(&mut self) {
        let nvar = self.setup.fluids.nvar;
        for d in 0..3 {
            self.exch
                .exchange(self.comm, d, true, &mut self.blocks, nvar, &self.signs[d]);
        }
    }

    /// Advances every block by one split step of `dt`: sweeps x-y-z on even steps, z-y-x on
    /// odd ones, each after the exchange of the ghosts it needs.
    pub fn advance(&mut self, dt: f64) {
        self.advance_keeping(dt, None);
    }

    /// Whether [`Sim::advance_keeping`] can keep the particles of the step's start as it
    /// moves them: the opening kick and drift fused (no back-reaction), and the step changes
    /// the particle lists only by migration and the sort by cell, which their logs take back
    /// (no collisions).
    fn keeps_particles(&self) -> bool {
        self.parts
            .as_ref()
            .is_some_and(|p| !p.backreaction && p.sticking.is_none())
            && !plain_copies()
    }

    /// Whether this step sorts the particles by cell (every 16th).
    fn sorts_particles(&self) -> bool {
        self.step.is_multiple_of(16)
    }

    /// [`Sim::advance`], and with `keep` (when [`Sim::keeps_particles`]) the positions and
    /// velocities of the step's start left in `keep` (one per local block, the buffers
    /// reused) and the changes to the lists logged ([`Particles::start_log`]): the opening
    /// kick and drift write the moved particles into the buffers of `keep` swapped in, so
    /// that the state a redo of the step needs costs no copy of its own.
    fn advance_keeping(&mut self, dt: f64, keep: Option<&mut Vec<Particles>>) {
        // Particles: first half kick with the gas at t (its ghosts are current from the end
        // of the previous step), drift, and hand-over of those that left their block.
        if self.parts.is_some() {
            if self.parts.as_ref().is_some_and(|p| p.backreaction) {
                // The previous kick changed the gas: its ghosts must be refreshed.
                let t0 = Instant::now();
                self.fill_all_ghosts();
                self.exchange_s += t0.elapsed().as_secs_f64();
                self.kick_all(0.5 * dt);
                let ps = self.parts.as_mut().unwrap();
                for p in ps.blocks.iter_mut() {
                    drift(&self.setup.dom, p, dt);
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
            self.migrate();
            if self.sorts_particles() {
                self.sort_particles_by_cell();
            }
        }
        let order = if self.step.is_multiple_of(2) {
            [0, 1, 2]
        } else {
            [2, 1, 0]
        };
        if self.setup.fluids.mhd.is_some() {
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
        } else {
            self.gas_sweeps(order, dt);
        }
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
        if self.parts.is_some() {
            self.kick_all(0.5 * dt);
            let ps = self.parts.as_mut().unwrap();
            ps.pushes += ps.count() as u64;
            // Collisions between the particles where the step left them (velocities at t + dt).
            self.stick();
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
        let (dom, lim) = (&self.setup.dom, self.setup.cfg.scheme.limiter);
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
        let (dom, lim) = (&self.setup.dom, self.setup.cfg.scheme.limiter);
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
        let w = self.parts.as_ref().unwrap().par.kernel.reach() as i64;
        self.collect_halos([0, 1, 2].map(|d| if self.setup.dom.active[d] { w } else { 0 }));
        let (dom, comm) = (&self.setup.dom, self.comm);
        let PartSim {
            par,
            blocks,
            halos,
            rho_d,
            lists,
            orders,
            stencils,
            dmom,
            ..
        } = self.parts.as_mut().unwrap();
        let gas = par.gas.as_ref().expect("back-reaction needs a gas");
        let vol = dom.cell_volume();
        // 1. Per block: own particles then halo copies, their stencils and id order (positions
        // do not change during the kick); the dust density and momentum they deposit into the
        // interior cells, in id order; then their ghosts.
        for li in 0..blocks.len() {
            let g = &self.blocks[li].geom;
            let (list, order, st) = (&mut lists[li], &mut orders[li], &mut stencils[li]);
            list.clear();
            list.extend((0..blocks[li].len()).map(|i| blocks[li].get(i)));
            list.extend(halos[li].iter().map(|h| {
                let mut p = h.p;
                p.x = [0, 1, 2].map(|d| p.x[d] + h.shift[d]);
                p
            }));
            br::id_order(list, order);
            st.clear();
            st.extend(list.iter().map(|p| br::local_stencils(dom, par.kernel, p.x, g)));
            let rd = &mut rho_d[li];
            rd.fill(0.0);
            for &i in order.iter() {
                br::deposit_dust(g, &st[i], &list[i], vol, rd);
            }
        }
        for d in 0..3 {
            self.exch
                .exchange(comm, d, true, rho_d, br::DUST_VARS, &br::dust_signs(d));
        }
        // 2. Kicks of own and halo particles from the same gas state; 3. deposits of what
        // they gained, with the opposite sign, into the gas, in id order.
        for li in 0..blocks.len() {
            let b = &mut self.blocks[li];
            let g = b.geom.clone();
            let nloc = blocks[li].len();
            let (list, order, st) = (&lists[li], &orders[li], &stencils[li]);
            dmom.clear();
            for (i, p) in list.iter().enumerate() {
                let (rho_g, u, cs) = crate::particles::push::gas_at(b, gas, par.field, &st[i], true);
                let (rd, vbar) = br::dust_at(&g, &st[i], &rho_d[li], p.v);
                let eps = rd / rho_g;
                let ts = match par.law {
                    crate::particles::DragLaw::Epstein => {
                        crate::particles::drag::epstein(par.grain.0, par.grain.1, rho_g, cs)
                    }
                    _ => par.t_stop,
                };
                let v1: [f64; 3] = std::array::from_fn(|q| {
                    br::coupled_kick_dispersed(p.v[q], vbar[q], u[q], par.accel[q], ts, eps, h)
                });
                // What the drag took from the gas: the particle's gain less the external
                // acceleration's impulse and work.
                let vm: [f64; 3] =
                    std::array::from_fn(|q| br::kick_mean_velocity(p.v[q], vbar[q], u[q], par.accel[q], ts, eps, h));
                dmom.push(br::drag_gain(p, v1, par.accel, h, vm));
                if i < nloc {
                    for q in 0..3 {
                        blocks[li].v[q][i] = v1[q];
                    }
                }
            }
            let len = g.len;
            for &i in order {
                let dm = dmom[i];
                for q in 0..3 {
                    let arr = &mut b.u[(gas.var0 + MX + q) * len..(gas.var0 + MX + q + 1) * len];
                    br::deposit(&g, &st[i], -dm[q] / vol, arr);
                }
                if gas.nvar > EN {
                    let arr = &mut b.u[(gas.var0 + EN) * len..(gas.var0 + EN + 1) * len];
                    br::deposit(&g, &st[i], -dm[3] / vol, arr);
                }
            }
        }
    }

    /// Copies of the particles within `w[d]` cells of each local block's faces into the
    /// blocks next to them (periodic images with their shift), for the deposits of the
    /// back-reaction and the collision search.
    fn collect_halos(&mut self, w: [i64; 3]) {
        let t0 = Instant::now();
        let (dom, dec) = (&self.setup.dom, &self.setup.dec);
        let ps = self.parts.as_mut().unwrap();
        for h in ps.halos.iter_mut() {
            h.clear();
        }
        for o in ps.out.iter_mut() {
            o.clear();
        }
        let first = ps.block_ids[0];
        for li in 0..ps.blocks.len() {
            let g = &dec.blocks[ps.block_ids[li]];
            let p = &ps.blocks[li];
            for i in 0..p.len() {
                let x = [p.x[0][i], p.x[1][i], p.x[2][i]];
                let near = (0..3).any(|d| {
                    if !dom.active[d] {
                        return false;
                    }
                    let c = ((x[d] - dom.lo[d]) / dom.dx[d]).floor() as i64;
                    c - (g.off[d] as i64) < w[d] || (g.off[d] + g.n[d]) as i64 - 1 - c < w[d]
                });
                if !near {
                    continue;
                }
                for &(nb, shift) in &ps.targets[li] {
                    let xs = [x[0] + shift[0], x[1] + shift[1], x[2] + shift[2]];
                    if !crate::exchange::particles::in_halo(dom, dec, nb, xs, w) {
                        continue;
                    }
                    let rec = p.get(i);
                    let owner = dec.owner[nb];
                    if owner == self.rank {
                        ps.halos[nb - first].push(Halo { p: rec, shift });
                    } else if let Some(k) = ps.peers.index(owner) {
                        ps.out[k].push(f64::from_bits(nb as u64));
                        ps.out[k].extend_from_slice(&shift);
                        ps.out[k].extend_from_slice(&rec.to_words());
                    }
                }
            }
        }
        ps.peers.exchange(self.comm, &ps.out, &mut ps.inp);
        for buf in &ps.inp {
            for rec in buf.chunks_exact(RECORD + 4) {
                let nb = rec[0].to_bits() as usize;
                ps.halos[nb - first].push(Halo {
                    p: Particle::from_words(&rec[4..]),
                    shift: [rec[1], rec[2], rec[3]],
                });
            }
        }
        self.exchange_s += t0.elapsed().as_secs_f64();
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
        let t0 = Instant::now();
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
                match place(dom, dec, &mut x, &mut v) {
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
        ps.peers.exchange(self.comm, &ps.out, &mut ps.inp);
        let first = ps.block_ids[0];
        for buf in &ps.inp {
            for rec in buf.chunks_exact(RECORD + 1) {
                let nb = rec[0].to_bits() as usize;
                ps.blocks[nb - first].push(&Particle::from_words(&rec[1..]));
            }
        }
        for (nb, p) in ps.moves.drain(..) {
            ps.blocks[nb - first].push(&p);
        }
        self.exchange_s += t0.elapsed().as_secs_f64();
    }

    /// The largest stable step of this rank's cells (CFL over every fluid and sweep
    /// direction), the largest |velocity component| per fluid, and the first cell that is
    /// not physical, if any.
    fn scan(&self, vmax: &mut [f64]) -> (f64, Option<Failure>) {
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
                    smooth: fl.freezing_smooth,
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

    /// The agreed time step, the fluids' own CFL step, the control requests of all ranks
    /// and, if any rank found an unphysical cell, the failure message.
    fn agree(&mut self, req: crate::control::Request) -> Agreed {
        // The reduction's words (buffers kept across steps: no allocation per step):
        // 1/dt, failing block, particle failure, 1/dt of the fluids, the requests, then the
        // largest velocity per fluid.
        let nf = self.setup.fluids.list.len();
        let nfix = 4 + req.words().len();
        let mut local = std::mem::take(&mut self.red_local);
        let mut global = std::mem::take(&mut self.red_global);
        local.resize(nfix + nf, 0.0);
        global.resize(nfix + nf, 0.0);
        let (dt_fluid, fail) = self.scan(&mut local[nfix..]);
        let mut dt = dt_fluid;
        // Particles: the step limit, and finite positions and velocities.
        let mut part_bad = 0.0;
        if let Some(ps) = &self.parts {
            let mut vmax = [0.0f64; 3];
            let mut ok = true;
            for p in &ps.blocks {
                let (vp, okp) = max_speeds(&self.setup.dom, p);
                for d in 0..3 {
                    vmax[d] = vmax[d].max(vp[d]);
                }
                ok &= okp;
            }
            dt = dt.min(step_limit(&self.setup.dom, vmax, ps.par.accel, ps.frac));
            if !ok {
                part_bad = 1.0;
            }
            if ps.stray > 0 {
                part_bad = 2.0;
            }
        }
        let nb = self.setup.dec.blocks.len() as f64;
        let inv = |x: f64| if x.is_finite() { 1.0 / x } else { 0.0 };
        local[..4].copy_from_slice(&[
            inv(dt),
            fail.as_ref().map(|f| nb - f.block as f64).unwrap_or(0.0),
            part_bad,
            inv(dt_fluid),
        ]);
        local[4..nfix].copy_from_slice(&req.words());
        if redo_fault(self.rank, self.step) {
            // Twice the Courant number of the step just done: it is redone.
            local[3] *= 2.0;
        }
        self.comm
            .all_reduce_into(&local[..], &mut global[..], SystemOperation::max());
        self.red_local = local;
        for (a, b) in self.vmax.iter_mut().zip(&global[nfix..]) {
            *a = a.max(*b);
        }
        let from_inv = |x: f64| if x > 0.0 { 1.0 / x } else { f64::INFINITY };
        let mut out = Agreed {
            dt: from_inv(global[0]),
            dt_fluid: from_inv(global[3]),
            fail: None,
            req: crate::control::Request::from_words(&global[4..nfix]),
        };
        let (g1, g2) = (global[1], global[2]);
        self.red_global = global;
        if g1 == 0.0 {
            let (step, t) = (self.step, self.t);
            out.fail = match g2 {
                0.0 => None,
                1.0 => Some(format!(
                    "numerical failure after step {step}: a particle has a NaN or infinite position or velocity (t = {t:e})"
                )),
                _ => Some(format!(
                    "numerical failure after step {step}: a particle moved farther than a neighbouring block in one step (t = {t:e})"
                )),
            };
            return out;
        }
        let block = (nb - g1) as usize;
        let owner = self.setup.dec.owner[block] as i32;
        let mut msg = [0u8; 512];
        if self.rank as i32 == owner {
            let f = fail.unwrap();
            let nd = self.setup.dom.ndim;
            let text = format!(
                "numerical failure after step {}: fluid '{}' has {} in block {} at cell {:?} (t = {:e})",
                self.step,
                f.fluid,
                f.what,
                f.block,
                &f.cell[..nd],
                self.t
            );
            let bytes = text.as_bytes();
            let n = bytes.len().min(msg.len());
            msg[..n].copy_from_slice(&bytes[..n]);
        }
        self.comm.process_at_rank(owner).broadcast_into(&mut msg[..]);
        let end = msg.iter().position(|&c| c == 0).unwrap_or(msg.len());
        out.fail = Some(String::from_utf8_lossy(&msg[..end]).into_owned());
        out
    }

    /// Total mass, momentum and energy of all fluids (over all ranks).
    pub fn totals(&self) -> [f64; 5] {
        let vol = self.setup.dom.cell_volume();
        let mut acc = [Neumaier::default(); 5];
        for b in &self.blocks {
            let len = b.geom.len;
            for fl in &self.setup.fluids.list {
                b.for_interior(|_, _, _, c| {
                    acc[0].add(b.u[(fl.var0 + RHO) * len + c]);
                    for q in 0..3 {
                        acc[1 + q].add(b.u[(fl.var0 + MX + q) * len + c]);
                    }
                    if fl.nvar > EN {
                        acc[4].add(b.u[(fl.var0 + EN) * len + c]);
                    }
                });
            }
        }
        let mut local = acc.map(|a| a.sum() * vol);
        if let Some(ps) = &self.parts {
            // Particle masses are in density × cell-volume units already.
            let mut pm = [Neumaier::default(); 4];
            for p in &ps.blocks {
                for i in 0..p.len() {
                    pm[0].add(p.mass[i]);
                    for q in 0..3 {
                        pm[1 + q].add(p.mass[i] * p.v[q][i]);
                    }
                }
            }
            for q in 0..4 {
                local[q] += pm[q].sum();
            }
        }
        let mut global = [0.0; 5];
        self.comm
            .all_reduce_into(&local[..], &mut global[..], SystemOperation::sum());
        global
    }

    fn write_output(&mut self, path: &Path) -> Result<(), RunError> {
        let meta = OutputMeta {
            time: self.t,
            step: self.step,
            nranks: self.setup.dec.nranks as u64,
            problem: &self.setup.cfg.problem.name,
        };
        output::write_gdf(
            self.comm,
            path,
            &self.setup.dom,
            &self.setup.fluids,
            &self.blocks,
            self.parts.as_ref().map(|p| &p.blocks[..]),
            &meta,
            &mut self.out_bufs,
        )
    }

    /// Writes the next numbered output and updates the XDMF index.
    pub fn output(&mut self) -> Result<(), RunError> {
        let t0 = Instant::now();
        let r = self.output_inner();
        self.io_s += t0.elapsed().as_secs_f64();
        r
    }

    fn output_inner(&mut self) -> Result<(), RunError> {
        let n = self.outputs.len() as u64;
        let name = output::output_name(&self.base, n);
        let path = self.out_dir.join(&name);
        self.write_output(&path)?;
        self.outputs.push(xdmf::Entry {
            file: name,
            time: self.t,
        });
        let idx = self.out_dir.join(format!("{}.xdmf", self.base));
        let res = if self.rank == 0 {
            xdmf::write_index(
                &idx,
                &self.setup.dom,
                &output::field_names(&self.setup.fluids),
                &self.outputs,
            )
            .map_err(|e| format!("writing '{}': {e}{}", idx.display(), output::storage_note(&idx)))
        } else {
            Ok(())
        };
        output::rank0_result(self.comm, res).map_err(RunError::Other)
    }

    /// Writes the state that failed the health check beside the outputs.
    fn failure_dump(&mut self) -> Result<PathBuf, RunError> {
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

#[derive(Debug, Default, Clone, Copy)]
struct Neumaier {
    s: f64,
    c: f64,
}

impl Neumaier {
    fn add(&mut self, x: f64) {
        let t = self.s + x;
        if self.s.abs() >= x.abs() {
            self.c += (self.s - t) + x;
        } else {
            self.c += (x - t) + self.s;
        }
        self.s = t;
    }
    fn sum(&self) -> f64 {
        self.s + self.c
    }
}

/// Makes sure the output folder exists and is writable (rank 0 checks, all agree).
pub fn prepare_output_dir(comm: &SimpleCommunicator, dir: &Path) -> Result<(), RunError> {
    let mut msg = [0u8; 512];
    if comm.rank() == 0 {
        let r = (|| -> Result<(), String> {
            if dir.exists() && !dir.is_dir() {
                return Err(format!(
                    "output.dir '{}' exists and is not a folder; choose another output folder (-o DIR)",
                    dir.display()
                ));
            }
            // The folders this call creates, deepest first, so a failure leaves none behind.
            let created: Vec<&Path> = dir
                .ancestors()
                .take_while(|p| !p.as_os_str().is_empty() && !p.exists())
                .collect();
            let undo = || {
                for p in &created {
                    let _ = std::fs::remove_dir(p);
                }
            };
            std::fs::create_dir_all(dir).map_err(|e| {
                undo();
                format!(
                    "cannot create the output folder '{}': {e}; choose a writable folder (-o DIR)",
                    dir.display()
                )
            })?;
            let probe = dir.join(".piernik-mpi-write-test");
            std::fs::write(&probe, b"").map_err(|e| {
                undo();
                format!(
                    "the output folder '{}' is not writable: {e}; choose a writable folder (-o DIR)",
                    dir.display()
                )
            })?;
            let _ = std::fs::remove_file(&probe);
            Ok(())
        })();
        if let Err(e) = r {
            let b = e.as_bytes();
            let n = b.len().min(msg.len());
            msg[..n].copy_from_slice(&b[..n]);
        }
    }
    comm.process_at_rank(0).broadcast_into(&mut msg[..]);
    if msg[0] != 0 {
        let end = msg.iter().position(|&c| c == 0).unwrap_or(msg.len());
        return Err(RunError::Input(String::from_utf8_lossy(&msg[..end]).into_owned()));
    }
    Ok(())
}

/// Runs a scene to its end on `comm`, writing outputs and the summary into `out_dir`, which
/// [`prepare_output_dir`] must have made ready.
pub fn run(comm: &SimpleCommunicator, setup: Setup, out_dir: PathBuf, opts: &RunOptions) -> Result<Summary, RunError> {
    run_sim(Sim::new(comm, setup, out_dir), opts)
}

/// Runs `sim` from its state (the initial condition, or a checkpoint loaded with
/// [`Sim::load_checkpoint`]) to the end of the scene, or until a signal, the wall-clock
/// limit or a `stop` command ends it with a checkpoint.
pub fn run_sim(mut sim: Sim, opts: &RunOptions) -> Result<Summary, RunError> {
    let comm = sim.comm;
    let rank = comm.rank();
    let talk = rank == 0 && !opts.quiet;
    sim.fill_all_ghosts();
    let t_end = sim.setup.cfg.time.t_end;
    let max_steps = sim.setup.cfg.time.max_steps;
    let out_dt = sim.setup.cfg.output.dt;
    let out_every = sim.setup.cfg.output.every;
    let ck_dt = sim.setup.cfg.output.checkpoint_dt;
    let cfl = sim.setup.cfg.time.cfl;
    let cfl_max = sim.setup.cfg.time.cfl_max;
    let max_retries = sim.setup.cfg.time.max_retries;
    let ncells = sim.setup.dom.ncells();
    let restarted = sim.run.restarted;
    if !restarted {
        sim.run.total0 = sim.totals();
        sim.run.next_out_k = 1;
        sim.run.next_ck_k = 1;
    }
    let total0 = sim.run.total0;
    let control = crate::control::Control::new(
        opts.started.unwrap_or_else(Instant::now),
        sim.setup.cfg.time.wall_limit.map(|w| w.0),
        (rank == 0).then(|| sim.out_dir.join("msg")),
    );

    let start = Instant::now();
    let start_step = sim.step;
    if !restarted {
        sim.output()?;
    }
    let bar = if talk && std::io::stdout().is_terminal() {
        let pb = indicatif::ProgressBar::new(1000);
        pb.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} {percent:>3}% {msg}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Some(pb)
    } else {
        None
    };
    let mut last_print = Instant::now();
    let mut stop = "t_end".to_string();
    let mut stopped_early = false;
    let mut last_checkpoint: Option<PathBuf> = None;
    let mut snapshot = (max_retries > 0).then(Snapshot::default);
    // The state after a step is checked before anything uses it; `unchecked` says the state
    // is the result of a step not yet accepted, `tries` how often that step was redone.
    let mut unchecked = false;
    let mut tries = 0u32;
    let mut forced_dt: Option<f64> = None;
    let mut pending_output = false;
    // Wall seconds of the last step and of the last write (the margin of the wall limit).
    let mut step_wall = 0.0f64;
    let mut write_wall = sim.io_s;
    // Fault injection for the tests of the failure handling: PIERNIK_MPI_FAULT=panic:R:S
    // makes rank R panic before step S.
    let fault = output::fault_spec("panic");
    loop {
        if fault == Some((rank, sim.step)) {
            panic!("PIERNIK_MPI_FAULT: rank {rank} stops at step {} as asked", sim.step);
        }
        let a = sim.agree(control.local(2.0 * step_wall + 2.0 * write_wall));
        if unchecked || a.fail.is_some() {
            // The Courant number the step reached, measured on its end state.
            let courant = sim.run.dt_last * cfl / a.dt_fluid;
            let reason = match (&a.fail, unchecked && courant > cfl_max * (1.0 + 1e-12)) {
                (Some(msg), _) => Some((msg.clone(), 0.5 * sim.run.dt_last)),
                (None, true) => Some((
                    format!(
                        "step {} reached Courant number {courant:.4} > time.cfl_max = {cfl_max} (t = {:e})",
                        sim.step, sim.t
                    ),
                    0.9 * sim.run.dt_last * cfl / courant,
                )),
                (None, false) => None,
            };
            if let Some((msg, dt_new)) = reason {
                if let Some(snap) = snapshot.as_ref().filter(|_| unchecked && tries < max_retries) {
                    tries += 1;
                    snap.restore(&mut sim);
                    // What the failed step made due is due again only if the redone one is.
                    pending_output = false;
                    sim.run.retries += 1;
                    if rank == 0 {
                        log::warn!(
                            "{msg}; step redone with dt = {dt_new:.4e} (retry {tries} of time.max_retries = {max_retries})"
                        );
                    }
                    forced_dt = Some(dt_new);
                    unchecked = false;
                } else if a.fail.is_some() || max_retries > 0 {
                    if let Some(pb) = &bar {
                        pb.abandon();
                    }
                    let dump = sim.failure_dump();
                    let where_ = match dump {
                        Ok(p) => format!("; the failed state is in '{}'", p.display()),
                        Err(e) => format!("; writing the failed state also failed: {e}"),
                    };
                    let redone = if tries > 0 {
                        format!(" (after redoing the step {tries} times with smaller dt)")
                    } else {
                        String::new()
                    };
                    let msg = if a.fail.is_some() {
                        msg
                    } else {
                        format!("numerical failure: {msg}")
                    };
                    return Err(RunError::Numerical(format!("{msg}{redone}{where_}")));
                }
            }
        }
        if unchecked {
            // The step is accepted: what follows it.
            tries = 0;
            if pending_output && sim.t < t_end {
                let t0 = Instant::now();
                sim.output()?;
                write_wall = t0.elapsed().as_secs_f64();
                sim.run.last_output_step = sim.step;
            }
            pending_output = false;
            if let Some(c) = ck_dt {
                if sim.t >= sim.run.next_ck_k as f64 * c && sim.t < t_end {
                    // The cadence moves on first: the checkpoint holds the counters as the
                    // run continues from it.
                    sim.run.next_ck_k = (sim.t / c).floor() as u64 + 1;
                    let t0 = Instant::now();
                    last_checkpoint = Some(sim.write_checkpoint()?);
                    write_wall = t0.elapsed().as_secs_f64();
                }
            }
        }
        if forced_dt.is_none() {
            // Requests of the message file and signals (acted on accepted states only).
            if a.req.hdf > 0.0 && sim.run.last_output_step != sim.step {
                sim.output()?;
                sim.run.last_output_step = sim.step;
            }
            let stop_req = crate::control::StopReason::from_code(a.req.stop);
            if (a.req.dump > 0.0 || stop_req.is_some()) && sim.run.checkpoints_step != Some(sim.step) {
                let t0 = Instant::now();
                let p = sim.write_checkpoint()?;
                write_wall = t0.elapsed().as_secs_f64();
                if talk {
                    println!(
                        "checkpoint '{}' written at step {} (t = {:e})",
                        p.display(),
                        sim.step,
                        sim.t
                    );
                }
                last_checkpoint = Some(p);
            }
            if let Some(r) = stop_req {
                stop = r.name().to_string();
                stopped_early = true;
                break;
            }
            if sim.t >= t_end {
                break;
            }
            if sim.step >= max_steps {
                stop = "max_steps".into();
                if rank == 0 {
                    log::warn!(
                        "stopped by time.max_steps = {max_steps} at t = {:e} (t_end = {t_end})",
                        sim.t
                    );
                }
                break;
            }
        }
        // The step lands exactly on the next output time or on t_end.
        let mut target = t_end;
        if let Some(odt) = out_dt {
            target = target.min(sim.run.next_out_k as f64 * odt);
        }
        let mut dt = forced_dt.take().unwrap_or(a.dt);
        let mut land = false;
        if sim.t + dt >= target {
            dt = target - sim.t;
            land = true;
        }
        let t_step = Instant::now();
        match snapshot.as_mut() {
            Some(snap) => {
                snap.save(&mut sim);
                let keep = snap.logged.then_some(&mut snap.parts);
                sim.advance_keeping(dt, keep);
            }
            None => sim.advance(dt),
        }
        step_wall = t_step.elapsed().as_secs_f64();
        sim.run.dt_last = dt;
        sim.t = if land { target } else { sim.t + dt };
        sim.step += 1;
        unchecked = true;
        if let Some(odt) = out_dt {
            let k = sim.run.next_out_k;
            if land && sim.t == (k as f64 * odt).min(t_end) && k as f64 * odt <= t_end {
                pending_output = true;
                sim.run.next_out_k += 1;
            }
        }
        if let Some(e) = out_every {
            if sim.step.is_multiple_of(e) {
                pending_output = true;
            }
        }
        if talk {
            let el = start.elapsed().as_secs_f64();
            let rate = ncells as f64 * (sim.step - start_step) as f64 / el.max(1e-9);
            if let Some(pb) = &bar {
                pb.set_position(((sim.t / t_end) * 1000.0) as u64);
                pb.set_message(format!(
                    "step {} t={:.4e} dt={:.3e} {:.2} Mcell/s",
                    sim.step,
                    sim.t,
                    dt,
                    rate / 1e6
                ));
            } else if last_print.elapsed().as_secs_f64() > 2.0 {
                println!(
                    "step {:>8}  t = {:.6e}  dt = {:.3e}  {:.3} Mcell-updates/s",
                    sim.step,
                    sim.t,
                    dt,
                    rate / 1e6
                );
                last_print = Instant::now();
            }
        }
    }
    if let Some(pb) = &bar {
        pb.finish_and_clear();
    }
    if !stopped_early {
        if sim.run.last_output_step != sim.step {
            sim.output()?;
            sim.run.last_output_step = sim.step;
        }
        if ck_dt.is_some() && sim.run.checkpoints_step != Some(sim.step) {
            // The end state too, so that the run can be continued beyond t_end.
            last_checkpoint = Some(sim.write_checkpoint()?);
        }
    }
    let wall = start.elapsed().as_secs_f64();
    let steps_run = sim.step - start_step;
    let total1 = sim.totals();
    let dp =
        ((total1[1] - total0[1]).powi(2) + (total1[2] - total0[2]).powi(2) + (total1[3] - total0[3]).powi(2)).sqrt();
    let pcounts = {
        let local = sim
            .parts
            .as_ref()
            .map(|p| [p.pushes, p.count() as u64, p.lost, p.merges])
            .unwrap_or([0; 4]);
        let mut g = [0u64; 4];
        comm.all_reduce_into(&local[..], &mut g[..], SystemOperation::sum());
        g
    };
    let summary = Summary {
        problem: sim.setup.cfg.problem.name.clone(),
        ranks: sim.setup.dec.nranks,
        blocks: sim.setup.dec.blocks.len(),
        steps: sim.step,
        t: sim.t,
        wall_s: wall,
        cell_updates_per_s: if wall > 0.0 {
            ncells as f64 * steps_run as f64 / wall
        } else {
            0.0
        },
        particle_updates_per_s: if wall > 0.0 { pcounts[0] as f64 / wall } else { 0.0 },
        particles: pcounts[1],
        particles_lost: pcounts[2],
        max_div_b: sim.setup.fluids.mhd.map(|bv| {
            // |div B| dx over every cell, relative to the largest |B| of the domain.
            let dom = &sim.setup.dom;
            let (mut d, mut bm) = (0.0f64, 0.0f64);
            for b in &sim.blocks {
                let len = b.geom.len;
                let (x, y) =
                    crate::mhd::ct::max_divergence(&b.geom, dom.active, dom.dx, &b.u[bv * len..(bv + 3) * len]);
                d = d.max(x);
                bm = bm.max(y);
            }
            let mut g = [0.0f64; 2];
            comm.all_reduce_into(&[d, bm][..], &mut g[..], SystemOperation::max());
            if g[1] > 0.0 {
                g[0] / g[1]
            } else {
                0.0
            }
        }),
        sticking: sim.parts.as_ref().and_then(|p| {
            p.sticking.as_ref().map(|m| {
                let mut t = 0.0;
                comm.all_reduce_into(&p.stick_s, &mut t, SystemOperation::max());
                StickSummary {
                    mode: match m {
                        StickMode::Cell => "cell".into(),
                        StickMode::Radius(_) => "radius".into(),
                    },
                    radius: match m {
                        StickMode::Cell => None,
                        StickMode::Radius(st) => Some(st.r),
                    },
                    merges: pcounts[3],
                    rounds: p.stick_rounds,
                    time_s: t,
                }
            })
        }),
        mass_rel_change: if total0[0] != 0.0 {
            (total1[0] - total0[0]) / total0[0]
        } else {
            0.0
        },
        momentum_abs_change: dp,
        energy_rel_change: if total0[4] != 0.0 {
            (total1[4] - total0[4]) / total0[4]
        } else {
            0.0
        },
        stop,
        retries: sim.run.retries,
        checkpoint: last_checkpoint.map(|p| p.display().to_string()),
        restarted_at_step: restarted.then_some(start_step),
        outputs: sim.outputs.len() as u64,
        floors: floor_totals(comm, &sim),
        max_velocity: sim
            .setup
            .fluids
            .list
            .iter()
            .zip(&sim.vmax)
            .map(|(f, v)| (f.name.clone(), *v))
            .collect(),
        exchange_s: sim.exchange_s,
        io_s: sim.io_s,
        sweep_s: sim.sweep_s,
        cell_updates_per_s_steps: if wall > sim.io_s {
            ncells as f64 * steps_run as f64 / (wall - sim.io_s)
        } else {
            0.0
        },
    };
    if rank == 0 {
        let path = sim.out_dir.join("summary.json");
        let tmp = output::temp_path(&path);
        let text = serde_json::to_string_pretty(&summary).unwrap();
        std::fs::write(&tmp, text + "\n")
            .and_then(|_| std::fs::rename(&tmp, &path))
            .map_err(|e| {
                let _ = std::fs::remove_file(&tmp);
                RunError::Other(format!(
                    "writing '{}': {e}{}",
                    path.display(),
                    output::storage_note(&path)
                ))
            })?;
    }
    Ok(summary)
}

fn floor_totals(comm: &SimpleCommunicator, sim: &Sim) -> std::collections::BTreeMap<String, [u64; 2]> {
    let local: Vec<u64> = sim.floors.iter().flat_map(|f| [f.density, f.pressure]).collect();
    let mut global = vec![0u64; local.len()];
    comm.all_reduce_into(&local[..], &mut global[..], SystemOperation::sum());
    sim.setup
        .fluids
        .list
        .iter()
        .enumerate()
        .map(|(i, f)| (f.name.clone(), [global[2 * i], global[2 * i + 1]]))
        .collect()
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
    let lim = setup.cfg.scheme.limiter;
    for b in blocks.iter_mut() {
        for (fl, fc) in setup.fluids.list.iter().zip(floors.iter_mut()) {
            sweep_block(&setup.dom, b, fl, d, dt, lim, work, fc, None, part, poll, false);
        }
    }
}
