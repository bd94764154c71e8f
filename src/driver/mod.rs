//! The time loop of a run on this rank's blocks, one file per concern:
//!
//! - [`run`](mod@run): the loop itself — outputs, checkpoints, stops and the summary;
//! - [`step`]: the operator order of one step (fluid sweeps, field steps, particles) and the
//!   ghost exchanges each needs;
//! - [`particle_step`]: the particles' part of a step — kicks, drift, migration, halos,
//!   back-reaction deposits, hit-and-stick collisions;
//! - [`health`]: the scan of a step's end state (CFL step, unphysical cells) and the copy
//!   of the state that lets a failed step be redone;
//! - [`agree`]: what the ranks agree on after each step (dt, failures, signals, the message
//!   file, the wall limit);
//! - [`summary`]: conservation totals and the figures of `summary.json`;
//! - [`checkpoint`]: restart files;
//! - [`rebalance`]: the blocks moved between ranks to follow the work.
//!
//! The driver is the one layer that holds everything together: it calls the kernels
//! (sweeps, field steps, particle pushes), the exchange and the output, and owns no physics
//! of its own beyond the order of the operators.

pub mod agree;
pub mod checkpoint;
pub mod health;
mod hydrostatic;
pub mod particle_step;
pub mod rebalance;
pub mod run;
pub mod step;
pub mod summary;

use std::path::PathBuf;
use std::time::Instant;

use mpi::topology::SimpleCommunicator;
use mpi::traits::*;

use crate::exchange::GhostExchange;
use crate::fluid::Block;
use crate::output::xdmf;
use crate::scene::Setup;
use crate::sweep::{FloorCount, SweepWork};

pub use checkpoint::FORMAT as CHECKPOINT_FORMAT;
pub use particle_step::PartSim;
pub use run::{prepare_output_dir, run, run_sim};
pub use summary::{StickSummary, Summary};

/// Options of a run that do not belong to the scene.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Rank 0 prints only warnings, errors and the final summary.
    pub quiet: bool,
    /// When the process started (the wall-clock limit counts from there; None: when the
    /// run starts).
    pub started: Option<Instant>,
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
    /// Scratch of the unsplit step of the ionized fluid (HLLD).
    unsplit_work: crate::mhd::unsplit::UnsplitWork,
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
    /// Scratch column of the shear advection.
    shear_col: Vec<f64>,
    /// The reference columns of the hydrostatic balance (empty without vertical gravity).
    hydro: Vec<hydrostatic::Column>,
    /// This rank's work per step over this run (not kept in checkpoints).
    pub(super) load: summary::LoadStats,
    /// Per local block: the fluxes of the last x sweep through its x faces, then their
    /// remap from the opposite shear-periodic face in the ghosts beside them.
    shear_flux: Vec<Vec<f64>>,
    /// The load balance: the work measured between checks, the moves made.
    pub bal: rebalance::Balancer,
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
    /// Seconds from the process's start to the time loop's (not kept in checkpoints).
    pub startup_s: f64,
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
        let hydro = hydrostatic::columns(&setup);
        let bal = rebalance::Balancer::new(&setup.cfg);
        Sim {
            comm,
            rank,
            setup,
            blocks,
            exch,
            bcen: Vec::new(),
            ct_work: Default::default(),
            unsplit_work: Default::default(),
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
            shear_col: Vec::new(),
            shear_flux: Vec::new(),
            load: Default::default(),
            bal,
            hydro,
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
}
