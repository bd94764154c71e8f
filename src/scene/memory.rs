//! The memory a scene would need (fields with their ghost cells, scratch, particles; per
//! rank and in total), estimated before anything is allocated, and the refusal (exit 2) of a
//! scene whose ranks on this machine would need more than it has.

use std::path::{Path, PathBuf};

use crate::config::{Config, InitKind};
use crate::error::{input_err, RunError};
use crate::mesh::{Decomposition, Domain, NG};

/// Bytes of a particle in the initial global list every rank builds.
const PARTICLE_LIST_BYTES: f64 = 80.0;
/// Bytes of a particle on its rank: the structure-of-arrays record (10 words), the cached
/// gas velocity and stopping time (4 words), sort scratch and flags.
const PARTICLE_RANK_BYTES: f64 = 160.0;
/// Bytes of one block's geometry in the decomposition every rank holds.
const BLOCK_META_BYTES: f64 = 144.0;
/// The program, MPI's buffers and the sweep work arrays, per rank.
const BASE_BYTES: f64 = 64.0 * 1024.0 * 1024.0;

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
