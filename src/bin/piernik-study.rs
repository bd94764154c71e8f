//! Speed against error: runs ladders of resolutions of the solver's test problems with every
//! flux limiter and two CFL numbers, measures each run's L1 error against the exact solution
//! and its main-loop time, and writes the table as CSV (`piernik-plot speed` draws it).
//!
//! Cases (1D, the shipped problem files with the keys below overridden):
//! - `sod`: Sod's tube, gamma 1.4, on [-0.5, 0.5] to t = 0.25 (the set-up of Athena++'s
//!   `athinput.sod`, see `ci/peer-athena-sod`); L1 of the density against the exact cell
//!   averages.
//! - `dust_sine_smooth`: pressureless dust, v = sin(2 pi x), at t = 0.8 t_s (before the
//!   shock, t_s = 1/(2 pi)); L1 of the density against the exact cell averages.
//! - `dust_sine_shock`: the same at t = 3 t_s (after the shock); L1 of the velocity against
//!   the exact (Hopf–Lax) cell averages.
//! - `sound_wave`: a linear sound wave (amplitude 1e-6, gamma 5/3) after one period; L1 of
//!   the density against the initial state.
//! - `mhd_fast_wave`: the fast magnetosonic wave of the linear-wave test after one period;
//!   root of the summed squares of the L1 errors of rho, v, p, By, Bz against the initial
//!   state.
//!
//! The time is the main loop without outputs (`wall_s - io_s` of summary.json), so that it
//! compares with other codes' main-loop times. With `--peer TABLE` (another code's sod
//! ladder, from `ci/peer-athena-sod`) the summary also gives the time this code needs to
//! reach each of the peer's errors; that ratio is a side-by-side figure only when the table
//! and this run were measured on the same machine in one session.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use clap::Parser;
use piernik_mpi::exact::{burgers_sine_cell_average, dust_sine_cell_average, riemann_cell_average_exact, RiemannState};
use piernik_mpi::plot::data::Output;
use piernik_mpi::plot::figures::{read_peer_csv, read_speed_csv, Peer};

#[derive(Parser, Debug)]
#[command(version, about = "Speed against error of the solver's test problems (CSV)")]
struct Cli {
    /// Folder for the CSV (and the runs, removed afterwards unless --keep).
    #[arg(long, default_value = "out/speed_error")]
    out: PathBuf,
    /// Ranks per run.
    #[arg(long, default_value_t = 1)]
    ranks: usize,
    /// Largest resolution of the ladders (from 64, doubling).
    #[arg(long, default_value_t = 2048)]
    max_n: usize,
    /// Cases to run (default all): sod, dust_sine_smooth, dust_sine_shock, sound_wave,
    /// mhd_fast_wave.
    #[arg(long, value_delimiter = ',')]
    cases: Option<Vec<String>>,
    /// Repeats of each run; the fastest is kept (the error is the same).
    #[arg(long, default_value_t = 3)]
    repeat: usize,
    /// Keep the run folders.
    #[arg(long)]
    keep: bool,
    /// The piernik-mpi binary (default: next to this one).
    #[arg(long)]
    bin: Option<PathBuf>,
    /// Another code's sod ladder (`n,main_loop_s,wall_s,l1`, from `ci/peer-athena-sod`) to
    /// compare the sod case with.
    #[arg(long, value_name = "CSV")]
    peer: Option<PathBuf>,
    /// Summarise this existing table (a speed_error.csv) instead of running.
    #[arg(long, value_name = "CSV")]
    from: Option<PathBuf>,
}

const LIMITERS: [&str; 4] = ["vanleer", "minmod", "moncen", "superbee"];
const CFLS: [f64; 2] = [0.5, 0.8];
const CASES: [&str; 5] = [
    "sod",
    "dust_sine_smooth",
    "dust_sine_shock",
    "sound_wave",
    "mhd_fast_wave",
];

/// The problem file and overrides of a case at resolution `n`.
fn case_setup(case: &str, n: usize) -> (&'static str, Vec<String>) {
    let ts = 1.0 / (2.0 * std::f64::consts::PI);
    let mut sets = vec![format!("domain.n=[{n}]"), "output.dt=1e9".to_string()];
    let problem = match case {
        "sod" => {
            sets.extend([
                "domain.lo=[-0.5]".to_string(),
                "domain.hi=[0.5]".to_string(),
                "time.t_end=0.25".to_string(),
            ]);
            "sod"
        }
        "dust_sine_smooth" => {
            sets.push(format!("time.t_end={}", 0.8 * ts));
            "dust_sine"
        }
        "dust_sine_shock" => {
            sets.push(format!("time.t_end={}", 3.0 * ts));
            "dust_sine"
        }
        "sound_wave" => {
            sets.push("time.t_end=1.0".to_string());
            "sound_wave"
        }
        "mhd_fast_wave" => {
            sets.extend(["time.t_end=0.5".to_string(), "problem.wave=\"fast\"".to_string()]);
            "mhd_linear_wave"
        }
        _ => unreachable!(),
    };
    (problem, sets)
}

fn mean_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum::<f64>() / a.len() as f64
}

/// The L1 error of a case's final output `last` (initial output `first`).
fn error(case: &str, first: &Output, last: &Output) -> Result<f64, String> {
    let e = |x: piernik_mpi::plot::PlotError| x.to_string();
    let n = last.dims[0];
    let (lo, hi) = (last.lo[0], last.hi[0]);
    let dx = (hi - lo) / n as f64;
    // The exact cell averages `avg(x_a, x_b)` of every cell.
    let averages = |avg: &dyn Fn(f64, f64) -> f64| -> Vec<f64> {
        (0..n)
            .map(|i| avg(lo + i as f64 * dx, lo + (i + 1) as f64 * dx))
            .collect()
    };
    let t = last.time;
    Ok(match case {
        "sod" => {
            let (l, r) = (RiemannState::new(1.0, 0.0, 1.0), RiemannState::new(0.125, 0.0, 0.1));
            let rho = last.field("gas_density").map_err(e)?;
            let exact = averages(&|a, b| riemann_cell_average_exact(l, r, 1.4, 0.0, t, a, b).rho);
            mean_abs_diff(&rho, &exact)
        }
        "dust_sine_smooth" => {
            let rho = last.field("dust_density").map_err(e)?;
            let exact = averages(&|a, b| dust_sine_cell_average(1.0, 1.0, t, a, b));
            mean_abs_diff(&rho, &exact)
        }
        "dust_sine_shock" => {
            let v = last.field("dust_velocity_x").map_err(e)?;
            let exact = averages(&|a, b| burgers_sine_cell_average(1.0, t, a, b));
            mean_abs_diff(&v, &exact)
        }
        "sound_wave" => mean_abs_diff(
            &last.field("gas_density").map_err(e)?,
            &first.field("gas_density").map_err(e)?,
        ),
        "mhd_fast_wave" => {
            let mut s = 0.0;
            for name in piernik_mpi::mhd::STATE_1D_FIELDS {
                s += mean_abs_diff(&last.field(name).map_err(e)?, &first.field(name).map_err(e)?).powi(2);
            }
            s.sqrt()
        }
        _ => unreachable!(),
    })
}

struct Row {
    case: String,
    limiter: &'static str,
    cfl: f64,
    n: usize,
    steps: u64,
    time_s: f64,
    l1: f64,
}

/// A session directory of OpenMPI for one mpirun, `/tmp/piernik-study-<pid>-<k>`, removed
/// when dropped. Without it every job of a user shares `/tmp/ompi.<host>.<uid>`, which a job
/// that ends removes when empty, and a job starting at that moment (another study, a test
/// suite) can fail in `orte_init`. Directly under /tmp: OpenMPI's socket paths in it must
/// stay short.
struct SessionDir(PathBuf);

impl SessionDir {
    fn new() -> Result<SessionDir, String> {
        for k in 0u32.. {
            let p = PathBuf::from(format!("/tmp/piernik-study-{}-{k}", std::process::id()));
            match std::fs::create_dir(&p) {
                Ok(()) => return Ok(SessionDir(p)),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
                Err(e) => {
                    return Err(format!(
                        "cannot create a session directory '{}' for mpirun: {e}",
                        p.display()
                    ))
                }
            }
        }
        unreachable!()
    }
}

impl Drop for SessionDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn run_one(
    cli: &Cli,
    bin: &Path,
    root: &Path,
    case: &str,
    lim: &'static str,
    cfl: f64,
    n: usize,
) -> Result<Row, String> {
    let (problem, mut sets) = case_setup(case, n);
    sets.push(format!("scheme.limiter=\"{lim}\""));
    sets.push(format!("time.cfl={cfl}"));
    let file = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("run")
        .join(problem)
        .join("problem.toml");
    let mut best: Option<(f64, u64)> = None;
    let dir = root.join(format!("{case}-{lim}-{cfl}-{n}"));
    for _ in 0..cli.repeat.max(1) {
        let _ = std::fs::remove_dir_all(&dir);
        let session = SessionDir::new()?;
        let mut c = Command::new("mpirun");
        c.args(["--oversubscribe", "-n", &cli.ranks.to_string()])
            .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
            .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
            .env("OMPI_MCA_orte_tmpdir_base", &session.0)
            .env("TMPDIR", &session.0)
            .arg(bin)
            .arg(&file)
            .arg("-q")
            .arg("-o")
            .arg(&dir)
            .stdin(Stdio::null());
        for s in &sets {
            c.arg("--set").arg(s);
        }
        let o = c.output().map_err(|e| format!("cannot start mpirun: {e}"))?;
        drop(session);
        if !o.status.success() {
            return Err(format!(
                "{case} {lim} cfl {cfl} N {n}: run failed ({}): {}",
                o.status,
                String::from_utf8_lossy(&o.stderr)
            ));
        }
        let text = std::fs::read_to_string(dir.join("summary.json")).map_err(|e| e.to_string())?;
        let s: serde_json::Value = serde_json::from_str(&text).map_err(|e| e.to_string())?;
        let t = s["wall_s"].as_f64().unwrap_or(f64::NAN) - s["io_s"].as_f64().unwrap_or(0.0);
        let steps = s["steps"].as_u64().unwrap_or(0);
        if best.is_none_or(|(b, _)| t < b) {
            best = Some((t, steps));
        }
    }
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map_err(|e| e.to_string())?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "h5") && !p.to_string_lossy().contains("failed"))
        .collect();
    files.sort();
    let open = |p: &Path| Output::open(p).map_err(|e| e.to_string());
    let (first, last) = (open(&files[0])?, open(files.last().unwrap())?);
    let l1 = error(case, &first, &last)?;
    let (time_s, steps) = best.unwrap();
    Ok(Row {
        case: case.to_string(),
        limiter: lim,
        cfl,
        n,
        steps,
        time_s,
        l1,
    })
}

/// The time the ladder of `key` needs to reach the error `target`, interpolated in log-log
/// between the resolutions that bracket it (None if no run of the ladder reaches it).
fn time_to_reach(ladder: &[&Row], target: f64) -> Option<f64> {
    for w in ladder.windows(2) {
        let (a, b) = (w[0], w[1]);
        if a.l1 <= target {
            return Some(a.time_s);
        }
        if b.l1 <= target {
            let f = (target.ln() - a.l1.ln()) / (b.l1.ln() - a.l1.ln());
            return Some((a.time_s.ln() + f * (b.time_s.ln() - a.time_s.ln())).exp());
        }
    }
    ladder.first().filter(|r| r.l1 <= target).map(|r| r.time_s)
}

/// Per case: the settings on the front of error against cost (no faster run has a smaller
/// error), the cheapest setting for errors a decade apart, and for Sod with a `peer` the time
/// to reach each of the peer's errors against the peer's.
fn summary(rows: &[Row], cases: &[String], peer: Option<&Peer>) -> String {
    let mut s = String::new();
    for case in cases {
        let mine: Vec<&Row> = rows.iter().filter(|r| &r.case == case).collect();
        let mut by_time = mine.clone();
        by_time.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
        s += &format!("\n{case}: the front of error against cost\n");
        let mut best = f64::INFINITY;
        for r in by_time {
            if r.l1 < best {
                best = r.l1;
                s += &format!(
                    "  {:>9.3e} s  L1 {:.3e}  {} CFL {} N {}\n",
                    r.time_s, r.l1, r.limiter, r.cfl, r.n
                );
            }
        }
        let ladder = |lim: &str, cfl: f64| -> Vec<&Row> {
            let mut v: Vec<&Row> = mine
                .iter()
                .copied()
                .filter(|r| r.limiter == lim && r.cfl == cfl)
                .collect();
            v.sort_by_key(|r| r.n);
            v
        };
        let (emin, emax) = mine
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), r| (a.min(r.l1), b.max(r.l1)));
        let mut target = 10f64.powf(emax.log10().floor());
        s += &format!("{case}: the cheapest setting for a given error\n");
        while target >= emin {
            let mut opts: Vec<(f64, &str, f64)> = vec![];
            for lim in LIMITERS {
                for cfl in CFLS {
                    if let Some(t) = time_to_reach(&ladder(lim, cfl), target) {
                        opts.push((t, lim, cfl));
                    }
                }
            }
            opts.sort_by(|a, b| a.0.total_cmp(&b.0));
            if let Some(&(t, lim, cfl)) = opts.first() {
                let next = opts.get(1).map_or(String::new(), |o| {
                    format!(" (next: {} CFL {}, x{:.2})", o.1, o.2, o.0 / t)
                });
                s += &format!("  L1 {target:.0e}: {lim} CFL {cfl} in {t:.3e} s{next}\n");
            }
            target /= 10.0;
        }
        if let Some(peer) = peer.filter(|_| case == "sod") {
            s += &format!(
                "sod against {}: this code's main-loop time to reach its error\n",
                peer.label
            );
            for &(n, ta, ea) in &peer.points {
                let mut opts: Vec<(f64, &str, f64)> = vec![];
                for lim in LIMITERS {
                    for cfl in CFLS {
                        if let Some(t) = time_to_reach(&ladder(lim, cfl), ea) {
                            opts.push((t, lim, cfl));
                        }
                    }
                }
                opts.sort_by(|a, b| a.0.total_cmp(&b.0));
                match opts.first() {
                    Some(&(t, lim, cfl)) => {
                        s += &format!(
                            "  N {n:>4}: L1 {ea:.2e} in {ta:.2e} s; here {lim} CFL {cfl} in {t:.2e} s ({:.2}x the peer's time)\n",
                            t / ta
                        )
                    }
                    None => s += &format!("  N {n:>4}: L1 {ea:.2e} in {ta:.2e} s; not reached here\n"),
                }
            }
        }
    }
    s
}

fn main() {
    let cli = Cli::parse();
    let fail = |msg: String| -> ! {
        eprintln!("error: {msg}");
        std::process::exit(2)
    };
    let peer = cli
        .peer
        .as_ref()
        .map(|p| read_peer_csv(p).unwrap_or_else(|e| fail(format!("--peer: {e}"))));
    if let Some(table) = &cli.from {
        let mut rows = vec![];
        let mut cases: Vec<String> = vec![];
        for r in read_speed_csv(table).unwrap_or_else(|e| fail(format!("--from: {e}"))) {
            let Some(limiter) = LIMITERS.into_iter().find(|l| *l == r.limiter) else {
                fail(format!("--from: limiter '{}' is not one of {LIMITERS:?}", r.limiter))
            };
            if !cases.contains(&r.case) {
                cases.push(r.case.clone());
            }
            rows.push(Row {
                case: r.case,
                limiter,
                cfl: r.cfl,
                n: r.n,
                steps: 0,
                time_s: r.time_s,
                l1: r.l1,
            });
        }
        print!("{}", summary(&rows, &cases, peer.as_ref()));
        return;
    }
    let bin = cli
        .bin
        .clone()
        .unwrap_or_else(|| std::env::current_exe().expect("own path").with_file_name("piernik-mpi"));
    let cases: Vec<String> = cli
        .cases
        .clone()
        .unwrap_or_else(|| CASES.iter().map(|s| s.to_string()).collect());
    for c in &cases {
        if !CASES.contains(&c.as_str()) {
            eprintln!("error: --cases: '{c}' is not a case ({})", CASES.join(", "));
            std::process::exit(2);
        }
    }
    if let Err(e) = std::fs::create_dir_all(&cli.out) {
        eprintln!("error: cannot create '{}': {e}", cli.out.display());
        std::process::exit(1);
    }
    let root = cli.out.join("runs");
    let mut rows = vec![];
    let ns: Vec<usize> = std::iter::successors(Some(64usize), |n| Some(2 * n))
        .take_while(|&n| n <= cli.max_n)
        .collect();
    for case in &cases {
        for lim in LIMITERS {
            for cfl in CFLS {
                for &n in &ns {
                    match run_one(&cli, &bin, &root, case, lim, cfl, n) {
                        Ok(r) => {
                            println!(
                                "{:<17} {:<8} cfl {:.1} N {:>5}: L1 {:.3e} in {:.4} s ({} steps)",
                                r.case, r.limiter, r.cfl, r.n, r.l1, r.time_s, r.steps
                            );
                            rows.push(r);
                        }
                        Err(e) => {
                            eprintln!("error: {e}");
                            std::process::exit(1);
                        }
                    }
                }
            }
        }
    }
    let mut csv = String::from("case,limiter,cfl,n,steps,time_s,l1\n");
    for r in &rows {
        csv += &format!(
            "{},{},{},{},{},{:.6e},{:.6e}\n",
            r.case, r.limiter, r.cfl, r.n, r.steps, r.time_s, r.l1
        );
    }
    let report = summary(&rows, &cases, peer.as_ref());
    print!("{report}");
    let _ = std::fs::write(cli.out.join("speed_error.txt"), &report);
    let path = cli.out.join("speed_error.csv");
    if let Err(e) = std::fs::write(&path, csv) {
        eprintln!("error: cannot write '{}': {e}", path.display());
        std::process::exit(1);
    }
    if !cli.keep {
        let _ = std::fs::remove_dir_all(&root);
    }
    println!("table: {}", path.display());
}
