//! The totals a run conserves (mass, momentum, energy of all fluids and particles) and the
//! figures of a finished run written to `summary.json`.

use std::path::PathBuf;

use mpi::collective::SystemOperation;
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;

use super::particle_step::StickMode;
use super::Sim;
use crate::error::RunError;
use crate::fluid::{EN, MX, RHO};
use crate::output;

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
    /// Wall seconds from the start of the process's main function to the start of the time
    /// loop (MPI, reading and checking the problem, allocating and initialising the blocks,
    /// the output folder; before the initial output).
    pub startup_s: f64,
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
    /// Monte Carlo coagulation (absent when off).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coagulation: Option<CoagSummary>,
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
    /// The load of the ranks over this run's steps.
    pub load: LoadSummary,
    /// The load balance (absent when off: `balance.every = 0`, or one rank).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub balance: Option<BalanceSummary>,
}

/// What the load balance did over a run (since its start or restart).
#[derive(Debug, Clone, serde::Serialize)]
pub struct BalanceSummary {
    /// Steps between checks (`balance.every`).
    pub every: u64,
    /// `balance.tolerance`.
    pub tolerance: f64,
    /// Checks made.
    pub checks: u64,
    /// Checks that changed the placement.
    pub moves: u64,
    /// Blocks that changed owner, summed over the moves.
    pub blocks_moved: u64,
    /// The slowest rank's step work over the mean, over the first ten steps (as
    /// [`LoadSummary::imbalance_first`]).
    pub imbalance_first: f64,
    /// The same over the last ten steps.
    pub imbalance_last: f64,
    /// Wall seconds of the checks and moves (slowest rank).
    pub time_s: f64,
}

/// The work of the ranks: each rank's wall time in its steps less its time in ghost
/// exchanges and particle messages (where a rank waits for its neighbours), the slowest
/// rank's over the mean: 1 when the work is shared evenly.
#[derive(Debug, Clone, serde::Serialize)]
pub struct LoadSummary {
    /// Over the first ten steps of this run.
    pub imbalance_first: f64,
    /// Over the last ten steps.
    pub imbalance_last: f64,
    /// Over all its steps.
    pub imbalance_run: f64,
    /// The slowest rank's work over the run, in seconds.
    pub work_s_max: f64,
    /// The mean over the ranks.
    pub work_s_mean: f64,
    /// Seconds per cell update of all but the particle work, summed over the ranks (the
    /// load balance's α; `piernik-balance` replays an output with it).
    pub cell_s: f64,
    /// Seconds per particle step of the particle work without coagulation, summed over the
    /// ranks (β; 0 without particles).
    pub particle_s: f64,
}

/// The per-step work of this rank ([`LoadSummary`]): the first and the last ten steps and
/// the sum.
#[derive(Debug, Clone, Default)]
pub struct LoadStats {
    first: Vec<f64>,
    last: std::collections::VecDeque<f64>,
    total: f64,
}

impl LoadStats {
    /// Counts the work of one step.
    pub fn record(&mut self, work: f64) {
        if self.first.len() < 10 {
            self.first.push(work);
        }
        if self.last.len() == 10 {
            self.last.pop_front();
        }
        self.last.push_back(work);
        self.total += work;
    }

    /// The ranks' figures (collective).
    fn summary(&self, comm: &SimpleCommunicator, rates: (f64, f64)) -> LoadSummary {
        let local = [
            self.first.iter().sum::<f64>(),
            self.last.iter().sum::<f64>(),
            self.total,
        ];
        let (mut mx, mut sm) = ([0.0f64; 3], [0.0f64; 3]);
        comm.all_reduce_into(&local[..], &mut mx[..], SystemOperation::max());
        comm.all_reduce_into(&local[..], &mut sm[..], SystemOperation::sum());
        let n = comm.size() as f64;
        let ratio = |k: usize| if sm[k] > 0.0 { mx[k] / (sm[k] / n) } else { 1.0 };
        LoadSummary {
            imbalance_first: ratio(0),
            imbalance_last: ratio(1),
            imbalance_run: ratio(2),
            work_s_max: mx[2],
            work_s_mean: sm[2] / n,
            cell_s: rates.0,
            particle_s: rates.1,
        }
    }
}

impl Summary {
    /// Whether the run was stopped before its end by a signal, the wall limit or a `stop`
    /// command (with a checkpoint to continue from).
    pub fn stopped_early(&self) -> bool {
        !matches!(self.stop.as_str(), "t_end" | "max_steps")
    }
}

/// What the Monte Carlo coagulation did over a run (since its start or restart).
#[derive(Debug, Clone, serde::Serialize)]
pub struct CoagSummary {
    /// Collision events.
    pub events: u64,
    /// Events that fragmented or eroded a grain (physical kernel).
    pub fragmentations: u64,
    /// Wall seconds in the coagulation passes (slowest rank).
    pub time_s: f64,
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

impl Sim<'_> {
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

impl Sim<'_> {
    /// The figures of the run that ended after `wall` seconds of its time loop, which began
    /// at step `start_step` (collective: every rank returns the same).
    pub(super) fn summary(
        &self,
        wall: f64,
        start_step: u64,
        stop: String,
        last_checkpoint: Option<PathBuf>,
    ) -> Summary {
        let ncells = self.setup.dom.ncells();
        let (total0, restarted) = (self.run.total0, self.run.restarted);
        let steps_run = self.step - start_step;
        let total1 = self.totals();
        let dp = ((total1[1] - total0[1]).powi(2) + (total1[2] - total0[2]).powi(2) + (total1[3] - total0[3]).powi(2))
            .sqrt();
        let pcounts = {
            let local = self
                .parts
                .as_ref()
                .map(|p| {
                    [
                        p.pushes,
                        p.count() as u64,
                        p.lost,
                        p.merges,
                        p.coag_events,
                        p.coag_fragmentations,
                    ]
                })
                .unwrap_or([0; 6]);
            let mut g = [0u64; 6];
            self.comm
                .all_reduce_into(&local[..], &mut g[..], SystemOperation::sum());
            g
        };
        let mut summary = Summary {
            problem: self.setup.cfg.problem.name.clone(),
            ranks: self.setup.dec.nranks,
            blocks: self.setup.dec.blocks.len(),
            steps: self.step,
            t: self.t,
            wall_s: wall,
            startup_s: self.run.startup_s,
            cell_updates_per_s: if wall > 0.0 {
                ncells as f64 * steps_run as f64 / wall
            } else {
                0.0
            },
            particle_updates_per_s: if wall > 0.0 { pcounts[0] as f64 / wall } else { 0.0 },
            particles: pcounts[1],
            particles_lost: pcounts[2],
            max_div_b: self.setup.fluids.mhd.map(|bv| {
                // |div B| dx over every cell, relative to the largest |B| of the domain.
                let dom = &self.setup.dom;
                let (mut d, mut bm) = (0.0f64, 0.0f64);
                for b in &self.blocks {
                    let len = b.geom.len;
                    let (x, y) =
                        crate::mhd::ct::max_divergence(&b.geom, dom.active, dom.dx, &b.u[bv * len..(bv + 3) * len]);
                    d = d.max(x);
                    bm = bm.max(y);
                }
                let mut g = [0.0f64; 2];
                self.comm
                    .all_reduce_into(&[d, bm][..], &mut g[..], SystemOperation::max());
                if g[1] > 0.0 {
                    g[0] / g[1]
                } else {
                    0.0
                }
            }),
            sticking: self.parts.as_ref().and_then(|p| {
                p.sticking.as_ref().map(|m| {
                    let mut t = 0.0;
                    self.comm.all_reduce_into(&p.stick_s, &mut t, SystemOperation::max());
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
            coagulation: self.parts.as_ref().filter(|p| p.coag.is_some()).map(|p| {
                let mut t = 0.0;
                self.comm.all_reduce_into(&p.coag_s, &mut t, SystemOperation::max());
                CoagSummary {
                    events: pcounts[4],
                    fragmentations: pcounts[5],
                    time_s: t,
                }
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
            retries: self.run.retries,
            checkpoint: last_checkpoint.map(|p| p.display().to_string()),
            restarted_at_step: restarted.then_some(start_step),
            outputs: self.outputs.len() as u64,
            floors: floor_totals(self.comm, self),
            max_velocity: self
                .setup
                .fluids
                .list
                .iter()
                .zip(&self.vmax)
                .map(|(f, v)| (f.name.clone(), *v))
                .collect(),
            exchange_s: self.exchange_s,
            io_s: self.io_s,
            sweep_s: self.sweep_s,
            cell_updates_per_s_steps: if wall > self.io_s {
                ncells as f64 * steps_run as f64 / (wall - self.io_s)
            } else {
                0.0
            },
            load: self.load.summary(self.comm, self.bal.run_rates(self.comm)),
            balance: None,
        };
        if self.bal.every > 0 && self.setup.dec.nranks > 1 {
            let mut t = 0.0;
            self.comm
                .all_reduce_into(&self.bal.time_s, &mut t, SystemOperation::max());
            summary.balance = Some(BalanceSummary {
                every: self.bal.every,
                tolerance: self.bal.tolerance,
                checks: self.bal.checks,
                moves: self.bal.moves,
                blocks_moved: self.bal.blocks_moved,
                imbalance_first: summary.load.imbalance_first,
                imbalance_last: summary.load.imbalance_last,
                time_s: t,
            });
        }
        summary
    }

    /// Writes `summary` as `summary.json` into the output folder (rank 0; atomically).
    pub(super) fn write_summary(&self, summary: &Summary) -> Result<(), RunError> {
        if self.rank == 0 {
            let path = self.out_dir.join("summary.json");
            let tmp = output::temp_path(&path);
            let text = serde_json::to_string_pretty(summary).unwrap();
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
        Ok(())
    }
}

pub(super) fn floor_totals(comm: &SimpleCommunicator, sim: &Sim) -> std::collections::BTreeMap<String, [u64; 2]> {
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
