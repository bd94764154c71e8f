//! `piernik-mpi [OPTIONS] <PROBLEM.toml>`: parse the command line, start MPI, load the scene,
//! run it, and map errors to exit codes (0 success, 2 bad input, 3 numerical failure, 1 other).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use mpi::traits::*;

use piernik_mpi::config::{read_tree, Config};
use piernik_mpi::driver::{run, RunOptions, Setup};
use piernik_mpi::error::RunError;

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

fn main() -> ExitCode {
    let Some(universe) = mpi::initialize() else {
        eprintln!("error: MPI could not be initialised");
        return ExitCode::from(1);
    };
    let world = universe.world();
    let rank = world.rank();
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
        match main_rank(&world, cli) {
            Ok(()) => 0u8,
            Err(e) => {
                if rank == 0 {
                    eprintln!("error: {e}");
                }
                e.exit_code() as u8
            }
        }
    };
    drop(world);
    drop(universe);
    ExitCode::from(code)
}

fn main_rank(world: &mpi::topology::SimpleCommunicator, cli: Cli) -> Result<(), RunError> {
    let rank = world.rank();
    let nranks = world.size() as usize;
    let mut tree = read_tree(&cli.problem, &cli.set)?;
    if let Some(dir) = &cli.output {
        piernik_mpi::config::apply_override(
            &mut tree,
            &format!("output.dir={}", toml::Value::String(dir.display().to_string())),
        )?;
    }
    if let Some(file) = &cli.restart {
        return Err(RunError::Input(format!(
            "--restart {}: restart files are not available in this version of piernik-mpi; start the run from the problem file (without --restart)",
            file.display()
        )));
    }
    let cfg = Config::from_tree(tree)?;
    let base_dir = cli.problem.parent().map(|p| p.to_path_buf()).unwrap_or_default();
    piernik_mpi::config::limits::check_memory(&cfg, nranks, &base_dir)?;
    let setup = Setup::new(cfg, nranks, &base_dir)?;
    if cli.check {
        if rank == 0 {
            print!("{}", setup.describe());
            println!("check: the problem is valid ({} ranks)", nranks);
        }
        return Ok(());
    }
    let out_dir = setup.cfg.output.dir.clone();
    piernik_mpi::driver::prepare_output_dir(world, &out_dir)?;
    let quiet = cli.quiet;
    if rank == 0 && !quiet {
        println!(
            "piernik-mpi {}: {} on {} rank(s), {} blocks, output in '{}'",
            env!("CARGO_PKG_VERSION"),
            setup.cfg.problem.name,
            nranks,
            setup.dec.blocks.len(),
            out_dir.display()
        );
    }
    let summary = run(world, setup, out_dir.clone(), &RunOptions { quiet })?;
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
