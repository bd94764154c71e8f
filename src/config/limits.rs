//! What a problem file may ask for, checked before anything is allocated or written:
//!
//! - every number of the file (all tables, the problem's own keys included) is finite and of
//!   a magnitude in [1e-100, 1e100] (or zero), so that sums, squares and products of a few
//!   of them stay within double precision; the message names the key;
//! - names that become part of file names (`output.name`, `problem.name`) are plain
//!   file-name stems, and `output.dir` holds no NUL or control character (it is otherwise
//!   taken as given: no `~` or `$VAR` expansion);
//! - the memory the run would need (fields with their ghost cells, scratch, particles; per
//!   rank and in total) fits in the memory of the machine ([`check_memory`]).
//!
//! [`validate_text`] is the path `piernik-mpi --check` takes, without MPI: the fuzz target
//! of `fuzz/` feeds arbitrary text through it.

use std::path::{Path, PathBuf};

use crate::config::Config;
use crate::driver::Setup;
use crate::error::{input_err, RunError};
use crate::mesh::{Decomposition, Domain, NG};
use crate::particles::init::InitKind;

/// Largest magnitude of a number in the problem file.
pub const MAX_MAGNITUDE: f64 = 1e100;
/// Smallest magnitude of a non-zero number in the problem file.
pub const MIN_MAGNITUDE: f64 = 1e-100;
/// Longest `output.name`, in bytes (file names of at most 255 bytes with the `_NNNN.h5`
/// suffix and the temporary `.<name>.part` form).
pub const MAX_NAME_BYTES: usize = 200;

/// Characters refused in names that become part of file names, besides control characters:
/// path separators, and the characters that would break the XDMF index (XML and its
/// `file:/dataset` references).
const NAME_FORBIDDEN: &[char] = &['/', '\\', ':', '<', '>', '&', '"'];

/// Bytes of a particle in the initial global list every rank builds.
const PARTICLE_LIST_BYTES: f64 = 80.0;
/// Bytes of a particle on its rank: the structure-of-arrays record (10 words), the cached
/// gas velocity and stopping time (4 words), sort scratch and flags.
const PARTICLE_RANK_BYTES: f64 = 160.0;
/// Bytes of one block's geometry in the decomposition every rank holds.
const BLOCK_META_BYTES: f64 = 144.0;
/// The program, MPI's buffers and the sweep work arrays, per rank.
const BASE_BYTES: f64 = 64.0 * 1024.0 * 1024.0;

/// Checks the numbers of the whole tree and the names of `cfg` (called by
/// [`Config::from_tree`] once the tables are parsed and checked).
pub fn check(tree: &toml::Table, cfg: &Config) -> Result<(), RunError> {
    check_numbers(tree)?;
    check_names(cfg)
}

/// A number as it is shown in messages (`NaN`, `inf`, `1e308`, `0.5`).
fn show(x: f64) -> String {
    if x.is_finite() && x != 0.0 && !(1e-4..1e16).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// Every floating-point number of `tree` is finite and of a magnitude in
/// [[`MIN_MAGNITUDE`], [`MAX_MAGNITUDE`]] or zero; the first one that is not is named by
/// its key path (`problem.amplitude`, `domain.lo[0]`).
pub fn check_numbers(tree: &toml::Table) -> Result<(), RunError> {
    fn walk(v: &toml::Value, path: &mut String) -> Result<(), RunError> {
        match v {
            toml::Value::Float(x) => check_number(path, *x),
            toml::Value::Table(t) => {
                for (k, v) in t {
                    let len = path.len();
                    if !path.is_empty() {
                        path.push('.');
                    }
                    path.push_str(k);
                    walk(v, path)?;
                    path.truncate(len);
                }
                Ok(())
            }
            toml::Value::Array(a) => {
                for (i, v) in a.iter().enumerate() {
                    let len = path.len();
                    path.push_str(&format!("[{i}]"));
                    walk(v, path)?;
                    path.truncate(len);
                }
                Ok(())
            }
            _ => Ok(()),
        }
    }
    for (k, v) in tree {
        let mut path = k.clone();
        walk(v, &mut path)?;
    }
    Ok(())
}

/// Checks one number (see [`check_numbers`]).
pub fn check_number(key: &str, x: f64) -> Result<(), RunError> {
    let key = shown_key(key);
    if !x.is_finite() {
        return input_err(format!(
            "{key} = {}: not a finite number; every number of the problem file must be finite",
            show(x)
        ));
    }
    if x.abs() > MAX_MAGNITUDE {
        return input_err(format!(
            "{key} = {}: too large; numbers of the problem file must be at most 1e100 in magnitude (so that products of a few of them stay within double precision): change the units",
            show(x)
        ));
    }
    if x != 0.0 && x.abs() < MIN_MAGNITUDE {
        return input_err(format!(
            "{key} = {}: too small; non-zero numbers of the problem file must be at least 1e-100 in magnitude (so that their inverses stay within double precision): give 0 or change the units",
            show(x)
        ));
    }
    Ok(())
}

/// A key as it is shown in messages: printable, with anything odd escaped.
fn shown_key(key: &str) -> String {
    if key.chars().all(|c| !c.is_control() && c != '\'') {
        key.to_string()
    } else {
        format!("{key:?}")
    }
}

/// Why `name` cannot be part of a file name, if it cannot.
fn name_problem(name: &str) -> Option<&'static str> {
    if name.is_empty() {
        Some("it is empty")
    } else if name.contains('\0') {
        Some("it contains a NUL character")
    } else if name.chars().any(|c| c.is_control()) {
        Some("it contains a control character")
    } else if name.contains('/') || name.contains('\\') {
        Some("it contains a path separator ('/' or '\\'): files are written only inside the output folder")
    } else if name.contains("..") {
        Some("it contains '..'")
    } else if name.starts_with('.') {
        Some("it starts with '.' (a hidden file)")
    } else if name.contains(NAME_FORBIDDEN) {
        Some("it contains one of ':', '<', '>', '&', '\"' (they break the XDMF index)")
    } else if name.len() > MAX_NAME_BYTES {
        Some("it is longer than 200 bytes")
    } else {
        None
    }
}

/// The names of `cfg` that become part of file names (`output.name`, or `problem.name` when
/// it is the base name) are plain file-name stems; `output.dir` has no NUL or control
/// character. `output.dir` is taken as given: `~` and `$HOME` are literal folder names.
pub fn check_names(cfg: &Config) -> Result<(), RunError> {
    for (key, name) in [
        ("problem.name", Some(cfg.problem.name.as_str())),
        ("output.name", cfg.output.name.as_deref()),
    ] {
        let Some(name) = name else { continue };
        if let Some(why) = name_problem(name) {
            return input_err(format!(
                "{key} = '{}': not a plain file-name stem: {why}; use letters, digits, '_', '-' and single '.'",
                name.escape_debug()
            ));
        }
    }
    let dir = cfg.output.dir.as_os_str().to_string_lossy();
    if dir.contains('\0') || dir.chars().any(|c| c.is_control()) {
        return input_err(format!(
            "output.dir = '{}': contains a NUL or control character; give a plain folder name",
            dir.escape_debug()
        ));
    }
    Ok(())
}

/// The memory a run would need, in bytes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MemoryNeed {
    /// Fields of the blocks of the busiest rank, ghost cells included.
    pub grid: f64,
    /// Scratch of that rank: ghost-exchange buffers, one output field, the decomposition,
    /// the program, MPI and the sweep work.
    pub scratch: f64,
    /// Particles of that rank: the initial global list every rank builds and its share.
    pub particles: f64,
    /// All ranks together.
    pub total: f64,
    /// Variables per cell.
    pub nvar: usize,
    /// Initial particles (estimated for a file: from its size).
    pub nparticles: f64,
}

impl MemoryNeed {
    /// Per rank (the busiest one).
    pub fn per_rank(&self) -> f64 {
        self.grid + self.scratch + self.particles
    }
}

/// Bytes in words: `1.5 GiB`, `812 MiB`.
pub fn bytes(b: f64) -> String {
    const UNITS: [&str; 6] = ["B", "KiB", "MiB", "GiB", "TiB", "PiB"];
    let mut v = b;
    let mut u = 0;
    while v >= 1024.0 && u + 1 < UNITS.len() {
        v /= 1024.0;
        u += 1;
    }
    if u == 0 {
        format!("{v:.0} {}", UNITS[u])
    } else {
        format!("{v:.1} {}", UNITS[u])
    }
}

/// The path of the particle file of `cfg`, as the initialiser resolves it.
fn particle_file(cfg: &Config, base_dir: &Path) -> Option<PathBuf> {
    let p = cfg.particles.as_ref()?;
    if p.init.kind != InitKind::File {
        return None;
    }
    let f = p.init.file.as_ref()?;
    Some(if f.is_absolute() { f.clone() } else { base_dir.join(f) })
}

/// The number of initial particles of `cfg` (an estimate for a file, from its size), and
/// the key that sets it.
fn initial_particles(cfg: &Config, dom: &Domain, base_dir: &Path) -> Result<(f64, String), RunError> {
    let Some(p) = &cfg.particles else {
        return Ok((0.0, String::new()));
    };
    let init = &p.init;
    Ok(match init.kind {
        InitKind::None => (0.0, String::new()),
        InitKind::Random => (init.count.unwrap_or(0) as f64, "particles.init.count".into()),
        InitKind::Lattice => {
            let Some(pc) = &init.per_cell else {
                return Ok((0.0, String::new()));
            };
            // Lattice points of the region (the whole domain by default).
            let mut n = 1.0;
            for d in (0..dom.ndim.min(pc.len())).filter(|&d| dom.active[d]) {
                let lo = init
                    .region_lo
                    .as_ref()
                    .and_then(|v| v.get(d).copied())
                    .unwrap_or(dom.lo[d]);
                let hi = init
                    .region_hi
                    .as_ref()
                    .and_then(|v| v.get(d).copied())
                    .unwrap_or(dom.hi[d]);
                let frac = ((hi - lo) / (dom.hi[d] - dom.lo[d])).clamp(0.0, 1.0);
                n *= (dom.n[d] as f64 * pc[d] as f64 * frac).ceil();
            }
            (n, "particles.init.per_cell".into())
        }
        InitKind::File => {
            let Some(path) = particle_file(cfg, base_dir) else {
                return Ok((0.0, String::new()));
            };
            // A missing file is reported by the initialiser; anything but a regular file
            // (a device such as /dev/zero, a pipe, a folder) would never end or fail late.
            let Ok(md) = std::fs::metadata(&path) else {
                return Ok((0.0, String::new()));
            };
            if !md.is_file() {
                return input_err(format!(
                    "particles.init.file = '{}': not a regular file; give a CSV or HDF5 file",
                    path.display()
                ));
            }
            let is_h5 = path.extension().is_some_and(|e| e == "h5" || e == "hdf5");
            // At least 7 numbers of 8 bytes per particle in HDF5; at least "0,0,0,0,0,0,1\n"
            // (14 bytes) in CSV, whose text is held in memory too while it is read.
            let per = if is_h5 { 56.0 } else { 14.0 };
            (md.len() as f64 / per, "particles.init.file".into())
        }
    })
}

/// Estimates the memory `cfg` needs on `nranks` ranks, before anything is allocated.
/// `cfg` must be validated ([`Config::from_tree`]).
pub fn memory_need(cfg: &Config, nranks: usize, base_dir: &Path) -> Result<MemoryNeed, RunError> {
    Ok(memory_need_keyed(cfg, nranks, base_dir)?.0)
}

fn memory_need_keyed(cfg: &Config, nranks: usize, base_dir: &Path) -> Result<(MemoryNeed, String), RunError> {
    let nranks = nranks.max(1);
    let dom = Domain::from_config(cfg);
    let nvar = crate::fluid::Fluids::from_config(cfg).nvar;
    // Blocks per dimension: as given (checked to divide the cells), or as the code chooses
    // them (at most 64 blocks per rank, so this allocates little).
    let nb = match &cfg.domain.blocks {
        Some(b) => {
            let mut nb = [1usize; 3];
            for (d, &k) in b.iter().enumerate().take(3) {
                nb[d] = k.max(1);
            }
            nb
        }
        None => Decomposition::new(&dom, None, nranks)?.nb,
    };
    let nblocks: f64 = nb.iter().map(|&k| k as f64).product();
    let mut interior = 1.0;
    let mut with_ghosts = 1.0;
    for d in 0..3 {
        let bs = (dom.n[d] / nb[d].max(1)).max(1) as f64;
        interior *= bs;
        with_ghosts *= if dom.active[d] { bs + 2.0 * NG as f64 } else { bs };
    }
    let blocks_per_rank = (nblocks / nranks as f64).ceil();
    let word = 8.0;
    let grid = blocks_per_rank * with_ghosts * nvar as f64 * word;
    // Send and receive buffers of the ghost layers around the rank's part of the domain
    // (taken as a cube of its cells), one output field of its interior cells, the geometry
    // of every block.
    let own = blocks_per_rank * interior;
    let nact = dom.active.iter().filter(|&&a| a).count().max(1) as i32;
    let side = own.powf(1.0 / nact as f64);
    let shell = (side + 2.0 * NG as f64).powi(nact) - own;
    let scratch = (2.0 * shell * nvar as f64 + own) * word + nblocks * BLOCK_META_BYTES + BASE_BYTES;
    let (np, pkey) = initial_particles(cfg, &dom, base_dir)?;
    let particles = np * PARTICLE_LIST_BYTES + (np / nranks as f64).ceil() * PARTICLE_RANK_BYTES;
    let total = nblocks * with_ghosts * nvar as f64 * word
        + nranks as f64 * (scratch + np * PARTICLE_LIST_BYTES)
        + np * PARTICLE_RANK_BYTES;
    let need = MemoryNeed {
        grid,
        scratch,
        particles,
        total,
        nvar,
        nparticles: np,
    };
    Ok((need, pkey))
}

/// The memory of this machine (`MemTotal` of `/proc/meminfo`), in bytes; `None` where it
/// cannot be read.
pub fn machine_memory() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024.0)
}

/// How many of the `nranks` ranks run on this machine: from the launcher's environment
/// (OpenMPI's `OMPI_COMM_WORLD_LOCAL_SIZE`, MPICH's `MPI_LOCALNRANKS`, Slurm's
/// `SLURM_NTASKS_PER_NODE`), otherwise all of them.
pub fn local_ranks(nranks: usize) -> usize {
    ["OMPI_COMM_WORLD_LOCAL_SIZE", "MPI_LOCALNRANKS", "SLURM_NTASKS_PER_NODE"]
        .iter()
        .find_map(|v| std::env::var(v).ok()?.trim().parse::<usize>().ok())
        .filter(|&n| n >= 1)
        .map_or(nranks, |n| n.min(nranks))
        .max(1)
}

/// Refuses (exit 2) a scene whose ranks on this machine would need more memory than the
/// machine has, with the estimate per rank and in total. Nothing is allocated before.
pub fn check_memory(cfg: &Config, nranks: usize, base_dir: &Path) -> Result<(), RunError> {
    check_memory_against(cfg, nranks, local_ranks(nranks), machine_memory(), base_dir)
}

/// [`check_memory`] against `memory` bytes (`None`: unknown, nothing refused) shared by
/// `local` of the `nranks` ranks.
pub fn check_memory_against(
    cfg: &Config,
    nranks: usize,
    local: usize,
    memory: Option<f64>,
    base_dir: &Path,
) -> Result<(), RunError> {
    let nranks = nranks.max(1);
    let (need, pkey) = memory_need_keyed(cfg, nranks, base_dir)?;
    let local = local.clamp(1, nranks);
    let Some(have) = memory else { return Ok(()) };
    let here = need.per_rank() * local as f64;
    if here <= have {
        return Ok(());
    }
    let n = &cfg.domain.n;
    let (what, advice) = if need.particles > need.grid {
        let p = cfg.particles.as_ref().map(|p| &p.init);
        let shown = match pkey.as_str() {
            "particles.init.count" => format!("particles.init.count = {}", p.and_then(|i| i.count).unwrap_or(0)),
            "particles.init.per_cell" => format!(
                "particles.init.per_cell = {:?} on domain.n = {n:?}",
                p.and_then(|i| i.per_cell.clone()).unwrap_or_default()
            ),
            _ => format!(
                "particles.init.file = '{}'",
                particle_file(cfg, base_dir).unwrap_or_default().display()
            ),
        };
        (
            format!("{shown} ({:.3e} particles)", need.nparticles),
            format!("use fewer particles ({pkey})"),
        )
    } else {
        let cells: f64 = n.iter().map(|&k| k as f64).product();
        (
            format!("domain.n = {n:?} ({cells:.3e} cells, {} variables per cell)", need.nvar),
            "reduce the resolution (domain.n), or run on more machines".to_string(),
        )
    };
    let on = if local == nranks {
        match nranks {
            1 => "on 1 rank".to_string(),
            _ => format!("on {nranks} ranks, all on this machine"),
        }
    } else {
        format!("on {nranks} ranks, {local} of them ({}) on this machine", bytes(here))
    };
    input_err(format!(
        "{what}: the run would need about {} per rank (fields with ghost cells {}, scratch {}, particles {}) and {} in total {on}, which has {} (MemTotal of /proc/meminfo); {advice}",
        bytes(need.per_rank()),
        bytes(need.grid),
        bytes(need.scratch),
        bytes(need.particles),
        bytes(need.total),
        bytes(have)
    ))
}

/// Parses `text` as a problem file (reported as `name`).
pub fn parse_text(text: &str, name: &str) -> Result<toml::Table, RunError> {
    text.parse().map_err(|e: toml::de::Error| {
        RunError::Input(format!(
            "problem file '{name}' is not valid TOML: {}",
            e.to_string().trim_end()
        ))
    })
}

/// The path `piernik-mpi --check` takes for a problem file's `text` on `nranks` ranks,
/// without MPI and without writing anything: parse, build and check the scene
/// ([`Config::from_tree`]), check its memory against this machine ([`check_memory`]) and
/// resolve the set-up ([`Setup::new`]). Relative file names are taken from the current
/// folder.
pub fn validate_text(text: &str, nranks: usize) -> Result<Setup, RunError> {
    validate_text_with(text, nranks, local_ranks(nranks), machine_memory(), Path::new(""))
}

/// [`validate_text`] against `memory` bytes shared by `local` ranks, with relative file
/// names taken from `base_dir`.
pub fn validate_text_with(
    text: &str,
    nranks: usize,
    local: usize,
    memory: Option<f64>,
    base_dir: &Path,
) -> Result<Setup, RunError> {
    validate_tree_with(parse_text(text, "<text>")?, nranks, local, memory, base_dir)
}

/// [`validate_text_with`] from the parsed TOML tree of a problem file (with any `--set`
/// overrides applied).
pub fn validate_tree_with(
    tree: toml::Table,
    nranks: usize,
    local: usize,
    memory: Option<f64>,
    base_dir: &Path,
) -> Result<Setup, RunError> {
    let cfg = Config::from_tree(tree)?;
    check_memory_against(&cfg, nranks, local, memory, base_dir)?;
    Setup::new(cfg, nranks, base_dir)
}

#[cfg(test)]
mod tests {
    use super::*;

    const BASE: &str = r#"
        [problem]
        name = "sod"
        [domain]
        n = [64]
        lo = [0.0]
        hi = [1.0]
        boundary = ["outflow"]
        [time]
        t_end = 0.2
        [fluids.gas]
        kind = "adiabatic"
        gamma = 1.4
    "#;

    /// `BASE` with `--set` overrides, one per line.
    fn with(extra: &str) -> String {
        with_sets(&extra.lines().collect::<Vec<_>>())
    }

    fn with_sets(sets: &[&str]) -> String {
        let mut t: toml::Table = BASE.parse().unwrap();
        for kv in sets.iter().map(|s| s.trim()).filter(|l| !l.is_empty()) {
            crate::config::apply_override(&mut t, kv).unwrap();
        }
        toml::to_string(&t).unwrap()
    }

    fn err(extra: &str) -> String {
        match validate_text_with(&with_sets(&[extra]), 1, 1, Some(1e9), Path::new("")) {
            Ok(_) => panic!("{extra}: accepted"),
            Err(RunError::Input(m)) => m,
            Err(e) => panic!("{extra}: not an input error: {e}"),
        }
    }

    #[test]
    fn base_is_valid() {
        validate_text_with(BASE, 1, 1, Some(1e9), Path::new("")).unwrap();
        validate_text(BASE, 2).unwrap();
    }

    #[test]
    fn numbers_are_finite_and_bounded() {
        for (kv, frag) in [
            ("problem.v_l=nan", "problem.v_l = NaN: not a finite number"),
            ("problem.x0=inf", "problem.x0 = inf: not a finite number"),
            ("problem.v_r=-inf", "problem.v_r = -inf: not a finite number"),
            ("time.t_end=1e308", "time.t_end = 1e308: too large"),
            ("domain.lo=[-1e101]", "domain.lo[0] = -1e101: too large"),
            (
                "fluids.gas.density_floor=1e-300",
                "fluids.gas.density_floor = 1e-300: too small",
            ),
            ("output.dt=5e-324", "output.dt = 5e-324: too small"),
        ] {
            let e = err(kv);
            assert!(e.contains(frag), "{kv}: {e}");
        }
        // Zero and ordinary numbers pass.
        let ok = with("problem.v_l=0.0\nproblem.v_r=-1e99\nfluids.gas.density_floor=1e-99");
        validate_text_with(&ok, 1, 1, Some(1e9), Path::new("")).unwrap();
    }

    #[test]
    fn names_stay_inside_the_output_folder() {
        for name in [
            "../x", "a/b", "a\\b", "a..b", ".hidden", "a\u{0}b", "a\nb", "a:b", "a<b", "",
        ] {
            let kv = format!("output.name={}", toml::Value::String(name.into()));
            let e = err(&kv);
            assert!(e.starts_with("output.name = "), "{name:?}: {e}");
        }
        let e = err(&format!("output.name=\"{}\"", "x".repeat(201)));
        assert!(e.contains("longer than 200 bytes"), "{e}");
        let e = err("problem.name=\"../sod\"");
        assert!(e.starts_with("problem.name = '../sod'"), "{e}");
        let e = err("output.dir=\"out\\u0000x\"");
        assert!(e.starts_with("output.dir = "), "{e}");
        // A literal '~' or '$HOME' folder is fine (taken as given).
        validate_text_with(
            &with("output.dir=\"~/$HOME/out\"\noutput.name=\"run-1.a_b\""),
            1,
            1,
            Some(1e9),
            Path::new(""),
        )
        .unwrap();
    }

    #[test]
    fn memory_estimate_and_refusal() {
        let t = with("domain.n=[1024]\ndomain.blocks=[4]");
        let cfg = Config::from_tree(parse_text(&t, "t").unwrap()).unwrap();
        let need = memory_need(&cfg, 2, Path::new("")).unwrap();
        // 2 blocks of 256 + 8 ghost cells, 5 variables.
        assert_eq!(need.grid, 2.0 * 264.0 * 5.0 * 8.0);
        assert_eq!(need.nvar, 5);
        assert!(need.total > 2.0 * need.grid);
        let e = match check_memory_against(&cfg, 2, 2, Some(1e6), Path::new("")) {
            Err(RunError::Input(m)) => m,
            other => panic!("{other:?}"),
        };
        assert!(
            e.starts_with("domain.n = [1024]") && e.contains("per rank") && e.contains("in total on 2 ranks"),
            "{e}"
        );
        assert!(e.contains("which has 976.6 KiB"), "{e}");
        check_memory_against(&cfg, 2, 2, Some(1e9), Path::new("")).unwrap();
        // Particles: a random set too large for the memory.
        let text = r#"
            [problem]
            name = "dust_sine"
            [domain]
            n = [64]
            lo = [0.0]
            hi = [1.0]
            boundary = ["periodic"]
            [time]
            t_end = 0.2
            [particles.init]
            kind = "random"
            count = 100000000
        "#;
        let e = match validate_text_with(text, 1, 1, Some(4e9), Path::new("")) {
            Err(RunError::Input(m)) => m,
            Err(e) => panic!("{e}"),
            Ok(_) => panic!("accepted"),
        };
        assert!(e.starts_with("particles.init.count = 100000000"), "{e}");
    }

    #[test]
    fn device_as_particle_file_is_refused() {
        let t = with("particles.init.kind=\"file\"\nparticles.init.file=\"/dev/zero\"");
        let cfg = Config::from_tree(parse_text(&t, "t").unwrap()).unwrap();
        let e = memory_need(&cfg, 1, Path::new("")).unwrap_err().to_string();
        assert!(
            e.contains("particles.init.file = '/dev/zero': not a regular file"),
            "{e}"
        );
    }
}
