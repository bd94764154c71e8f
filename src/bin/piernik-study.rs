//! Speed against error: runs ladders of resolutions of the solver's test problems with every
//! flux limiter, two CFL numbers and the chosen fluxes (`--fluxes rtvd,hllc`), measures each
//! run's L1 error against the exact solution, its main-loop time and its whole-process time,
//! and writes the table as CSV (`piernik-plot speed` draws it).
//!
//! Cases (the shipped problem files with the keys below overridden):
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
//! - `sedov_2d`, `sedov_3d`: the Sedov–Taylor blast (E = 1 in the cells within 3.5 cells of
//!   the centre, rho = 1, p = 1e-5, gamma 5/3) in 2D to t = 0.1 (N = 64 .. 512) and in 3D to
//!   t = 0.05 (N = 32 .. 96); L1 of the density against the cylindrical or spherical
//!   self-similar solution averaged over 4^2 or 4^3 points per cell (the set-up of
//!   `ci/peer-athena-blast`).
//! - `shu_osher`: the shipped Shu–Osher shock–entropy wave interaction (Mach 3, gamma 1.4, on
//!   [-5, 5] to t = 1.8; N = 200 .. 3200); no exact solution: L1 of the density against a
//!   fine run (`--reference shu_osher=RAW`) averaged over the fine cells of each cell (the
//!   set-up of `ci/peer-athena-shu-osher`).
//! - `brio_wu`: the shipped Brio–Wu MHD tube (gamma 2, Bx = 0.75, (rho, p, By) = (1, 1, 1) |
//!   (0.125, 0.1, -1) at x = 0.5 on [0, 1], t = 0.1; N = 128 .. 2048), RTVD and, with
//!   `--fluxes hlld`, the unsplit HLLD step; L1 of the density against a fine run
//!   (`--reference brio_wu=RAW`), averaged as for `shu_osher`.
//! - `orszag_tang`: the shipped Orszag–Tang vortex (gamma 5/3, periodic [0, 1]^2, t = 0.5;
//!   N^2 = 128^2 .. 512^2; RTVD and, with `--fluxes hlld`, the unsplit HLLD step, which runs
//!   at CFL numbers up to 0.5 only: larger ones of `--cfls` are skipped for it); L1 of the
//!   density against a fine
//!   run (`--reference orszag_tang=RAW`, N_ref^2 values) averaged over the (N_ref/N)^2 fine
//!   cells of each cell (the set-up of `ci/peer-athena-mhd`).
//!
//! A reference (`--reference CASE=RAW`) is a file of N_ref (in 2D N_ref^2) little-endian f64
//! densities, x fastest, on the case's domain at its end time, with N_ref a multiple of each
//! N; `--write-reference RAW` writes one from a run of this code and `--score RAW` scores
//! another code's density against it (the peer scripts use both).
//!
//! The time is the main loop without outputs (`wall_s - io_s` of summary.json), so that it
//! compares with other codes' main-loop times, and the whole process (one rank is started
//! without mpirun). With `--peer TABLE` (another code's ladder, from `ci/peer-athena-sod`,
//! `ci/peer-athena-blast`, `ci/peer-athena-shu-osher` or `ci/peer-athena-mhd`, naming its
//! case) the summary also gives the time this code needs to reach each of the peer's errors;
//! that ratio is a side-by-side figure only when the table and this run were measured on the
//! same machine in one session.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use clap::Parser;
use piernik_mpi::exact::{
    burgers_sine_cell_average, dust_sine_cell_average, riemann_cell_average_exact, RiemannState, SedovTaylor,
};
use piernik_mpi::plot::data::Output;
use piernik_mpi::plot::figures::{read_peer_csv, read_speed_csv, Peer, SPEED_HEADER};

#[derive(Parser, Debug)]
#[command(version, about = "Speed against error of the solver's test problems (CSV)")]
struct Cli {
    /// Folder for the CSV (and the runs, removed afterwards unless --keep).
    #[arg(long, default_value = "out/speed_error")]
    out: PathBuf,
    /// Ranks per run (one: the binary started directly, without mpirun).
    #[arg(long, default_value_t = 1)]
    ranks: usize,
    /// Largest resolution of the ladders (default: the doubling ladders from 64 to 2048,
    /// the cases with ladders of their own, listed above, all of theirs).
    #[arg(long)]
    max_n: Option<usize>,
    /// The resolutions of the ladders, in place of the doubling ladder up to --max-n.
    #[arg(long, value_delimiter = ',')]
    ns: Option<Vec<usize>>,
    /// Fluxes to run: rtvd, hllc (`scheme.flux`, the gas cases), hlld (`mhd.flux`, the MHD
    /// cases brio_wu and orszag_tang); each case runs those of them it takes.
    #[arg(long, value_delimiter = ',', default_value = "rtvd")]
    fluxes: Vec<String>,
    /// Limiters to run (default all four).
    #[arg(long, value_delimiter = ',')]
    limiters: Option<Vec<String>>,
    /// Courant numbers to run.
    #[arg(long, value_delimiter = ',', default_values_t = [0.5, 0.8])]
    cfls: Vec<f64>,
    /// Cases to run (default all with an exact solution, and those with a --reference):
    /// sod, sedov_2d, sedov_3d, dust_sine_smooth, dust_sine_shock, sound_wave, mhd_fast_wave,
    /// shu_osher, brio_wu, orszag_tang.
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
    /// Other codes' ladders (`n,main_loop_s,wall_s,l1`, from `ci/peer-athena-sod`,
    /// `ci/peer-athena-blast`, `ci/peer-athena-shu-osher` or `ci/peer-athena-mhd`) to
    /// compare the case each names with.
    #[arg(long, value_name = "CSV")]
    peer: Vec<PathBuf>,
    /// Summarise this existing table (a speed_error.csv) instead of running.
    #[arg(long, value_name = "CSV")]
    from: Option<PathBuf>,
    /// Print the sedov_3d (or, with `--dims 2`, sedov_2d) case's L1 of another code's
    /// density instead of running: a file of N^3 (N^2) little-endian f64, x fastest, on
    /// [-0.5, 0.5]^3 (^2) at time `--time` (`ci/peer-athena-blast` scores Athena++'s outputs
    /// with it).
    #[arg(long, value_name = "RAW", requires = "time")]
    score_sedov: Option<PathBuf>,
    /// The time of the `--score-sedov` cube.
    #[arg(long)]
    time: Option<f64>,
    /// The dimensions of the `--score-sedov` data: 3 (a cube, spherical blast) or 2 (a
    /// square, cylindrical blast).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u8).range(2..=3))]
    dims: u8,
    /// With `--score-sedov`: print the parts of the L1 error from the cells within 0.5,
    /// 0.8, 0.95, 1.05 and beyond 1.05 shock radii too (one line after the total).
    #[arg(long)]
    shells: bool,
    /// The fine run a case without an exact solution (shu_osher, brio_wu, orszag_tang) is
    /// scored against: CASE=RAW, RAW a file of N_ref (2D: N_ref^2) little-endian f64
    /// densities, x fastest, with N_ref a multiple of every N of the ladder.
    #[arg(long, value_name = "CASE=RAW")]
    reference: Vec<String>,
    /// Write the final density of the run (one case, N, flux, limiter and CFL number; its
    /// L1 is not computed) to RAW, in the format of `--reference`, instead of a table.
    #[arg(long, value_name = "RAW")]
    write_reference: Option<PathBuf>,
    /// Print the L1 error of another code's density RAW (the format of `--reference`, at
    /// any N dividing N_ref) against the `--reference` of the one case of `--cases`,
    /// instead of running.
    #[arg(long, value_name = "RAW")]
    score: Option<PathBuf>,
}

const LIMITERS: [&str; 4] = ["vanleer", "minmod", "moncen", "superbee"];
const FLUXES: [&str; 3] = ["rtvd", "hllc", "hlld"];
const CASES: [&str; 10] = [
    "sod",
    "sedov_2d",
    "sedov_3d",
    "dust_sine_smooth",
    "dust_sine_shock",
    "sound_wave",
    "mhd_fast_wave",
    "shu_osher",
    "brio_wu",
    "orszag_tang",
];
/// The cases scored against a fine run (`--reference`), with their dimensions.
const REFERENCE_CASES: [(&str, usize); 3] = [("shu_osher", 1), ("brio_wu", 1), ("orszag_tang", 2)];

/// The dimensions of a case scored against a fine run (None for the others).
fn reference_dims(case: &str) -> Option<usize> {
    REFERENCE_CASES.iter().find(|c| c.0 == case).map(|c| c.1)
}

/// The fluxes a case runs with: HLLC is the gas fluids' flux, HLLD the ionized fluid's;
/// RTVD runs everywhere.
fn case_takes(case: &str, flux: &str) -> bool {
    match flux {
        "hllc" => matches!(case, "sod" | "sedov_2d" | "sedov_3d" | "sound_wave" | "shu_osher"),
        "hlld" => matches!(case, "brio_wu" | "orszag_tang"),
        _ => true,
    }
}

/// Whether the scheme of `flux` runs at Courant number `cfl` in `case`: the unsplit HLLD
/// step of 2D up to 0.5.
fn cfl_allowed(case: &str, flux: &str, cfl: f64) -> bool {
    !(flux == "hlld" && case == "orszag_tang" && cfl > 0.5)
}

/// The problem file and overrides of a case at resolution `n`.
fn case_setup(case: &str, n: usize) -> (&'static str, Vec<String>) {
    let ts = 1.0 / (2.0 * std::f64::consts::PI);
    let mut sets = vec![format!("domain.n=[{n}]"), "output.dt=1e9".to_string()];
    let problem = match case {
        "sedov_3d" => {
            sets[0] = format!("domain.n=[{n},{n},{n}]");
            "sedov_3d"
        }
        "sedov_2d" => {
            sets[0] = format!("domain.n=[{n},{n}]");
            sets.extend([
                "domain.lo=[-0.5,-0.5]".to_string(),
                "domain.hi=[0.5,0.5]".to_string(),
                r#"domain.boundary=["outflow","outflow"]"#.to_string(),
                format!("time.t_end={SEDOV_2D_T}"),
            ]);
            "sedov"
        }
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
        // The shipped scenes as they are.
        "shu_osher" => "shu_osher",
        "brio_wu" => "brio_wu",
        "orszag_tang" => {
            sets[0] = format!("domain.n=[{n},{n}]");
            "orszag_tang"
        }
        _ => unreachable!(),
    };
    (problem, sets)
}

/// The L1 error of the density `rho` (`dims` cells, 1D or 2D) against the fine run `fine`
/// (N_ref or N_ref^2 values) averaged over the fine cells of each cell.
fn reference_l1(rho: &[f64], dims: [usize; 3], fine: &[f64], nd: usize) -> Result<f64, String> {
    let nf = if nd == 2 {
        (fine.len() as f64).sqrt().round() as usize
    } else {
        fine.len()
    };
    let n = dims[0];
    let shape_ok = if nd == 2 {
        nf * nf == fine.len() && dims[1] == n && dims[2] == 1
    } else {
        dims[1] == 1 && dims[2] == 1
    };
    if !shape_ok || n == 0 || nf % n != 0 || rho.len() != n.pow(nd as u32) {
        return Err(format!(
            "the reference ({} values, N_ref {nf}) does not cover the {}D run of N = {n} \
             (N_ref must be a multiple of N)",
            fine.len(),
            nd
        ));
    }
    let r = nf / n;
    let mut sum = 0.0;
    for j in 0..if nd == 2 { n } else { 1 } {
        for i in 0..n {
            let mut avg = 0.0;
            for b in 0..if nd == 2 { r } else { 1 } {
                for a in 0..r {
                    avg += fine[(j * r + b) * nf + i * r + a];
                }
            }
            let cells = if nd == 2 { r * r } else { r };
            sum += (rho[j * n + i] - avg / cells as f64).abs();
        }
    }
    Ok(sum / rho.len() as f64)
}

/// Reads a file of little-endian f64 (a `--reference` or `--score` density).
fn read_raw(path: &Path) -> Result<Vec<f64>, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("'{}': {e}", path.display()))?;
    if bytes.is_empty() || bytes.len() % 8 != 0 {
        return Err(format!(
            "'{}': not a file of f64 values ({} bytes)",
            path.display(),
            bytes.len()
        ));
    }
    Ok(bytes
        .chunks_exact(8)
        .map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes")))
        .collect())
}

fn mean_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum::<f64>() / a.len() as f64
}

/// The L1 error of a case's final output `last` (initial output `first`; `fine` the
/// reference of a case scored against a fine run).
fn error(case: &str, first: &Output, last: &Output, fine: Option<&[f64]>) -> Result<f64, String> {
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
        "sedov_3d" | "sedov_2d" => {
            let rho = last.field("gas_density").map_err(e)?;
            sedov_l1(&rho, last.dims, last.lo, dx, t)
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
        "shu_osher" | "brio_wu" | "orszag_tang" => {
            let fine =
                fine.ok_or_else(|| format!("case {case} is scored against a fine run: give --reference {case}=RAW"))?;
            let nd = reference_dims(case).expect("a reference case");
            reference_l1(&last.field("gas_density").map_err(e)?, last.dims, fine, nd)?
        }
        _ => unreachable!(),
    })
}

/// The 3D Sedov–Taylor case's ambient pressure (the deposit E = 1 in the cells within 3.5
/// cells of the centre, rho = 1, gamma 5/3, at every resolution).
const SEDOV_P0: f64 = 1e-5;

/// The end time of the 2D Sedov–Taylor case (the shipped sedov scene in 2D: E = 1 per unit
/// length in the cells within 3.5 cells of the centre, rho = 1, p = 1e-5, gamma 5/3; the
/// cylindrical blast's radius is then 0.33).
const SEDOV_2D_T: f64 = 0.1;

/// L1 of the density `rho` (square or cube of `dims` cells of size `dx` from `lo`; a square
/// has `dims[2] == 1`) against the cylindrical or spherical Sedov–Taylor solution of E = 1,
/// rho0 = 1, gamma 5/3 at time `t`, centred at the origin, the exact density averaged over
/// 4^2 or 4^3 points per cell.
fn sedov_l1(rho: &[f64], dims: [usize; 3], lo: [f64; 3], dx: f64, t: f64) -> f64 {
    sedov_l1_shells(rho, dims, lo, dx, t).iter().sum()
}

/// The bounds of the shells of [`sedov_l1_shells`], in units of the shock radius.
const SHELLS: [f64; 5] = [0.5, 0.8, 0.95, 1.05, f64::INFINITY];

/// [`sedov_l1`] split by where the cells lie: their share of the L1 error from the cells whose
/// centres lie within 0.5, 0.8, 0.95, 1.05 and beyond 1.05 shock radii (the hot centre, the
/// interior, the inner shell, the shock, the ambient gas).
fn sedov_l1_shells(rho: &[f64], dims: [usize; 3], lo: [f64; 3], dx: f64, t: f64) -> [f64; 5] {
    let nd = if dims[2] > 1 { 3 } else { 2 };
    let st = SedovTaylor::new(5.0 / 3.0, nd as u32);
    let rs = st.shock_radius(1.0, 1.0, t);
    const S: usize = 4;
    let sub = if nd == 3 { S * S * S } else { S * S };
    let mut sum = [0.0; 5];
    for k in 0..dims[2] {
        for j in 0..dims[1] {
            for i in 0..dims[0] {
                let c = [i, j, k].map(|q| q as f64);
                let mut avg = 0.0;
                for (a, b, cc) in (0..sub).map(|q| (q % S, (q / S) % S, q / (S * S))) {
                    let x = [a, b, cc].map(|o| (o as f64 + 0.5) / S as f64);
                    let r2: f64 = (0..nd).map(|q| (lo[q] + (c[q] + x[q]) * dx).powi(2)).sum();
                    avg += st.state(1.0, 1.0, t, r2.sqrt())[0];
                }
                let rc: f64 = (0..nd).map(|q| (lo[q] + (c[q] + 0.5) * dx).powi(2)).sum::<f64>().sqrt();
                let shell = SHELLS.iter().position(|&b| rc < b * rs).unwrap_or(4);
                sum[shell] += (rho[(k * dims[1] + j) * dims[0] + i] - avg / sub as f64).abs();
            }
        }
    }
    sum.map(|x| x / rho.len() as f64)
}

struct Row {
    case: String,
    flux: &'static str,
    limiter: &'static str,
    cfl: f64,
    n: usize,
    steps: u64,
    time_s: f64,
    /// Whole-process wall time (start-up and outputs included), NaN when not measured.
    wall_s: f64,
    l1: f64,
}

impl Row {
    /// The setting of the row: the limiter, after the flux when it is not RTVD.
    fn setting(&self) -> String {
        setting(self.flux, self.limiter)
    }
}

fn setting(flux: &str, lim: &str) -> String {
    if flux == "rtvd" {
        lim.to_string()
    } else {
        format!("{flux}-{lim}")
    }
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
    (case, fine): (&str, Option<&[f64]>),
    (flux, lim): (&'static str, &'static str),
    cfl: f64,
    n: usize,
) -> Result<Row, String> {
    let (problem, mut sets) = case_setup(case, n);
    // HLLD is the ionized fluid's flux (mhd.flux); the gas sweeps keep their own.
    if flux == "hlld" {
        sets.push("mhd.flux=\"hlld\"".to_string());
    } else {
        sets.push(format!("scheme.flux=\"{flux}\""));
    }
    sets.push(format!("scheme.limiter=\"{lim}\""));
    sets.push(format!("time.cfl={cfl}"));
    let mut file = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("run")
        .join(problem)
        .join("problem.toml");
    let mut best: Option<(f64, u64)> = None;
    let mut wall_best = f64::INFINITY;
    let dir = root.join(format!("{case}-{flux}-{lim}-{cfl}-{n}"));
    if case == "sedov_3d" {
        // The shipped scene fixes the pressure ratio; this case the ambient pressure.
        let text = std::fs::read_to_string(&file).map_err(|e| e.to_string())?;
        let text = text.replace("pressure_ratio = 1e6", &format!("p0 = {SEDOV_P0:e}"));
        std::fs::create_dir_all(root).map_err(|e| e.to_string())?;
        file = root.join(format!("sedov_3d-{}.toml", std::process::id()));
        std::fs::write(&file, text).map_err(|e| e.to_string())?;
    }
    for _ in 0..cli.repeat.max(1) {
        let _ = std::fs::remove_dir_all(&dir);
        let session = SessionDir::new()?;
        // One rank runs as a user on a workstation starts it, without a launcher (a
        // singleton: its whole-process time is the user's time to solution).
        let mut c = if cli.ranks == 1 {
            Command::new(bin)
        } else {
            let mut c = Command::new("mpirun");
            c.args(["--oversubscribe", "-n", &cli.ranks.to_string()]).arg(bin);
            c
        };
        c.env("OMPI_ALLOW_RUN_AS_ROOT", "1")
            .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
            .env("OMPI_MCA_orte_tmpdir_base", &session.0)
            .env("TMPDIR", &session.0)
            .arg(&file)
            .arg("-q")
            .arg("-o")
            .arg(&dir)
            .stdin(Stdio::null());
        for s in &sets {
            c.arg("--set").arg(s);
        }
        let t0 = std::time::Instant::now();
        let o = c
            .output()
            .map_err(|e| format!("cannot start {}: {e}", c.get_program().to_string_lossy()))?;
        wall_best = wall_best.min(t0.elapsed().as_secs_f64());
        drop(session);
        if !o.status.success() {
            return Err(format!(
                "{case} {flux} {lim} cfl {cfl} N {n}: run failed ({}): {}",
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
    let l1 = if let Some(raw) = &cli.write_reference {
        let rho = last.field("gas_density").map_err(|e| e.to_string())?;
        let bytes: Vec<u8> = rho.iter().flat_map(|x| x.to_le_bytes()).collect();
        std::fs::write(raw, bytes).map_err(|e| format!("cannot write '{}': {e}", raw.display()))?;
        f64::NAN
    } else {
        error(case, &first, &last, fine)?
    };
    let (time_s, steps) = best.unwrap();
    Ok(Row {
        case: case.to_string(),
        flux,
        limiter: lim,
        cfl,
        n,
        steps,
        time_s,
        wall_s: wall_best,
        l1,
    })
}

/// The time the ladder of `key` needs to reach the error `target`, interpolated in log-log
/// between the resolutions that bracket it (None if no run of the ladder reaches it).
/// `time` is the row's main-loop or whole-process time.
fn time_to_reach(ladder: &[&Row], target: f64, time: impl Fn(&Row) -> f64) -> Option<f64> {
    for w in ladder.windows(2) {
        let (a, b) = (w[0], w[1]);
        if a.l1 <= target {
            return Some(time(a));
        }
        if b.l1 <= target {
            let f = (target.ln() - a.l1.ln()) / (b.l1.ln() - a.l1.ln());
            return Some((time(a).ln() + f * (time(b).ln() - time(a).ln())).exp());
        }
    }
    ladder.first().filter(|r| r.l1 <= target).map(|r| time(r))
}

/// Per case: the settings on the front of error against cost (no faster run has a smaller
/// error), the cheapest setting for errors a decade apart, and with a `peer` on the case the
/// time to reach each of the peer's errors against the peer's (main loop, and whole process
/// where both were measured).
fn summary(rows: &[Row], cases: &[String], peers: &[Peer]) -> String {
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
                    r.time_s,
                    r.l1,
                    r.setting(),
                    r.cfl,
                    r.n
                );
            }
        }
        let ladder = |key: &(String, f64)| -> Vec<&Row> {
            let mut v: Vec<&Row> = mine
                .iter()
                .copied()
                .filter(|r| r.setting() == key.0 && r.cfl == key.1)
                .collect();
            v.sort_by_key(|r| r.n);
            v
        };
        let mut keys: Vec<(String, f64)> = vec![];
        for r in &mine {
            let k = (r.setting(), r.cfl);
            if !keys.contains(&k) {
                keys.push(k);
            }
        }
        // The cheapest setting to reach `target`: (time, setting, CFL), fastest first.
        let options = |target: f64, whole: bool| -> Vec<(f64, String, f64)> {
            let time = |r: &Row| if whole { r.wall_s } else { r.time_s };
            let mut opts: Vec<(f64, String, f64)> = keys
                .iter()
                .filter_map(|k| time_to_reach(&ladder(k), target, time).map(|t| (t, k.0.clone(), k.1)))
                .filter(|o| o.0.is_finite())
                .collect();
            opts.sort_by(|a, b| a.0.total_cmp(&b.0));
            opts
        };
        let (emin, emax) = mine
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), r| (a.min(r.l1), b.max(r.l1)));
        let mut target = 10f64.powf(emax.log10().floor());
        s += &format!("{case}: the cheapest setting for a given error\n");
        while target >= emin {
            let opts = options(target, false);
            if let Some((t, lim, cfl)) = opts.first() {
                let next = opts.get(1).map_or(String::new(), |o| {
                    format!(" (next: {} CFL {}, x{:.2})", o.1, o.2, o.0 / t)
                });
                s += &format!("  L1 {target:.0e}: {lim} CFL {cfl} in {t:.3e} s{next}\n");
            }
            target /= 10.0;
        }
        for peer in peers.iter().filter(|p| p.case == *case) {
            s += &format!("{case} against {}: this code's time to reach its error\n", peer.label);
            for (&(n, ta, ea), &wa) in peer.points.iter().zip(&peer.wall) {
                s += &format!("  N {n:>4}: L1 {ea:.2e} in {ta:.2e} s (whole process {wa:.2e} s); here ");
                match options(ea, false).first() {
                    Some((t, lim, cfl)) => s += &format!("{lim} CFL {cfl} in {t:.2e} s ({:.2}x)", t / ta),
                    None => s += "not reached",
                }
                if let Some((t, lim, cfl)) = options(ea, true).first() {
                    s += &format!("; whole process {lim} CFL {cfl} in {t:.2e} s ({:.2}x)", t / wa);
                }
                s += "\n";
            }
        }
    }
    s
}

/// `name` as one of `list` (a static name), or exit 2 naming the option.
fn pick(list: &[&'static str], name: &str, opt: &str) -> &'static str {
    list.iter().copied().find(|l| *l == name).unwrap_or_else(|| {
        eprintln!("error: {opt}: '{name}' is not one of {}", list.join(", "));
        std::process::exit(2)
    })
}

fn main() {
    let cli = Cli::parse();
    let fail = |msg: String| -> ! {
        eprintln!("error: {msg}");
        std::process::exit(2)
    };
    let peers: Vec<Peer> = cli
        .peer
        .iter()
        .map(|p| read_peer_csv(p).unwrap_or_else(|e| fail(format!("--peer: {e}"))))
        .collect();
    if let Some(raw) = &cli.score_sedov {
        let bytes = std::fs::read(raw).unwrap_or_else(|e| fail(format!("--score-sedov: '{}': {e}", raw.display())));
        let rho: Vec<f64> = bytes
            .chunks_exact(8)
            .map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes")))
            .collect();
        let three = cli.dims == 3;
        let n = if three {
            (rho.len() as f64).cbrt()
        } else {
            (rho.len() as f64).sqrt()
        }
        .round() as usize;
        if n.pow(cli.dims as u32) != rho.len() || bytes.len() % 8 != 0 {
            fail(format!(
                "--score-sedov: {} values are not a {}",
                rho.len(),
                if three { "cube" } else { "square" }
            ));
        }
        let t = cli.time.expect("required by clap");
        let dims = if three { [n; 3] } else { [n, n, 1] };
        let parts = sedov_l1_shells(&rho, dims, [-0.5; 3], 1.0 / n as f64, t);
        println!("{:.6e}", parts.iter().sum::<f64>());
        if cli.shells {
            let names = ["r < 0.5 R", "0.5-0.8 R", "0.8-0.95 R", "0.95-1.05 R", "r > 1.05 R"];
            let text: Vec<String> = names.iter().zip(parts).map(|(n, p)| format!("{n}: {p:.3e}")).collect();
            println!("{}", text.join(", "));
        }
        return;
    }
    // The fine runs of the cases scored against one (CASE=RAW).
    let mut references: Vec<(&'static str, Vec<f64>)> = vec![];
    for r in &cli.reference {
        let (case, raw) = r
            .split_once('=')
            .unwrap_or_else(|| fail(format!("--reference '{r}': give CASE=RAW")));
        let case = REFERENCE_CASES
            .iter()
            .map(|c| c.0)
            .find(|c| *c == case)
            .unwrap_or_else(|| fail(format!("--reference: '{case}' is not a case scored against a fine run")));
        let rho = read_raw(Path::new(raw)).unwrap_or_else(|e| fail(format!("--reference: {e}")));
        references.push((case, rho));
    }
    let fine_of = |case: &str| references.iter().find(|r| r.0 == case).map(|r| r.1.as_slice());
    if let Some(raw) = &cli.score {
        let case = match cli.cases.as_deref() {
            Some([c]) if reference_dims(c).is_some() => c.as_str(),
            _ => fail("--score: give the one case it is scored on (--cases shu_osher, brio_wu or orszag_tang)".into()),
        };
        let fine = fine_of(case).unwrap_or_else(|| fail(format!("--score: give --reference {case}=RAW")));
        let rho = read_raw(raw).unwrap_or_else(|e| fail(format!("--score: {e}")));
        let nd = reference_dims(case).expect("a reference case");
        let n = if nd == 2 {
            (rho.len() as f64).sqrt().round() as usize
        } else {
            rho.len()
        };
        let dims = if nd == 2 { [n, n, 1] } else { [n, 1, 1] };
        match reference_l1(&rho, dims, fine, nd) {
            Ok(l1) => println!("{l1:.6e}"),
            Err(e) => fail(format!("--score: {e}")),
        }
        return;
    }
    if let Some(table) = &cli.from {
        let mut rows = vec![];
        let mut cases: Vec<String> = vec![];
        for r in read_speed_csv(table).unwrap_or_else(|e| fail(format!("--from: {e}"))) {
            if !cases.contains(&r.case) {
                cases.push(r.case.clone());
            }
            rows.push(Row {
                flux: pick(&FLUXES, &r.flux, "--from: flux"),
                limiter: pick(&LIMITERS, &r.limiter, "--from: limiter"),
                case: r.case,
                cfl: r.cfl,
                n: r.n,
                steps: 0,
                time_s: r.time_s,
                wall_s: r.wall_s.unwrap_or(f64::NAN),
                l1: r.l1,
            });
        }
        print!("{}", summary(&rows, &cases, &peers));
        return;
    }
    let bin = cli
        .bin
        .clone()
        .unwrap_or_else(|| std::env::current_exe().expect("own path").with_file_name("piernik-mpi"));
    // By default every case with an exact solution, and those with a fine run given.
    let cases: Vec<String> = cli.cases.clone().unwrap_or_else(|| {
        CASES
            .iter()
            .filter(|c| reference_dims(c).is_none() || fine_of(c).is_some())
            .map(|s| s.to_string())
            .collect()
    });
    for c in &cases {
        pick(&CASES, c, "--cases");
        if reference_dims(c).is_some() && fine_of(c).is_none() && cli.write_reference.is_none() {
            fail(format!(
                "case {c} is scored against a fine run: give --reference {c}=RAW"
            ));
        }
    }
    let fluxes: Vec<&'static str> = cli.fluxes.iter().map(|f| pick(&FLUXES, f, "--fluxes")).collect();
    let limiters: Vec<&'static str> = match &cli.limiters {
        Some(l) => l.iter().map(|f| pick(&LIMITERS, f, "--limiters")).collect(),
        None => LIMITERS.to_vec(),
    };
    if let Err(e) = std::fs::create_dir_all(&cli.out) {
        eprintln!("error: cannot create '{}': {e}", cli.out.display());
        std::process::exit(1);
    }
    let root = cli.out.join("runs");
    let mut rows = vec![];
    for case in &cases {
        let ns: Vec<usize> = cli.ns.clone().unwrap_or_else(|| {
            let own: &[usize] = match case.as_str() {
                // 96^3 takes 5-15 s a run on one core; 128^3 four times that.
                "sedov_3d" => &[32, 48, 64, 96],
                "sedov_2d" => &[64, 128, 256, 512],
                "shu_osher" => &[200, 400, 800, 1600, 3200],
                "brio_wu" => &[128, 256, 512, 1024, 2048],
                // 512^2 takes about 40 s a run on one core.
                "orszag_tang" => &[128, 256, 512],
                _ => {
                    return std::iter::successors(Some(64), |n| Some(2 * n))
                        .take_while(|&n| n <= cli.max_n.unwrap_or(2048))
                        .collect()
                }
            };
            own.iter()
                .copied()
                .filter(|&n| cli.max_n.is_none_or(|m| n <= m))
                .collect()
        });
        if cli.write_reference.is_some()
            && (cases.len(), ns.len(), fluxes.len(), limiters.len(), cli.cfls.len()) != (1, 1, 1, 1, 1)
        {
            fail("--write-reference: give one case, N, flux, limiter and CFL number (--cases, --ns, --fluxes, --limiters, --cfls)".into());
        }
        for &flux in fluxes.iter().filter(|&&f| case_takes(case, f)) {
            for &lim in &limiters {
                for &cfl in cli.cfls.iter().filter(|&&c| cfl_allowed(case, flux, c)) {
                    for &n in &ns {
                        match run_one(&cli, &bin, &root, (case, fine_of(case)), (flux, lim), cfl, n) {
                            Ok(r) => {
                                println!(
                                    "{:<17} {:<14} cfl {:.1} N {:>5}: L1 {:.3e} in {:.4} s, whole {:.4} s ({} steps)",
                                    r.case,
                                    r.setting(),
                                    r.cfl,
                                    r.n,
                                    r.l1,
                                    r.time_s,
                                    r.wall_s,
                                    r.steps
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
    }
    if let Some(raw) = &cli.write_reference {
        if !cli.keep {
            let _ = std::fs::remove_dir_all(&root);
        }
        println!("reference: {}", raw.display());
        return;
    }
    let mut csv = format!("{SPEED_HEADER}\n");
    for r in &rows {
        csv += &format!(
            "{},{},{},{},{},{},{:.6e},{:.6e},{:.6e}\n",
            r.case, r.flux, r.limiter, r.cfl, r.n, r.steps, r.time_s, r.wall_s, r.l1
        );
    }
    let report = summary(&rows, &cases, &peers);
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
