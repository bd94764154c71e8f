//! `piernik-plot <COMMAND>`: PNG figures of piernik-mpi outputs, after the figures of the
//! Piernik particle-module paper. Never initialises MPI (files are read serially).
//! Exit codes: 0 success, 2 bad input (command line, missing file, field or dataset, wrong
//! dimensionality), 1 anything else (no font, drawing or writing the figure).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand, ValueEnum};

use piernik_mpi::plot::data::{fmt_num, Output};
use piernik_mpi::plot::figures::{self, AggregateFile, ColourMap};
use piernik_mpi::plot::stats::{aggregate_stats, bin_label, AggregateStats, FRACTAL_MIN_MONOMERS};
use piernik_mpi::plot::{font, PlotError};

/// PNG figures of piernik-mpi outputs (DIR/NAME_NNNN.h5).
#[derive(Parser, Debug)]
#[command(version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

/// Options every figure has.
#[derive(Args, Debug)]
struct Common {
    /// The PNG file to write.
    #[arg(short = 'o', long = "output", value_name = "PNG")]
    output: PathBuf,
    /// Figure size in pixels.
    #[arg(long, value_name = "WxH", default_value = "800x600", value_parser = parse_size)]
    size: (u32, u32),
    /// TrueType font for the text (default: $PIERNIK_PLOT_FONT, then DejaVu Sans and other
    /// standard places).
    #[arg(long, value_name = "TTF")]
    font: Option<PathBuf>,
}

#[derive(Subcommand, Debug)]
enum Cmd {
    /// Velocity against position of 1D outputs (paper Fig. 1): the grid field as a line, the
    /// particles' velocity as dots, one colour per file.
    Velocity {
        /// 1D outputs (fluid and/or particle runs).
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Grid field to draw; particles draw the matching component (vx for ..._x).
        #[arg(long, default_value = "dust_velocity_x")]
        field: String,
        #[command(flatten)]
        common: Common,
    },
    /// Profile evolution of a 1D fluid run (paper Fig. 2): one line per file (time).
    Profiles {
        /// 1D outputs.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Grid field to draw.
        #[arg(long, default_value = "dust_density")]
        field: String,
        /// Logarithmic y axis.
        #[arg(long)]
        log: bool,
        #[command(flatten)]
        common: Common,
    },
    /// A 2D fluid map beside the particle positions of a particle run (paper Fig. 3).
    Map {
        /// 2D output with the grid field.
        fluid_file: PathBuf,
        /// 2D output with particles.
        particle_file: PathBuf,
        /// Grid field of the map.
        #[arg(long, default_value = "dust_density")]
        field: String,
        /// Map log10 of the field.
        #[arg(long)]
        log: bool,
        /// Colour map (grey: lighter is denser, as in the paper).
        #[arg(long, value_enum, default_value_t = Cmap::Grey)]
        cmap: Cmap,
        #[command(flatten)]
        common: Common,
    },
    /// Particle positions with aggregates marked (paper Fig. 4): x–y of a 2D output, x
    /// against vx of a 1D one; dot area and colour grow with the monomer count.
    Particles {
        /// 1D or 2D output with particles.
        file: PathBuf,
        #[command(flatten)]
        common: Common,
    },
    /// Aggregate statistics of a time series of particle outputs: a table per file, the mass
    /// distribution and the fractal dimension D (N ∝ Rg^D).
    Aggregates {
        /// Outputs with particles, in time order.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Also draw the figure to this PNG.
        #[arg(short = 'o', long = "output", value_name = "PNG")]
        output: Option<PathBuf>,
        /// Also write the table as CSV.
        #[arg(long, value_name = "CSV")]
        csv: Option<PathBuf>,
        /// Figure size in pixels.
        #[arg(long, value_name = "WxH", default_value = "800x600", value_parser = parse_size)]
        size: (u32, u32),
        /// TrueType font for the text.
        #[arg(long, value_name = "TTF")]
        font: Option<PathBuf>,
    },
    /// Speed against error (the table of piernik-study): L1 error against main-loop time,
    /// log-log, one line per limiter and CFL number; one figure per case, written as
    /// `<PREFIX><case>.png`
    Speed {
        /// The CSV table of piernik-study.
        table: PathBuf,
        /// Path prefix of the figures (e.g. `report/speed_error_`).
        #[arg(short = 'o', long = "output", value_name = "PREFIX")]
        output: PathBuf,
        /// Figure size in pixels.
        #[arg(long, value_name = "WxH", default_value = "900x650", value_parser = parse_size)]
        size: (u32, u32),
        /// TrueType font for the text.
        #[arg(long, value_name = "TTF")]
        font: Option<PathBuf>,
        /// Other codes' ladders, each drawn with the case it names (tables of
        /// `ci/peer-athena-sod` or `ci/peer-athena-blast`, e.g. docs/peers/athena_sod.csv).
        #[arg(long, value_name = "CSV")]
        peer: Vec<PathBuf>,
        /// Draw against the whole process's wall time (start-up included) in place of the
        /// main-loop time.
        #[arg(long)]
        whole: bool,
    },
}

#[derive(ValueEnum, Clone, Copy, Debug)]
enum Cmap {
    Grey,
    Viridis,
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("'{s}' is not WIDTHxHEIGHT (e.g. 800x600)"))?;
    let p = |v: &str| {
        v.trim()
            .parse::<u32>()
            .map_err(|_| format!("'{s}' is not WIDTHxHEIGHT (e.g. 800x600)"))
    };
    let (w, h) = (p(w)?, p(h)?);
    if !(200..=10000).contains(&w) || !(150..=10000).contains(&h) {
        return Err(format!("size {w}x{h} out of range (200..10000 x 150..10000)"));
    }
    Ok((w, h))
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    match run(cli.cmd) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

fn open_all(files: &[PathBuf]) -> Result<Vec<Output>, PlotError> {
    files.iter().map(|f| Output::open(f)).collect()
}

fn wrote(path: &Path) {
    println!("wrote {}", path.display());
}

fn run(cmd: Cmd) -> Result<(), PlotError> {
    match cmd {
        Cmd::Velocity { files, field, common } => {
            let outs = open_all(&files)?;
            font::load_font(common.font.as_deref())?;
            figures::velocity(&outs, &field, &common.output, common.size)?;
            wrote(&common.output);
        }
        Cmd::Profiles {
            files,
            field,
            log,
            common,
        } => {
            let outs = open_all(&files)?;
            font::load_font(common.font.as_deref())?;
            figures::profiles(&outs, &field, log, &common.output, common.size)?;
            wrote(&common.output);
        }
        Cmd::Map {
            fluid_file,
            particle_file,
            field,
            log,
            cmap,
            common,
        } => {
            let fluid = Output::open(&fluid_file)?;
            let parts = Output::open(&particle_file)?;
            let cmap = match cmap {
                Cmap::Grey => ColourMap::Grey,
                Cmap::Viridis => ColourMap::Viridis,
            };
            font::load_font(common.font.as_deref())?;
            figures::map(&fluid, &parts, &field, log, cmap, &common.output, common.size)?;
            wrote(&common.output);
        }
        Cmd::Particles { file, common } => {
            let o = Output::open(&file)?;
            font::load_font(common.font.as_deref())?;
            figures::particles(&o, &common.output, common.size)?;
            wrote(&common.output);
        }
        Cmd::Speed {
            table,
            output,
            size,
            font: font_path,
            peer,
            whole,
        } => {
            let rows = figures::read_speed_csv(&table)?;
            let peers = peer
                .iter()
                .map(|p| figures::read_peer_csv(p))
                .collect::<Result<Vec<_>, _>>()?;
            let mut cases: Vec<String> = vec![];
            for r in &rows {
                if !cases.contains(&r.case) {
                    cases.push(r.case.clone());
                }
            }
            font::load_font(font_path.as_deref())?;
            for case in &cases {
                let path = PathBuf::from(format!("{}{case}.png", output.display()));
                if whole && !rows.iter().any(|r| r.case == *case && r.wall_s.is_some()) {
                    println!("{case}: no whole-process times in the table, no figure");
                    continue;
                }
                let peer = peers.iter().find(|p| p.case == *case);
                figures::speed(&rows, case, peer, whole, &path, size)?;
                wrote(&path);
            }
        }
        Cmd::Aggregates {
            files,
            output,
            csv,
            size,
            font: font_path,
        } => {
            let outs = open_all(&files)?;
            let parts = outs.iter().map(|o| o.particles()).collect::<Result<Vec<_>, _>>()?;
            let stats: Vec<AggregateStats> = outs
                .iter()
                .zip(&parts)
                .map(|(o, p)| aggregate_stats(o.time, &p.monomers, p.gyration_radius.as_deref()))
                .collect();
            let nbins = stats.iter().map(|s| s.bins.len()).max().unwrap_or(0);
            print!("{}", table(&outs, &stats, nbins));
            if let Some(path) = &csv {
                std::fs::write(path, csv_table(&outs, &stats, nbins))
                    .map_err(|e| PlotError::Other(format!("{}: cannot write: {e}", path.display())))?;
                wrote(path);
            }
            if let Some(path) = &output {
                font::load_font(font_path.as_deref())?;
                let files: Vec<AggregateFile> = outs
                    .iter()
                    .zip(&stats)
                    .zip(&parts)
                    .map(|((output, stats), particles)| AggregateFile {
                        output,
                        stats,
                        particles,
                    })
                    .collect();
                figures::aggregates(&files, path, size)?;
                wrote(path);
            }
        }
    }
    Ok(())
}

/// "D (n)" or why there is none.
fn fractal_text(s: &AggregateStats) -> String {
    match s.fractal {
        None => "- (no gyration_radius in file)".into(),
        Some(None) => format!(
            "- ({} aggregates of >= {FRACTAL_MIN_MONOMERS} monomers: too few)",
            s.fractal_candidates
        ),
        Some(Some(f)) => format!("{:.4} ({} aggregates)", f.slope, f.n),
    }
}

fn mean_text(s: &AggregateStats) -> String {
    if s.mean_monomers.is_nan() {
        "-".into()
    } else {
        format!("{:.3}", s.mean_monomers)
    }
}

/// The table printed by `aggregates`: one row per file.
fn table(outs: &[Output], stats: &[AggregateStats], nbins: usize) -> String {
    let mut t = String::new();
    let bins: Vec<String> = (0..nbins).map(bin_label).collect();
    let _ = writeln!(
        t,
        "{:<24} {:>11} {:>9} {:>10} {:>8} {:>8}  bins [{}]  fractal dimension D (aggregates fitted)",
        "file",
        "time",
        "particles",
        "aggregates",
        "largest",
        "mean",
        bins.join(", ")
    );
    for (o, s) in outs.iter().zip(stats) {
        let counts: Vec<String> = (0..nbins)
            .map(|k| s.bins.get(k).copied().unwrap_or(0).to_string())
            .collect();
        let _ = writeln!(
            t,
            "{:<24} {:>11} {:>9} {:>10} {:>8} {:>8}  [{}]  {}",
            o.file_name(),
            fmt_num(o.time),
            s.particles,
            s.aggregates,
            s.largest,
            mean_text(s),
            counts.join(", "),
            fractal_text(s)
        );
    }
    if stats.iter().any(|s| s.fractal.is_none()) {
        let _ = writeln!(
            t,
            "note: files without particles/gyration_radius have no fractal-dimension estimate"
        );
    }
    t
}

/// The same table as CSV (one column per bin; D and its count empty when not fitted).
fn csv_table(outs: &[Output], stats: &[AggregateStats], nbins: usize) -> String {
    let mut t = String::from("file,time,particles,aggregates,largest,mean_monomers_per_aggregate");
    for k in 0..nbins {
        let _ = write!(t, ",bin_{}", bin_label(k).replace('-', "_"));
    }
    t.push_str(",fractal_dimension,fractal_aggregates\n");
    for (o, s) in outs.iter().zip(stats) {
        let mean = if s.mean_monomers.is_nan() {
            String::new()
        } else {
            format!("{}", s.mean_monomers)
        };
        let _ = write!(
            t,
            "{},{:e},{},{},{},{}",
            o.file_name(),
            o.time,
            s.particles,
            s.aggregates,
            s.largest,
            mean
        );
        for k in 0..nbins {
            let _ = write!(t, ",{}", s.bins.get(k).copied().unwrap_or(0));
        }
        match s.fractal {
            Some(Some(f)) => {
                let _ = writeln!(t, ",{},{}", f.slope, f.n);
            }
            _ => t.push_str(",,\n"),
        }
    }
    t
}
