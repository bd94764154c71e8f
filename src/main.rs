//! `piernik-mpi [OPTIONS] <PROBLEM.toml>`: parse the command line, start MPI, load the scene,
//! run it, and map errors to exit codes (0 success, 2 bad input, 3 numerical failure, 1 other).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use mpi::traits::*;

use piernik_mpi::config::{read_tree, Config};
use piernik_mpi::driver::{run_sim, RunOptions, Sim};
use piernik_mpi::error::RunError;
use piernik_mpi::scene::Setup;

/// MPI-parallel Relaxing-TVD grid code for astrophysical gas and dust.
#[derive(Parser, Debug)]
#[command(version, about, long_about = None)]
struct Cli {
    /// The problem file.
    problem: PathBuf,
    /// Override one key of the problem file (repeatable); VALUE is a TOML value, e.g.
    /// --set domain.n=[256,256] --set time.t_end=0.1
    #[arg(short = 's', long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Output folder (overrides output.dir).
    #[arg(short = 'o', long = "output", value_name = "DIR")]
    output: Option<PathBuf>,
    /// Continue from a checkpoint file.
    #[arg(long, value_name = "FILE")]
    restart: Option<PathBuf>,
    /// Validate the problem, print the resolved set-up, run nothing.
    #[arg(long)]
    check: bool,
    /// Rank 0 prints only warnings, errors and the final summary.
    #[arg(short, long)]
    quiet: bool,
}

/// A process started without a launcher (`piernik-mpi problem.toml`) is an MPI singleton.
/// OpenMPI then starts a runtime daemon for it and probes every network transport, which
/// costs 0.2-0.4 s, more than a whole small run; a singleton needs neither (it spawns no
/// processes and talks only to itself). Unless the user set them, the singleton is
/// started isolated with the shared-memory and self transports: MPI_Init then takes ~30 ms.
/// Processes that mpirun, srun or another launcher started are left as they are.
fn singleton_defaults() {
    let launched = std::env::vars_os().any(|(k, _)| {
        let k = k.to_string_lossy();
        [
            "OMPI_COMM_WORLD_SIZE",
            "PMIX_RANK",
            "PMI_RANK",
            "PMI_SIZE",
            "OMPI_MCA_orte_hnp_uri",
        ]
        .contains(&k.as_ref())
    });
    if launched {
        return;
    }
    for (k, v) in [
        ("OMPI_MCA_ess_singleton_isolated", "1"),
        ("OMPI_MCA_pml", "ob1"),
        ("OMPI_MCA_btl", "self,vader"),
    ] {
        if std::env::var_os(k).is_none() {
            // SAFETY: called first in main, before MPI or any other thread exists.
            unsafe { std::env::set_var(k, v) };
        }
    }
}

fn main() -> ExitCode {
    let started = std::time::Instant::now();
    singleton_defaults();
    let Some(universe) = mpi::initialize() else {
        eprintln!("error: MPI could not be initialised");
        return ExitCode::from(1);
    };
    let world = universe.world();
    let mpi_ready = started.elapsed();
    // Dropped before `universe` (which finalises MPI), also on the early returns below.
    let agreement = piernik_mpi::output::init_write_agreement(&world);
    let rank = world.rank();
    if world.size() > 1 {
        // A rank that panics takes the whole job down at once (the others would wait for
        // it in their next collective call forever).
        let default_hook = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            default_hook(info);
            eprintln!("error: rank {rank} failed (internal error above); aborting all ranks");
            // SAFETY: MPI is initialised; MPI_Abort does not return.
            unsafe {
                mpi::ffi::MPI_Abort(mpi::ffi::RSMPI_COMM_WORLD, 1);
            }
        }));
    }
    let code = {
        let cli = match Cli::try_parse() {
            Ok(c) => c,
            Err(e) => {
                // Help and version go to stdout with exit 0; usage errors are bad input.
                let code = if e.use_stderr() { 2 } else { 0 };
                if rank == 0 {
                    let _ = e.print();
                }
                return ExitCode::from(code);
            }
        };
        let level = if cli.quiet || rank != 0 { "warn" } else { "info" };
        env_logger::Builder::from_env(env_logger::Env::default().default_filter_or(level))
            .format_timestamp(None)
            .format_target(false)
            .init();
        log::debug!(
            "start-up: MPI initialised after {:.1} ms",
            1e3 * mpi_ready.as_secs_f64()
        );
        match main_rank(&world, cli, started) {
            Ok(()) => 0u8,
            Err(e) => {
                if rank == 0 && !e.to_string().is_empty() {
                    eprintln!("error: {e}");
                }
                e.exit_code() as u8
            }
        }
    };
    drop(agreement);
    drop(world);
    drop(universe);
    ExitCode::from(code)
}

/// A debug-level line (`RUST_LOG=debug`) of the milliseconds since the process started.
fn log_startup(what: &str, started: std::time::Instant) {
    log::debug!("start-up: {what} after {:.1} ms", 1e3 * started.elapsed().as_secs_f64());
}

fn main_rank(world: &mpi::topology::SimpleCommunicator, cli: Cli, started: std::time::Instant) -> Result<(), RunError> {
    let rank = world.rank();
    let nranks = world.size() as usize;
    let setup = agreed(
        world,
        (|| {
            let mut tree = read_tree(&cli.problem, &cli.set)?;
            if let Some(dir) = &cli.output {
                piernik_mpi::config::apply_override(
                    &mut tree,
                    &format!("output.dir={}", toml::Value::String(dir.display().to_string())),
                )?;
            }
            let cfg = Config::from_tree(tree)?;
            let base_dir = cli.problem.parent().map(|p| p.to_path_buf()).unwrap_or_default();
            piernik_mpi::scene::memory::check_memory(&cfg, nranks, &base_dir)?;
            Setup::new(cfg, nranks, &base_dir)
        })(),
    )?;
    log_startup("problem read and set up", started);
    if cli.check {
        if rank == 0 {
            print!("{}", setup.describe());
            println!("check: the problem is valid ({} ranks)", nranks);
        }
        return Ok(());
    }
    let out_dir = setup.cfg.output.dir.clone();
    let quiet = cli.quiet;
    let (name, nblocks) = (setup.cfg.problem.name.clone(), setup.dec.blocks.len());
    // From here on subnormal numbers are flushed to zero (the checks above saw the problem
    // file's numbers as written).
    piernik_mpi::flush_subnormals();
    let mut sim = Sim::new(world, setup, out_dir.clone());
    if let Some(file) = &cli.restart {
        // Read and checked before anything is written: a bad file leaves no trace.
        sim.load_checkpoint(file)?;
    }
    log_startup("blocks allocated and initialised", started);
    piernik_mpi::driver::prepare_output_dir(world, &out_dir)?;
    if rank == 0 && !quiet {
        let from = match &cli.restart {
            Some(f) => format!(
                ", continuing from '{}' (step {}, t = {:e})",
                f.display(),
                sim.step,
                sim.t
            ),
            None => String::new(),
        };
        println!(
            "piernik-mpi {}: {} on {} rank(s), {} blocks, output in '{}'{from}",
            env!("CARGO_PKG_VERSION"),
            name,
            nranks,
            nblocks,
            out_dir.display()
        );
    }
    let summary = run_sim(
        sim,
        &RunOptions {
            quiet,
            started: Some(started),
        },
    )?;
    if let Some(ck) = summary.checkpoint.as_ref().filter(|_| summary.stopped_early()) {
        if rank == 0 {
            println!(
                "stopped by {} at step {} (t = {:e}) with checkpoint '{ck}'; continue with:\n  {}",
                summary.stop,
                summary.steps,
                summary.t,
                continue_command(nranks, ck)
            );
        }
        return Ok(());
    }
    if rank == 0 {
        println!(
            "done: {} steps to t = {:.6e} in {:.3} s, {:.3} Mcell-updates/s ({:.3} per rank); mass change {:.2e}; outputs in '{}'",
            summary.steps,
            summary.t,
            summary.wall_s,
            summary.cell_updates_per_s / 1e6,
            summary.cell_updates_per_s / 1e6 / nranks as f64,
            summary.mass_rel_change,
            out_dir.display()
        );
    }
    Ok(())
}

/// The command line that continues this run from checkpoint `ck`: the same arguments, with
/// `--restart ck` instead of any earlier `--restart`.
fn continue_command(nranks: usize, ck: &str) -> String {
    let mut args: Vec<String> = Vec::new();
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        if a == "--restart" {
            it.next();
        } else if !a.starts_with("--restart=") {
            args.push(a);
        }
    }
    let quote = |s: &str| {
        if s.chars().all(|c| c.is_ascii_alphanumeric() || "-_./=,:+".contains(c)) {
            s.to_string()
        } else {
            format!("'{}'", s.replace('\'', "'\\''"))
        }
    };
    let mut line = if nranks > 1 {
        format!("mpirun -n {nranks} piernik-mpi")
    } else {
        "piernik-mpi".to_string()
    };
    for a in args.iter().map(String::as_str).chain(["--restart", ck]) {
        line.push(' ');
        line.push_str(&quote(a));
    }
    line
}

/// `res` of every rank made one outcome: if it failed on some rank (a file another node
/// cannot read, a node with less memory), every rank fails, the lowest failing rank prints
/// its message, and the others return a silent error — no rank is left waiting for the
/// others in a collective call.
fn agreed<T>(world: &mpi::topology::SimpleCommunicator, res: Result<T, RunError>) -> Result<T, RunError> {
    use mpi::collective::SystemOperation;
    let (rank, n) = (world.rank(), world.size());
    let mine = if res.is_err() { rank } else { n };
    let mut first = n;
    world.all_reduce_into(&mine, &mut first, SystemOperation::min());
    let silent = |e: RunError| match e {
        RunError::Input(_) => RunError::Input(String::new()),
        RunError::Numerical(_) => RunError::Numerical(String::new()),
        RunError::Other(_) => RunError::Other(String::new()),
    };
    match res {
        Ok(v) if first == n => Ok(v),
        Err(e) if first == rank && rank != 0 => {
            eprintln!("error: {e}");
            Err(silent(e))
        }
        Err(e) if first == rank => Err(e),
        Err(e) => Err(silent(e)),
        Ok(_) => Err(RunError::Input(String::new())),
    }
}
