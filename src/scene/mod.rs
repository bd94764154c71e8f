//! A scene: the problem file resolved into what a run starts from, before anything runs or
//! is written — the grid, the blocks and their owners, the fluids and their variable layout,
//! the initial condition and the initial particles — checked against the limits of the
//! machine. This is also what `piernik-mpi --check` prints.
//!
//! No MPI and no files written here: the ranks each resolve the same scene.

pub mod memory;
mod particle_file;
#[cfg(test)]
mod tests;

use std::path::Path;

use crate::config::limits;
use crate::config::{Config, FluidKind};
use crate::error::RunError;
use crate::fluid::{Fluids, Solver};
use crate::mesh::{Decomposition, Domain};
use crate::particles::Particle;
use crate::problems::{self, Problem};

/// Everything a scene resolves to before anything runs (also what `--check` prints).
pub struct Setup {
    /// The scene.
    pub cfg: Config,
    /// The grid.
    pub dom: Domain,
    /// Blocks and owners.
    pub dec: Decomposition,
    /// Fluids and variable layout.
    pub fluids: Fluids,
    /// The initial condition.
    pub problem: Box<dyn Problem>,
    /// The initial particles of the whole domain (empty without `[particles]`).
    pub particles: Vec<Particle>,
}

impl Setup {
    /// Whether the ionized fluid and the field take the unsplit step
    /// ([`Config::unsplit_mhd`]).
    pub fn unsplit_mhd(&self) -> bool {
        self.cfg.unsplit_mhd()
    }

    /// Resolves and checks a scene for `nranks` ranks; relative file names in the scene are
    /// taken from `base_dir` (the problem file's folder). No file is written.
    pub fn new(cfg: Config, nranks: usize, base_dir: &Path) -> Result<Setup, RunError> {
        let dom = Domain::from_config(&cfg);
        let dec = Decomposition::new(&dom, cfg.domain.blocks.as_deref(), nranks)?;
        let fluids = Fluids::from_config(&cfg);
        let problem = problems::create(&cfg, &fluids, &dom)?;
        let mut particles = Vec::new();
        if let Some(pc) = &cfg.particles {
            if pc.sticking.mode == crate::config::StickingMode::Radius {
                let st = crate::particles::sticking::Sticking::new(
                    &dom,
                    crate::particles::sticking::sticking_radius(&dom, pc),
                );
                for d in (0..3).filter(|&d| dom.active[d]) {
                    let wraps = dom.bc[d][0] == crate::mesh::Boundary::Periodic;
                    if (dec.nb[d] > 1 || wraps) && st.halo[d] > dec.bsize[d] as i64 {
                        return crate::error::input_err(format!(
                            "particles.sticking.radius = {}: the neighbour search needs blocks at least {} cells wide \
                             (2 radii + 1 cell) along dimension {d}, but they are {}; use fewer blocks \
                             (domain.blocks) or ranks, or a smaller radius",
                            st.r, st.halo[d], dec.bsize[d]
                        ));
                    }
                }
            }
            particles = crate::particles::init::initial_particles(&pc.init, &dom, base_dir, particle_file::read)?;
            problem.init_particles(&dom, &mut particles)?;
        }
        Ok(Setup {
            particles,
            cfg,
            dom,
            dec,
            fluids,
            problem,
        })
    }

    /// A human-readable description of the resolved set-up.
    pub fn describe(&self) -> String {
        let d = &self.dom;
        let nd = d.ndim;
        let mut s = String::new();
        s += &format!("problem      {}\n", self.cfg.problem.name);
        if !self.cfg.problem.params.is_empty() {
            s += &format!("  parameters {}\n", toml::Value::Table(self.cfg.problem.params.clone()));
        }
        s += &format!(
            "domain       n = {:?}, lo = {:?}, hi = {:?}\n",
            &d.n[..nd],
            &d.lo[..nd],
            &d.hi[..nd]
        );
        s += &format!("  dx         {:?}\n", &d.dx[..nd]);
        s += &format!(
            "  boundary   {}\n",
            (0..nd)
                .map(|i| format!("{:?}/{:?}", d.bc[i][0], d.bc[i][1]).to_lowercase())
                .collect::<Vec<_>>()
                .join(", ")
        );
        s += &format!(
            "blocks       {:?} of {:?} cells ({} blocks, {} ghost cells per side)\n",
            &self.dec.nb[..nd],
            &self.dec.bsize[..nd],
            self.dec.blocks.len(),
            crate::mesh::NG
        );
        // Cells and initial particles per block and per rank, and the slowest rank's share of
        // each over the mean.
        let (dec, nr) = (&self.dec, self.dec.nranks);
        let cells_b: Vec<f64> = dec
            .blocks
            .iter()
            .map(|g| g.n.iter().product::<usize>() as f64)
            .collect();
        let mut parts_b = vec![0.0; dec.blocks.len()];
        for p in &self.particles {
            parts_b[crate::particles::push::owner_block(d, dec, p.x)] += 1.0;
        }
        let per_rank = |v: &[f64], r: usize| -> f64 { (0..v.len()).filter(|&b| dec.owner[b] == r).map(|b| v[b]).sum() };
        for r in 0..nr {
            let lb = dec.local_blocks(r);
            let np = if self.cfg.particles.is_some() {
                format!(", {} particles", per_rank(&parts_b, r))
            } else {
                String::new()
            };
            s += &format!(
                "  rank {r:<5} blocks {} ({}), {} cells{np}\n",
                id_ranges(&lb),
                lb.len(),
                per_rank(&cells_b, r)
            );
        }
        let ratio = |v: &[f64]| crate::mesh::balance::imbalance(&dec.owner, v, nr);
        let every = self.cfg.balance_every();
        s += &format!(
            "  load       slowest rank over mean: cells {:.3}{}; balance {}\n",
            ratio(&cells_b),
            if self.cfg.particles.is_some() {
                format!(", initial particles {:.3}", ratio(&parts_b))
            } else {
                String::new()
            },
            if every == 0 || nr == 1 {
                "off".to_string()
            } else {
                format!(
                    "checked every {every} steps, blocks move above {:.3}",
                    1.0 + self.cfg.balance_tolerance()
                )
            }
        );
        s += &format!(
            "time         t_end = {}, cfl = {}, max_steps = {}\n",
            self.cfg.time.t_end,
            self.cfg.time.cfl,
            if self.cfg.time.max_steps == u64::MAX {
                "none".to_string()
            } else {
                self.cfg.time.max_steps.to_string()
            }
        );
        let sc = &self.cfg.scheme;
        s += &format!(
            "scheme       flux = {}, limiter = {}\n",
            sc.flux.name(),
            sc.limiter().name()
        );
        if self.fluids.list.iter().any(|f| f.solver == Solver::Hllc) {
            s += "  gas        MUSCL-Hancock sweeps with the HLLC flux, PLM of the primitive variables (scheme.flux = \"hllc\")\n";
        }
        if self.fluids.list.iter().any(|f| f.solver == Solver::Hlld) {
            s += "  ionized    unsplit VL2 step with the HLLD flux and upwind corner EMFs (mhd.flux = \"hlld\")
";
        }
        for f in &self.fluids.list {
            s += &format!("fluid        {} ({:?}", f.name, f.kind);
            match f.kind {
                FluidKind::Adiabatic | FluidKind::Ionized => s += &format!(", gamma = {}", f.gamma),
                FluidKind::Isothermal => s += &format!(", c_s = {}", f.cs_iso),
                FluidKind::Dust => {}
            }
            s += &format!(
                ", floors rho {} p {}, freezing_smooth {})\n",
                f.density_floor, f.pressure_floor, f.freezing_smooth
            );
        }
        if let Some(u) = &self.cfg.units {
            s += &format!(
                "units        length {:e} cm, mass {:e} g, time {:e} s, mu = {} (velocity {:e} cm/s, density {:e} g/cm^3, mu m_H = {:e} code mass)\n",
                u.length_cm,
                u.mass_g,
                u.time_s,
                u.mu,
                u.velocity_cms(),
                u.density_gcc(),
                u.mu_mh()
            );
        }
        if let Some(sb) = &self.cfg.shearing_box {
            let fr = crate::disk::Frame::from_config(sb);
            s += &format!(
                "shearing box omega = {}, q = {}, kappa = {}, eta_vk = {}, vertical gravity {}; velocities relative to the shear flow -q omega x\n",
                sb.omega,
                sb.q,
                fr.kappa(),
                sb.eta_vk,
                if sb.vertical_gravity { "on" } else { "off" }
            );
            if let Some(ts) = self.cfg.particles.as_ref().and_then(|p| p.stopping_time) {
                s += &format!("  t_s        {ts} (tau_s = Omega t_s = {})\n", ts * sb.omega);
            }
        }
        if let Some(c) = self.cfg.particles.as_ref().map(|p| &p.coagulation) {
            if let Some(k) = c.kernel.filter(|_| c.mode == crate::config::CoagMode::MonteCarlo) {
                s += &format!("coagulation  Monte Carlo, kernel = {}, seed = {}", k.name(), c.seed);
                if let Some(k0) = c.k0 {
                    s += &format!(", k0 = {k0:e}");
                }
                if let Some(d) = c.dm_max {
                    s += &format!(", dm_max = {d}");
                }
                if let Some(rho) = c.material_density {
                    s += &format!(", material density {rho:e}");
                }
                if k == crate::config::CoagKernel::Physical {
                    s += &format!(
                        ", v_frag = {}, alpha = {}, omega = {}, monomer mass {}, erosion above mass ratio {}, Brownian {}",
                        c.v_frag.map_or("none (every collision sticks)".into(), |v| format!("{v:e}")),
                        c.alpha.unwrap_or(0.0),
                        c.omega.map_or("-".into(), |v| format!("{v:e}")),
                        c.monomer().map_or("-".into(), |v| format!("{v:e}")),
                        c.erosion_mass_ratio,
                        if c.brownian { "on" } else { "off" }
                    );
                }
                s += "\n";
            }
        }
        let o = &self.cfg.output;
        s += &format!(
            "output       dir = {}, name = {}, dt = {}, every = {}\n",
            o.dir.display(),
            o.base_name(&self.cfg.problem.name),
            o.dt.map(|x| x.to_string()).unwrap_or("-".into()),
            o.every.map(|x| x.to_string()).unwrap_or("-".into())
        );
        s
    }
}

/// The path `piernik-mpi --check` takes for a problem file's `text` on `nranks` ranks,
/// without MPI and without writing anything: parse, build and check the scene
/// ([`Config::from_tree`]), check its memory against this machine ([`memory::check_memory`]) and
/// resolve the set-up ([`Setup::new`]). Relative file names are taken from the current
/// folder.
pub fn validate_text(text: &str, nranks: usize) -> Result<Setup, RunError> {
    validate_text_with(
        text,
        nranks,
        memory::local_ranks(nranks),
        memory::machine_memory(),
        Path::new(""),
    )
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
    validate_tree_with(limits::parse_text(text, "<text>")?, nranks, local, memory, base_dir)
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
    memory::check_memory_against(&cfg, nranks, local, memory, base_dir)?;
    Setup::new(cfg, nranks, base_dir)
}

/// Increasing ids as runs, "0..=3, 8, 10..=11".
fn id_ranges(ids: &[usize]) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut i = 0;
    while i < ids.len() {
        let mut j = i;
        while j + 1 < ids.len() && ids[j + 1] == ids[j] + 1 {
            j += 1;
        }
        out.push(if j > i {
            format!("{}..={}", ids[i], ids[j])
        } else {
            ids[i].to_string()
        });
        i = j + 1;
    }
    out.join(", ")
}
