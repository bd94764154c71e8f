//! `piernik-balance <OUTPUT.h5>`: the load balance and parallel efficiency a recorded state
//! would have on many ranks. The particles of the output are counted per block for each block
//! size (the box tiled to reach the rank counts), each block costs its cells and particles at
//! the rates of the run's `summary.json` (or given), the blocks are placed along the Hilbert
//! curve as a run places them, and each rank's step is its work plus its ghost exchange
//! (latency and bandwidth as in docs/performance.md). Never initialises MPI.
//! Exit codes: 0 success, 2 bad input, 1 anything else.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;

use piernik_mpi::plot::data::Output;
use piernik_mpi::plot::replay::{block_counts, predict, CostModel, NetModel};
use piernik_mpi::plot::PlotError;

/// Predicted load imbalance and parallel efficiency of a recorded state on many ranks.
#[derive(Parser, Debug)]
#[command(version, about, long_about = None)]
struct Cli {
    /// An output with particles (DIR/NAME_NNNN.h5).
    file: PathBuf,
    /// The run's summary.json: the rates it measured (`load.cell_s`, `load.particle_s`), or
    /// from a one-rank run's sweep time and the rest of its step time (default: the
    /// summary.json beside the output).
    #[arg(long)]
    summary: Option<PathBuf>,
    /// Seconds per cell and step (instead of the summary's).
    #[arg(long)]
    cell_s: Option<f64>,
    /// Seconds per particle and step (instead of the summary's).
    #[arg(long)]
    particle_s: Option<f64>,
    /// Copies of the box along each active dimension.
    #[arg(long, default_value_t = 1)]
    tile: usize,
    /// Cells of the predicted run per cell of the output along each active dimension (the
    /// same state at a higher resolution, as many particles per cell): blocks of the output's
    /// `--block` cells stand for blocks of `--block` × `--scale` cells.
    #[arg(long, default_value_t = 1)]
    scale: usize,
    /// Block sizes (cells of the output per active dimension), comma separated.
    #[arg(long, value_delimiter = ',', default_values_t = vec![8, 16, 32, 64])]
    block: Vec<usize>,
    /// Rank counts, comma separated.
    #[arg(long, value_delimiter = ',', default_values_t = vec![16, 64, 256, 1024, 4096])]
    ranks: Vec<usize>,
    /// Latency per message, seconds.
    #[arg(long, default_value_t = 2e-6)]
    latency: f64,
    /// Bandwidth of packing, transfer and unpacking, bytes per second.
    #[arg(long, default_value_t = 4e9)]
    bandwidth: f64,
    /// Variables in the ghost slabs (4: an isothermal gas).
    #[arg(long, default_value_t = 4)]
    vars: usize,
    /// Ghost exchanges per step (3 sweeps, 2 fills before the kicks, 2 dust deposits).
    #[arg(long, default_value_t = 7)]
    exchanges: usize,
}

fn run(cli: &Cli) -> Result<String, PlotError> {
    let o = Output::open(&cli.file)?;
    let p = o.particles()?;
    let active: [bool; 3] = std::array::from_fn(|d| o.dims[d] > 1);
    let cells: usize = o.dims.iter().product();
    let (cell_s, particle_s) = match (cli.cell_s, cli.particle_s) {
        (Some(c), Some(q)) => (c, q),
        _ => 'rates: {
            let path = cli.summary.clone().unwrap_or_else(|| {
                cli.file
                    .parent()
                    .unwrap_or(std::path::Path::new("."))
                    .join("summary.json")
            });
            let text = std::fs::read_to_string(&path).map_err(|e| {
                PlotError::Input(format!(
                    "{}: {e} (give --summary or --cell-s and --particle-s)",
                    path.display()
                ))
            })?;
            let s: serde_json::Value =
                serde_json::from_str(&text).map_err(|e| PlotError::Input(format!("{}: {e}", path.display())))?;
            let num = |k: &str| {
                s[k].as_f64()
                    .ok_or_else(|| PlotError::Input(format!("{}: no {k}", path.display())))
            };
            // The rates the run measured itself (summed over its ranks), when it wrote them.
            let load = &s["load"];
            if let (Some(c), Some(q)) = (load["cell_s"].as_f64(), load["particle_s"].as_f64()) {
                if c > 0.0 && q > 0.0 {
                    break 'rates (cli.cell_s.unwrap_or(c), cli.particle_s.unwrap_or(q));
                }
            }
            let steps = num("steps")?;
            let np = num("particles")?;
            let sweep: f64 = s["sweep_s"]
                .as_array()
                .map(|a| a.iter().filter_map(|x| x.as_f64()).sum())
                .unwrap_or(0.0);
            let rest = num("wall_s")? - num("startup_s")? - num("io_s")? - sweep - num("exchange_s")?;
            if num("ranks")? != 1.0 || steps <= 0.0 || np <= 0.0 {
                return Err(PlotError::Input(format!(
                    "{}: need a one-rank run with steps and particles for the rates (or give --cell-s and --particle-s)",
                    path.display()
                )));
            }
            (
                cli.cell_s.unwrap_or(sweep / (cells as f64 * steps)),
                cli.particle_s.unwrap_or(rest / (np * steps)),
            )
        }
    };
    let cost = CostModel { cell_s, particle_s };
    let net = NetModel {
        latency_s: cli.latency,
        bandwidth: cli.bandwidth,
        vars: cli.vars,
        ghosts: piernik_mpi::mesh::NG,
        exchanges: cli.exchanges,
        particle_bytes: 8.0 * piernik_mpi::particles::RECORD as f64,
    };
    let mut out = format!(
        "{}: {} particles on {:?} cells, tiled {}x, scaled {}x; {:.1} ns per cell, {:.1} ns per particle and step; latency {:.1e} s, bandwidth {:.1e} B/s\n",
        o.path.display(),
        p.len(),
        o.dims,
        cli.tile,
        cli.scale,
        1e9 * cell_s,
        1e9 * particle_s,
        cli.latency,
        cli.bandwidth
    );
    out += &format!(
        "{:>6} {:>16} {:>7} {:>7} {:>10} {:>10} {:>10} {:>10} {:>10}\n",
        "block", "blocks", "ranks", "b/rank", "imbalance", "(static)", "eff", "(static)", "step_ms"
    );
    for &bs in &cli.block {
        let Some((nb, counts)) = block_counts(o.dims, o.lo, o.hi, active, &p.x, cli.tile, bs) else {
            out += &format!("{bs:>6} does not divide the tiled grid\n");
            continue;
        };
        let nblocks = counts.len();
        for &r in cli.ranks.iter().filter(|&&r| r <= nblocks) {
            let q = predict(active, nb, bs, &counts, r, cli.scale as f64, &cost, &net);
            out += &format!(
                "{:>6} {:>16} {:>7} {:>7} {:>10.3} {:>10.3} {:>9.1}% {:>9.1}% {:>10.3}\n",
                bs * cli.scale,
                format!("{:?}", [nb[0], nb[1], nb[2]]),
                r,
                nblocks / r,
                q.imbalance,
                q.imbalance_static,
                100.0 * q.efficiency,
                100.0 * q.efficiency_static,
                1e3 * q.step_s
            );
        }
    }
    Ok(out)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(&cli) {
        Ok(s) => {
            print!("{s}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("piernik-balance: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
