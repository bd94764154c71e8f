//! Checkpoints (restart files): the exact state of a run, written collectively and
//! atomically, and read back on any number of ranks.
//!
//! A checkpoint `DIR/<name>_NNNN.res` is an HDF5 file holding
//! - root attributes `time` (f64), `step` (u64), `format`, `problem`, `nranks` (of the writer),
//!   `dt_last` (the last step's dt), and the run's counters (`counters`, `total0`, `floors`,
//!   `vmax`): output and checkpoint numbering, the totals at the start of the whole run, the
//!   floors, particles lost and merged, collision rounds, steps redone;
//! - `/identity`: the scene's physics as TOML text (the problem file without `[time]`,
//!   `[output]`, `[scheme]` and `domain.blocks`), compared on restart;
//! - `/output_times`: the simulated times of the outputs written so far (for the XDMF index
//!   and the numbering of the next ones);
//! - `/output_particles`: the particle count of each of those outputs (i64, -1: no particles),
//!   for the XDMF index (a checkpoint without it gives an index without the particles of
//!   the outputs before the restart);
//! - `/state/var_NN`: every state variable of the scheme (conserved fluid variables, then the
//!   face-centred magnetic field) over the whole domain, shape (nz, ny, nx), each rank writing
//!   its blocks' interiors — so the file does not depend on the decomposition;
//! - `/particles/*`: the particles as in the outputs, in the writer's order.
//!
//! Ghost cells are not stored: a continued run fills them from the interiors, as every step
//! does before it reads them, so its steps are the same to the last bit. The runs have no
//! random-number stream after the initial conditions, so there is no generator state.

use std::path::{Path, PathBuf};
use std::time::Instant;

use mpi::collective::SystemOperation;
use mpi::traits::*;

use super::Sim;
use crate::error::RunError;
use crate::output::h5par::{self, BoxData, BoxDataMut, ParFile};
use crate::output::{self, xdmf};
use crate::particles::push::owner_block;
use crate::particles::Particle;

/// The `format` attribute of a checkpoint.
pub const FORMAT: &str = "piernik-mpi checkpoint 1";

/// Number of state variables a checkpoint holds (the MHD scratch variable is not state).
fn state_vars(sim: &Sim) -> usize {
    match sim.setup.fluids.mhd {
        Some(bv) => bv + 3,
        None => sim.setup.fluids.nvar,
    }
}

/// The scene's identity as TOML text.
pub fn identity_text(id: &toml::Table) -> String {
    toml::to_string(id).unwrap_or_default()
}

/// The first key path where two TOML trees differ, as `a.b.c` (None: equal).
fn first_difference(a: &toml::Table, b: &toml::Table, prefix: &str) -> Option<String> {
    let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
    keys.sort();
    keys.dedup();
    for k in keys {
        let path = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match (a.get(k), b.get(k)) {
            (Some(toml::Value::Table(x)), Some(toml::Value::Table(y))) => {
                if let Some(p) = first_difference(x, y, &path) {
                    return Some(p);
                }
            }
            (x, y) if x == y => {}
            _ => return Some(path),
        }
    }
    None
}

/// Whether `path` starts (after a user block of 512 · 2^k bytes, if any) with the HDF5
/// signature: checked before the file is handed to MPI-IO, which must not see other files.
fn has_hdf5_signature(path: &Path) -> bool {
    use std::io::{Read, Seek, SeekFrom};
    const SIG: [u8; 8] = [0x89, b'H', b'D', b'F', b'\r', b'\n', 0x1a, b'\n'];
    let Ok(mut f) = std::fs::File::open(path) else {
        return false;
    };
    let len = f.metadata().map(|m| m.len()).unwrap_or(0);
    let mut off = 0u64;
    while off + 8 <= len {
        let mut b = [0u8; 8];
        if f.seek(SeekFrom::Start(off)).is_err() || f.read_exact(&mut b).is_err() {
            return false;
        }
        if b == SIG {
            return true;
        }
        off = if off == 0 { 512 } else { 2 * off };
    }
    false
}

/// SplitMix64's finaliser: a well-mixed 64-bit hash of `x`.
fn mix(mut x: u64) -> u64 {
    x = (x ^ (x >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94d049bb133111eb);
    x ^ (x >> 31)
}

/// This rank's share of the checksum of state variable `v`: a wrapping sum over the interior
/// cells of the hashes of (value bits, global cell index, variable), so the total over ranks
/// does not depend on the decomposition, and a changed, moved or missing value changes it.
fn field_checksum(sim: &Sim, v: usize) -> u64 {
    let dom = &sim.setup.dom;
    let mut h = 0u64;
    for b in &sim.blocks {
        let g = &b.geom;
        let u = b.var(v);
        b.for_interior(|i, j, k, c| {
            let gi =
                (g.off[0] + i - g.ng[0]) + dom.n[0] * ((g.off[1] + j - g.ng[1]) + dom.n[1] * (g.off[2] + k - g.ng[2]));
            h = h.wrapping_add(mix(u[c].to_bits() ^ mix(gi as u64 ^ ((v as u64) << 48))));
        });
    }
    h
}

/// The checksum of a set of particles (order-independent).
fn particle_checksum(ps: impl Iterator<Item = Particle>) -> u64 {
    let mut h = 0u64;
    for p in ps {
        let mut x = mix(p.id);
        for w in [
            p.mass,
            p.x[0],
            p.x[1],
            p.x[2],
            p.v[0],
            p.v[1],
            p.v[2],
            p.rg,
            p.grain_mass,
        ] {
            x = mix(x ^ w.to_bits());
        }
        h = h.wrapping_add(mix(x ^ p.monomers));
    }
    h
}

/// The checksums of a state: one per state variable, then the particles (sums over ranks).
fn checksums(sim: &Sim) -> Vec<u64> {
    let mut local: Vec<u64> = (0..state_vars(sim)).map(|v| field_checksum(sim, v)).collect();
    local.push(sim.parts.as_ref().map_or(0, |ps| {
        particle_checksum(ps.blocks.iter().flat_map(|p| (0..p.len()).map(move |i| p.get(i))))
    }));
    let mut global = vec![0u64; local.len()];
    sim.comm
        .all_reduce_into(&local[..], &mut global[..], SystemOperation::sum());
    global
}

impl<'c> Sim<'c> {
    /// The path of the next checkpoint.
    pub fn next_checkpoint_path(&self) -> PathBuf {
        self.out_dir
            .join(format!("{}_{:04}.res", self.base, self.run.checkpoints))
    }

    /// Writes the next numbered checkpoint of the current state, collectively and
    /// atomically (the previous checkpoints stay as they are), and returns its path.
    pub fn write_checkpoint(&mut self) -> Result<PathBuf, RunError> {
        let t0 = Instant::now();
        let path = self.next_checkpoint_path();
        // The counters of the whole run (sums over ranks).
        let nf = self.setup.fluids.list.len();
        let mut local: Vec<u64> = self.floors.iter().flat_map(|f| [f.density, f.pressure]).collect();
        let (lost, merges) = self.parts.as_ref().map_or((0, 0), |p| (p.lost, p.merges));
        local.extend_from_slice(&[lost, merges]);
        let mut global = vec![0u64; local.len()];
        self.comm
            .all_reduce_into(&local[..], &mut global[..], SystemOperation::sum());
        let sums = checksums(self);
        let res = output::write_atomic(self.comm, &path, |tmp| {
            let ctx = |e: hdf5::Error| RunError::Other(format!("writing checkpoint '{}': {e}", tmp.display()));
            let f = ParFile::create(self.comm, tmp).map_err(ctx)?;
            let root = f.file().as_group().map_err(ctx)?;
            h5par::attr_f64(&root, "time", self.t).map_err(ctx)?;
            h5par::attr_u64(&root, "step", self.step).map_err(ctx)?;
            h5par::attr_str(&root, "format", FORMAT).map_err(ctx)?;
            h5par::attr_str(&root, "problem", &self.setup.cfg.problem.name).map_err(ctx)?;
            h5par::attr_u64(&root, "nranks", self.setup.dec.nranks as u64).map_err(ctx)?;
            h5par::attr_f64(&root, "dt_last", self.run.dt_last).map_err(ctx)?;
            let r = &self.run;
            let stick_rounds = self.parts.as_ref().map_or(0, |p| p.stick_rounds);
            let counters = [
                r.next_out_k,
                r.last_output_step,
                r.next_ck_k,
                r.checkpoints + 1,
                r.retries,
                global[2 * nf],
                global[2 * nf + 1],
                stick_rounds,
            ];
            let counters: Vec<i64> = counters.iter().map(|&c| c as i64).collect();
            h5par::attr_i64_array(&root, "counters", &counters).map_err(ctx)?;
            let sums: Vec<i64> = sums.iter().map(|&c| c as i64).collect();
            h5par::attr_i64_array(&root, "checksums", &sums).map_err(ctx)?;
            h5par::attr_f64_array(&root, "total0", &r.total0).map_err(ctx)?;
            let floors: Vec<i64> = global[..2 * nf].iter().map(|&c| c as i64).collect();
            if nf > 0 {
                h5par::attr_i64_array(&root, "floors", &floors).map_err(ctx)?;
                h5par::attr_f64_array(&root, "vmax", &self.vmax).map_err(ctx)?;
            }
            let id = identity_text(&self.setup.cfg.identity);
            f.write_small(&root, "identity", &[id.len()], id.as_bytes())
                .map_err(ctx)?;
            let times: Vec<f64> = self.outputs.iter().map(|e| e.time).collect();
            f.write_small(&root, "output_times", &[times.len()], &times)
                .map_err(ctx)?;
            let counts: Vec<i64> = self
                .outputs
                .iter()
                .map(|e| e.particles.map_or(-1, |n| n as i64))
                .collect();
            f.write_small(&root, "output_particles", &[counts.len()], &counts)
                .map_err(ctx)?;
            let dom = &self.setup.dom;
            let shape = [dom.n[2], dom.n[1], dom.n[0]];
            let state = f.file().create_group("state").map_err(ctx)?;
            let n_int: usize = self.blocks.first().map_or(0, |b| b.geom.n.iter().product());
            let mut bufs: Vec<Vec<f64>> = self.blocks.iter().map(|_| vec![0.0; n_int]).collect();
            for v in 0..state_vars(self) {
                for (b, buf) in self.blocks.iter().zip(bufs.iter_mut()) {
                    let u = b.var(v);
                    let mut o = 0;
                    b.for_interior(|_, _, _, c| {
                        buf[o] = u[c];
                        o += 1;
                    });
                }
                let boxes: Vec<BoxData> = self
                    .blocks
                    .iter()
                    .zip(bufs.iter())
                    .map(|(b, buf)| BoxData {
                        offset: [b.geom.off[2], b.geom.off[1], b.geom.off[0]],
                        dims: [b.geom.n[2], b.geom.n[1], b.geom.n[0]],
                        data: buf,
                    })
                    .collect();
                f.write_boxes_f64(&state, &format!("var_{v:02}"), shape, &boxes)
                    .map_err(ctx)?;
            }
            if let Some(ps) = &self.parts {
                let g = f.file().create_group("particles").map_err(ctx)?;
                output::write_particles(&f, &g, &ps.blocks, ps.par.grain_size()).map_err(ctx)?;
            }
            drop(state);
            drop(root);
            f.close().map_err(ctx)
        });
        self.io_s += t0.elapsed().as_secs_f64();
        res?;
        self.run.checkpoints += 1;
        self.run.checkpoints_step = Some(self.step);
        Ok(path)
    }

    /// Replaces the initial state by the state of checkpoint `path`, written by a run of the
    /// same scene on any number of ranks and blocks. A file that is missing, unreadable, not
    /// a checkpoint or of another scene is bad input (exit 2), reported the same on every
    /// rank; nothing has been written then.
    pub fn load_checkpoint(&mut self, path: &Path) -> Result<(), RunError> {
        let bad = |what: String| {
            RunError::Input(format!(
                "--restart {}: {what}; give a checkpoint (<name>_NNNN.res) written by piernik-mpi for this problem",
                path.display()
            ))
        };
        if !path.is_file() {
            return Err(bad("no such file".into()));
        }
        if !has_hdf5_signature(path) {
            return Err(bad("not a readable HDF5 file (no HDF5 signature)".into()));
        }
        let f = ParFile::open(self.comm, path).map_err(|e| bad(format!("not a readable HDF5 file ({e})")))?;
        let file = f.file();
        let attr_str = |name: &str| -> Option<String> {
            file.attr(name)
                .ok()?
                .read_scalar::<hdf5::types::FixedAscii<256>>()
                .ok()
                .map(|s| s.as_str().to_string())
        };
        let fmt = attr_str("format").ok_or_else(|| bad("not a checkpoint (no 'format' attribute)".into()))?;
        if fmt != FORMAT {
            return Err(bad(format!("format '{fmt}', this version reads '{FORMAT}'")));
        }
        let scalar_f64 = |name: &str| file.attr(name).and_then(|a| a.read_scalar::<f64>());
        let scalar_u64 = |name: &str| file.attr(name).and_then(|a| a.read_scalar::<u64>());
        let raw_i64 = |name: &str| file.attr(name).and_then(|a| a.read_raw::<i64>());
        let broken = |what: &str, e: hdf5::Error| bad(format!("damaged checkpoint: {what}: {e}"));
        let id_bytes = file
            .dataset("identity")
            .and_then(|d| d.read_raw::<u8>())
            .map_err(|e| broken("identity", e))?;
        let theirs: toml::Table = std::str::from_utf8(&id_bytes)
            .ok()
            .and_then(|s| toml::from_str(s).ok())
            .ok_or_else(|| bad("damaged checkpoint: unreadable identity".into()))?;
        if let Some(key) = first_difference(&self.setup.cfg.identity, &theirs, "") {
            let show = |t: &toml::Table| {
                let mut v: Option<&toml::Value> = None;
                let mut cur = t;
                for part in key.split('.') {
                    v = cur.get(part);
                    match v {
                        Some(toml::Value::Table(t2)) => cur = t2,
                        _ => break,
                    }
                }
                v.map_or("(absent)".to_string(), |v| v.to_string())
            };
            return Err(bad(format!(
                "it was written for another scene: '{key}' is {} there and {} in the problem file (a continued run may change only [time], [output], [scheme] and domain.blocks)",
                show(&theirs),
                show(&self.setup.cfg.identity)
            )));
        }
        let t = scalar_f64("time").map_err(|e| broken("time", e))?;
        let step = scalar_u64("step").map_err(|e| broken("step", e))?;
        let dt_last = scalar_f64("dt_last").map_err(|e| broken("dt_last", e))?;
        let counters = raw_i64("counters").map_err(|e| broken("counters", e))?;
        let sums = raw_i64("checksums").map_err(|e| broken("checksums", e))?;
        let total0 = file
            .attr("total0")
            .and_then(|a| a.read_raw::<f64>())
            .map_err(|e| broken("total0", e))?;
        let nf = self.setup.fluids.list.len();
        let (floors, vmax) = if nf > 0 {
            (
                raw_i64("floors").map_err(|e| broken("floors", e))?,
                file.attr("vmax")
                    .and_then(|a| a.read_raw::<f64>())
                    .map_err(|e| broken("vmax", e))?,
            )
        } else {
            (Vec::new(), Vec::new())
        };
        let times = file
            .dataset("output_times")
            .and_then(|d| d.read_raw::<f64>())
            .map_err(|e| broken("output_times", e))?;
        let counts = if file.link_exists("output_particles") {
            file.dataset("output_particles")
                .and_then(|d| d.read_raw::<i64>())
                .map_err(|e| broken("output_particles", e))?
        } else {
            vec![-1; times.len()]
        };
        if counts.len() != times.len() {
            return Err(bad(
                "damaged checkpoint: output_particles and output_times differ in length".into(),
            ));
        }
        if counters.len() != 8
            || total0.len() != 5
            || floors.len() != 2 * nf
            || vmax.len() != nf
            || !t.is_finite()
            || counters.iter().any(|&c| c < 0)
            || sums.len() != state_vars(self) + 1
        {
            return Err(bad("damaged checkpoint: counters of the wrong size or sign".into()));
        }
        // The fields, every rank its blocks.
        let n_int: usize = self.blocks.first().map_or(0, |b| b.geom.n.iter().product());
        let mut bufs: Vec<Vec<f64>> = self.blocks.iter().map(|_| vec![0.0; n_int]).collect();
        for v in 0..state_vars(self) {
            let mut boxes: Vec<BoxDataMut> = self
                .blocks
                .iter()
                .zip(bufs.iter_mut())
                .map(|(b, buf)| BoxDataMut {
                    offset: [b.geom.off[2], b.geom.off[1], b.geom.off[0]],
                    dims: [b.geom.n[2], b.geom.n[1], b.geom.n[0]],
                    data: buf,
                })
                .collect();
            f.read_boxes_f64(&format!("/state/var_{v:02}"), &mut boxes)
                .map_err(|e| broken(&format!("state variable {v}"), e))?;
            for (b, buf) in self.blocks.iter_mut().zip(bufs.iter()) {
                let mut o = 0;
                let len = b.geom.len;
                let g = b.geom.clone();
                let u = &mut b.u[v * len..(v + 1) * len];
                for k in g.ng[2]..g.ng[2] + g.n[2] {
                    for j in g.ng[1]..g.ng[1] + g.n[1] {
                        let a = g.idx(g.ng[0], j, k);
                        u[a..a + g.n[0]].copy_from_slice(&buf[o..o + g.n[0]]);
                        o += g.n[0];
                    }
                }
            }
        }
        // The particles: every rank reads them all and keeps those of its blocks.
        if let Some(ps) = self.parts.as_mut() {
            let n = file
                .dataset("particles/id")
                .map(|d| d.size())
                .map_err(|e| broken("particles", e))?;
            let rd = |name: &str| {
                f.read_range::<f64>(&format!("/particles/{name}"), 0, n)
                    .map_err(|e| broken(name, e))
            };
            let rdu = |name: &str| {
                f.read_range::<u64>(&format!("/particles/{name}"), 0, n)
                    .map_err(|e| broken(name, e))
            };
            let (id, mass, mono, rg) = (rdu("id")?, rd("mass")?, rdu("monomers")?, rd("gyration_radius")?);
            let x = [rd("x")?, rd("y")?, rd("z")?];
            let v = [rd("vx")?, rd("vy")?, rd("vz")?];
            // A checkpoint of a version without swarms holds single bodies.
            let grain = if file.dataset("particles/grain_mass").is_ok() {
                rd("grain_mass")?
            } else {
                mass.clone()
            };
            for p in ps.blocks.iter_mut() {
                p.truncate(0);
            }
            let (dom, dec) = (&self.setup.dom, &self.setup.dec);
            for i in 0..n {
                let p = Particle {
                    id: id[i],
                    mass: mass[i],
                    x: [x[0][i], x[1][i], x[2][i]],
                    v: [v[0][i], v[1][i], v[2][i]],
                    monomers: mono[i],
                    rg: rg[i],
                    grain_mass: grain[i],
                };
                let b = owner_block(dom, dec, p.x);
                if dec.owner[b] == self.rank {
                    ps.blocks[dec.local_index[b]].push(&p);
                }
            }
            ps.lost = if self.rank == 0 { counters[5] as u64 } else { 0 };
            ps.merges = if self.rank == 0 { counters[6] as u64 } else { 0 };
            ps.stick_rounds = counters[7] as u64;
        }
        drop(f);
        // Every value as written: the checksums of the loaded state.
        // (Each particle was kept by one rank, so the sum over ranks is the file's.)
        let got = checksums(self);
        if let Some(v) = (0..got.len()).find(|&v| got[v] != sums[v] as u64) {
            let what = if v == state_vars(self) {
                "the particles".to_string()
            } else {
                format!("state variable {v}")
            };
            return Err(bad(format!(
                "damaged checkpoint: {what} does not match its checksum (the file was changed or corrupted after it was written)"
            )));
        }
        self.t = t;
        self.step = step;
        let c = |i: usize| counters[i] as u64;
        self.run = super::RunState {
            next_out_k: c(0),
            last_output_step: c(1),
            next_ck_k: c(2),
            checkpoints: c(3),
            retries: c(4),
            total0: [total0[0], total0[1], total0[2], total0[3], total0[4]],
            dt_last,
            restarted: true,
            // The state is that checkpoint: the end of a run that reaches t_end at once does
            // not write it again.
            checkpoints_step: Some(step),
            startup_s: 0.0,
        };
        for (i, fc) in self.floors.iter_mut().enumerate() {
            let own = self.rank == 0;
            fc.density = if own { floors[2 * i] as u64 } else { 0 };
            fc.pressure = if own { floors[2 * i + 1] as u64 } else { 0 };
        }
        self.vmax.copy_from_slice(&vmax);
        self.outputs = times
            .iter()
            .zip(&counts)
            .enumerate()
            .map(|(k, (&time, &n))| xdmf::Entry {
                file: output::output_name(&self.base, k as u64),
                time,
                particles: u64::try_from(n).ok(),
            })
            .collect();
        Ok(())
    }
}
