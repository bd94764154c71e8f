//! The run loop: from the initial condition or a checkpoint to the end of the scene —
//! each step agreed, checked and accepted or redone, outputs and checkpoints at their
//! cadence, the stops (t_end, max_steps, signals, wall limit, the message file), the
//! progress line, and the summary at the end.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use mpi::topology::SimpleCommunicator;
use mpi::traits::*;

use super::agree::{Control, StopReason};
use super::health::Snapshot;
use super::summary::Summary;
use super::{RunOptions, Sim};
use crate::error::RunError;
use crate::output::{self, xdmf, OutputMeta};
use crate::scene::Setup;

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
    // Shear-periodic faces: the images at the shift of the state's time.
    let offset = sim.shear_offset(sim.t);
    sim.exch.set_shear_offset(offset);
    sim.fill_all_ghosts();
    let t_end = sim.setup.cfg.time.t_end;
    let max_steps = sim.setup.cfg.time.max_steps;
    let out_dt = sim.setup.cfg.output.dt;
    let out_every = sim.setup.cfg.output.every;
    let ck_dt = sim.setup.cfg.output.checkpoint_dt;
    let cfl = sim.setup.cfg.time.cfl;
    // The stability limit of the scheme caps time.cfl_max (its default, 1, is the split
    // sweeps').
    let cfl_max = sim.setup.cfg.time.cfl_max.min(sim.setup.cfg.courant_limit());
    let max_retries = sim.setup.cfg.time.max_retries;
    let ncells = sim.setup.dom.ncells();
    let restarted = sim.run.restarted;
    if !restarted {
        sim.run.total0 = sim.totals();
        sim.run.next_out_k = 1;
        sim.run.next_ck_k = 1;
    }
    let control = Control::new(
        opts.started.unwrap_or_else(Instant::now),
        sim.setup.cfg.time.wall_limit.map(|w| w.0),
        (rank == 0).then(|| sim.out_dir.join("msg")),
    );

    let start = Instant::now();
    sim.run.startup_s = opts.started.map_or(0.0, |t| start.duration_since(t).as_secs_f64());
    log::debug!("start-up: the time loop begins after {:.1} ms", 1e3 * sim.run.startup_s);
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
                        // A step that went past cfl_max is the time-step control doing its
                        // work (the first step of a state at rest estimates dt from the sound
                        // speed alone): information. A step redone for an unphysical state
                        // is a warning.
                        let level = if a.fail.is_some() {
                            log::Level::Warn
                        } else {
                            log::Level::Info
                        };
                        log::log!(
                            level,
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
            // The step is accepted: what follows it. First the blocks where the work is.
            tries = 0;
            sim.balance_check();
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
            let stop_req = StopReason::from_code(a.req.stop);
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
        let ex0 = sim.exchange_s;
        match snapshot.as_mut() {
            Some(snap) => {
                snap.save(&mut sim);
                let keep = snap.logged.then_some(&mut snap.parts);
                sim.advance_keeping(dt, keep);
            }
            None => sim.advance(dt),
        }
        step_wall = t_step.elapsed().as_secs_f64();
        let work = step_wall - (sim.exchange_s - ex0);
        sim.load.record(work);
        let cells = sim.blocks.iter().map(|b| b.geom.n.iter().product::<usize>()).sum();
        let particles = sim.parts.as_ref().map_or(0, |p| p.count());
        sim.bal.record(work, cells, particles);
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
            // With the load balance on: the slowest rank's work over the mean at the last
            // check, and the placements changed so far.
            let load = if sim.bal.checks > 0 {
                format!("  load {:.2} ({} moves)", sim.bal.last_imbalance, sim.bal.moves)
            } else {
                String::new()
            };
            if let Some(pb) = &bar {
                pb.set_position(((sim.t / t_end) * 1000.0) as u64);
                pb.set_message(format!(
                    "step {} t={:.4e} dt={:.3e} {:.2} Mcell/s{load}",
                    sim.step,
                    sim.t,
                    dt,
                    rate / 1e6
                ));
            } else if last_print.elapsed().as_secs_f64() > 2.0 {
                println!(
                    "step {:>8}  t = {:.6e}  dt = {:.3e}  {:.3} Mcell-updates/s{load}",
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
    let summary = sim.summary(wall, start_step, stop, last_checkpoint);
    sim.write_summary(&summary)?;
    Ok(summary)
}

impl Sim<'_> {
    /// Writes an output of the current state to `path`; returns its particle count (None:
    /// the scene has no particles).
    pub(super) fn write_output(&mut self, path: &Path) -> Result<Option<u64>, RunError> {
        let meta = OutputMeta {
            time: self.t,
            step: self.step,
            nranks: self.setup.dec.nranks as u64,
            problem: &self.setup.cfg.problem.name,
            grain_size: self
                .parts
                .as_ref()
                .map_or(crate::particles::GrainSize::Unknown, |p| p.par.grain_size()),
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
        let particles = self.write_output(&path)?;
        self.outputs.push(xdmf::Entry {
            file: name,
            time: self.t,
            particles,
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
}
