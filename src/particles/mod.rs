//! Dust particles: per-block storage (structure of arrays), interpolation kernels, the
//! aerodynamic drag update and the kick-drift-kick leap-frog.
//!
//! Particles live on the same blocks as the grid. Each block keeps the particles whose
//! position lies inside it; after a drift, those that left are handed to the block that now
//! owns them (by the exchange layer, which sits above the particles and moves them between
//! blocks and ranks). A kernel layer: no MPI and no files (an initial set from a file is read
//! by the scene set-up); it imports the configuration, the mesh and the fluids.

pub mod backreaction;
pub mod coagulation;
pub mod drag;
pub mod init;
pub mod kernel;
pub mod kick_list;
pub mod push;
pub mod relvel;
pub mod rotating;
pub mod sticking;
#[cfg(test)]
mod tests_leapfrog;

pub use crate::config::{DragLaw, Kernel};

/// The global index of the grid cell that holds position `x` (x fastest; clamped into the
/// domain).
#[inline]
pub fn global_cell(dom: &crate::mesh::Domain, x: [f64; 3]) -> u64 {
    let mut key = 0u64;
    for d in (0..3).rev() {
        let c = if dom.active[d] {
            (((x[d] - dom.lo[d]) / dom.dx[d]).floor() as i64).clamp(0, dom.n[d] as i64 - 1) as u64
        } else {
            0
        };
        key = key * dom.n[d] as u64 + c;
    }
    key
}

/// How the radius of a particle's grains follows from what it carries (written as
/// `/particles/grain_size`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GrainSize {
    /// From the grain mass and this material density (growing grains).
    FromMass(f64),
    /// One radius for every grain (the Epstein drag's `particles.grain_size`).
    Fixed(f64),
    /// The scene gives no material density: not defined (NaN).
    Unknown,
}

impl GrainSize {
    /// The radius of a grain of mass `grain_mass`.
    #[inline]
    pub fn of(&self, grain_mass: f64) -> f64 {
        match *self {
            GrainSize::FromMass(rho_s) => coagulation::grain_radius(grain_mass, rho_s),
            GrainSize::Fixed(a) => a,
            GrainSize::Unknown => f64::NAN,
        }
    }
}

/// One particle as a record (for creation, migration and messages).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Particle {
    /// Unique, stable id.
    pub id: u64,
    /// Mass (density × volume units of the grid, unit extent in unused dimensions).
    pub mass: f64,
    /// Position.
    pub x: [f64; 3],
    /// Velocity.
    pub v: [f64; 3],
    /// Number of original particles it holds.
    pub monomers: u64,
    /// Radius of gyration of an aggregate: the mass-weighted rms distance of its monomers
    /// from its centre of mass, the monomers frozen where they touched (0 for one grain).
    pub rg: f64,
    /// Mass of one grain of the swarm the particle represents (Monte Carlo coagulation):
    /// the swarm holds mass / grain_mass grains. A particle that is one body (no
    /// coagulation) has grain_mass = mass.
    pub grain_mass: f64,
}

/// Number of f64 words of a particle record in messages (ids and counts bit-cast).
pub const RECORD: usize = 11;

impl Particle {
    /// The particle as message words (u64 fields bit-cast, so the round trip is exact).
    pub fn to_words(&self) -> [f64; RECORD] {
        [
            f64::from_bits(self.id),
            self.mass,
            self.x[0],
            self.x[1],
            self.x[2],
            self.v[0],
            self.v[1],
            self.v[2],
            f64::from_bits(self.monomers),
            self.rg,
            self.grain_mass,
        ]
    }

    /// The particle of message words written by [`Particle::to_words`].
    pub fn from_words(w: &[f64]) -> Particle {
        Particle {
            id: w[0].to_bits(),
            mass: w[1],
            x: [w[2], w[3], w[4]],
            v: [w[5], w[6], w[7]],
            monomers: w[8].to_bits(),
            rg: w[9],
            grain_mass: w[10],
        }
    }
}

/// The particles of one block, structure of arrays.
///
/// Besides the particle arrays it carries what the closing kick of a step learnt about its
/// particles ([`KickCache`]) and which particles the drift left inside the block
/// ([`Particles::stays`]). Both describe the particles exactly as they were when computed:
/// every method of `Particles` that adds, removes, reorders or moves particles forgets them.
/// Code that writes the public arrays directly (positions, velocities) or changes the gas
/// between the closing kick of a step and the opening kick of the next must call
/// [`Particles::invalidate`] on the block (a collision step that merges particles after the
/// closing kick needs nothing more than that call, or the mutating methods it uses).
#[derive(Debug, Clone, Default)]
pub struct Particles {
    /// Ids.
    pub id: Vec<u64>,
    /// Masses.
    pub mass: Vec<f64>,
    /// Positions, per component.
    pub x: [Vec<f64>; 3],
    /// Velocities, per component.
    pub v: [Vec<f64>; 3],
    /// Monomer counts.
    pub monomers: Vec<u64>,
    /// Radii of gyration of the aggregates.
    pub rg: Vec<f64>,
    /// Masses of one grain of each swarm ([`Particle::grain_mass`]).
    pub grain_mass: Vec<f64>,
    /// The gas at the particles and their speeds, from the last kick.
    pub(crate) cache: KickCache,
    /// Per particle, nonzero if the last drift left it inside the block (valid with
    /// `stays_valid`).
    stay: Vec<u8>,
    stays_valid: bool,
    /// The changes to the list since [`Particles::start_log`] (while `logging`), for
    /// [`Particles::undo_log`]; `log_broken` if a change that is not logged happened.
    log: Vec<Change>,
    log_perm: Vec<usize>,
    logging: bool,
    log_broken: bool,
    /// Scratch of [`Particles::sort_by_keys`].
    sort_f: Vec<f64>,
    sort_u: Vec<u64>,
    sort_count: Vec<usize>,
}

/// A logged change to a particle list: what [`Particles::undo_log`] takes back.
#[derive(Debug, Clone, Copy)]
enum Change {
    /// Particle `at` was removed by [`Particles::swap_remove`] (the last one moved there).
    Removed { at: usize, p: Particle },
    /// A particle was appended by [`Particles::push`].
    Pushed,
    /// The list was reordered by [`Particles::sort_by_keys`]: the permutation (new position
    /// k held old particle perm[k]) is `log_perm[at..at + len]`.
    Sorted { at: usize, len: usize },
}

/// What the closing kick of a step computed for its block, reused until the particles or the
/// gas change.
///
/// Between the closing kick of step n and the opening kick of step n + 1 neither the gas
/// (without back-reaction) nor the positions change, so the gas velocity interpolated to a
/// particle (and its stopping time) is the same for both kicks: the closing kick stores it
/// here and the opening kick ([`crate::particles::push::kick_drift_block`]) uses it instead
/// of interpolating again, with the same numbers and hence bit-identical results. The closing
/// kick also records the largest speeds and whether all positions and velocities are finite,
/// for the time-step limit ([`crate::particles::push::max_speeds`]).
///
/// `valid` is cleared by every mutating method of [`Particles`], by the opening kick and the
/// drift, and must be cleared by [`Particles::invalidate`] by any other code that changes the
/// particles of the block or the gas they see.
#[derive(Debug, Clone, Default)]
pub struct KickCache {
    /// Whether the arrays describe the current particles, positions and gas.
    pub valid: bool,
    /// Drag law constant: the terminal velocity u + a t_s per component; Epstein: the gas
    /// velocity u per component.
    pub u: [Vec<f64>; 3],
    /// Epstein: the stopping time of each particle.
    pub ts: Vec<f64>,
    /// Largest |v_d| per dimension (0 along inactive ones) after the kick, and whether every
    /// velocity and position was finite (the CIC kicks of 2D runs skip z, which no step
    /// changes).
    pub speeds: ([f64; 3], bool),
}

impl Particles {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.id.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    /// Forgets what the last kick and drift learnt about the particles ([`KickCache`], the
    /// flags of [`Particles::stays`]): to be called after any change to the particles that
    /// does not go through the methods of `Particles`, or to the gas they see.
    #[inline]
    pub fn invalidate(&mut self) {
        self.cache.valid = false;
        self.stays_valid = false;
    }

    /// Whether the last drift certainly left particle `i` inside its block (positions inside
    /// the domain and the block's cells), so that migration need not look at it. False when
    /// unknown.
    #[inline]
    pub fn stays(&self, i: usize) -> bool {
        self.stays_valid && self.stay[i] != 0
    }

    /// Forgets the flags of [`Particles::stays`] (after the migration that used them).
    pub fn forget_stays(&mut self) {
        self.stays_valid = false;
    }

    /// The stay flags, sized to the particles and reset to 1, for the drift to clear; they
    /// become valid.
    pub(crate) fn stay_flags(&mut self) -> &mut [u8] {
        let n = self.len();
        self.stay.clear();
        self.stay.resize(n, 1);
        self.stays_valid = true;
        &mut self.stay
    }

    /// Makes `self` a copy of the particles of `src` (buffers reused); what `self` knew of
    /// its kicks and drift is forgotten.
    pub fn copy_from(&mut self, src: &Particles) {
        self.id.clone_from(&src.id);
        self.mass.clone_from(&src.mass);
        for q in 0..3 {
            self.x[q].clone_from(&src.x[q]);
            self.v[q].clone_from(&src.v[q]);
        }
        self.monomers.clone_from(&src.monomers);
        self.rg.clone_from(&src.rg);
        self.grain_mass.clone_from(&src.grain_mass);
        self.invalidate();
        self.unlogged_change();
    }

    /// Exchanges with `other` what a step moves: the positions along the `active`
    /// dimensions, the velocities and the kick cache (buffers swapped, nothing copied). The
    /// other arrays stay where they are.
    pub fn swap_motion(&mut self, other: &mut Particles, active: [bool; 3]) {
        for q in 0..3 {
            if active[q] {
                std::mem::swap(&mut self.x[q], &mut other.x[q]);
            }
            std::mem::swap(&mut self.v[q], &mut other.v[q]);
        }
        std::mem::swap(&mut self.cache, &mut other.cache);
    }

    /// Copies from `src` what a step moves: the positions along the `active` dimensions and
    /// the velocities (buffers reused); what `self` knew of its kicks and drift is forgotten.
    pub fn copy_motion_from(&mut self, src: &Particles, active: [bool; 3]) {
        for q in 0..3 {
            if active[q] {
                self.x[q].clone_from(&src.x[q]);
            }
            self.v[q].clone_from(&src.v[q]);
        }
        self.invalidate();
    }

    /// Starts logging the additions, removals and reorderings of particles
    /// ([`Particles::push`], [`Particles::swap_remove`], [`Particles::sort_by_keys`]) so that
    /// [`Particles::undo_log`] can take them back: a step that must be restorable then needs a
    /// copy of the positions and velocities only, not of the whole list. Any other change to
    /// the list ([`Particles::set`], [`Particles::truncate`], [`Particles::copy_from`]) while
    /// logging makes the log unusable.
    pub fn start_log(&mut self) {
        self.log.clear();
        self.log_perm.clear();
        self.logging = true;
        self.log_broken = false;
    }

    /// Stops logging (the log is dropped).
    pub fn stop_log(&mut self) {
        self.log.clear();
        self.log_perm.clear();
        self.logging = false;
        self.log_broken = false;
    }

    /// Takes back the logged changes, newest first: ids, masses, monomer counts, radii of
    /// gyration and the positions along inactive dimensions are then those of the list at
    /// [`Particles::start_log`], in its order (positions along active dimensions and velocities
    /// are whatever the undone changes leave; the caller restores them from its copy). Logging
    /// stops.
    ///
    /// # Panics
    /// If a change that is not logged happened since [`Particles::start_log`].
    pub fn undo_log(&mut self) {
        assert!(
            self.logging && !self.log_broken,
            "particle list changed without a log since the start of the step: it cannot be restored"
        );
        let log = std::mem::take(&mut self.log);
        self.logging = false;
        for c in log.iter().rev() {
            match *c {
                Change::Pushed => self.truncate(self.len() - 1),
                Change::Sorted { at, len } => {
                    let perm = std::mem::take(&mut self.log_perm);
                    self.permute(&perm[at..at + len], true);
                    self.log_perm = perm;
                }
                Change::Removed { at, p } => {
                    if at < self.len() {
                        let moved = self.get(at);
                        self.push(&moved);
                        self.set(at, &p);
                    } else {
                        self.push(&p);
                    }
                }
            }
        }
        self.log = log;
        self.log.clear();
        self.log_perm.clear();
    }

    /// Marks the log unusable if one is kept (a change it cannot take back).
    #[inline]
    fn unlogged_change(&mut self) {
        if self.logging {
            self.log_broken = true;
        }
    }

    /// Appends a particle.
    pub fn push(&mut self, p: &Particle) {
        self.invalidate();
        if self.logging {
            self.log.push(Change::Pushed);
        }
        self.id.push(p.id);
        self.mass.push(p.mass);
        for q in 0..3 {
            self.x[q].push(p.x[q]);
            self.v[q].push(p.v[q]);
        }
        self.monomers.push(p.monomers);
        self.rg.push(p.rg);
        self.grain_mass.push(p.grain_mass);
    }

    /// Appends all particles to `out` as [`RECORD`] words each, array by array (ids, masses,
    /// positions, velocities, monomers, radii of gyration, grain masses; u64 fields bit-cast,
    /// so the round trip through [`Particles::from_columns`] is exact).
    pub fn append_columns(&self, out: &mut Vec<f64>) {
        out.reserve(RECORD * self.len());
        out.extend(self.id.iter().map(|&i| f64::from_bits(i)));
        out.extend_from_slice(&self.mass);
        for q in 0..3 {
            out.extend_from_slice(&self.x[q]);
        }
        for q in 0..3 {
            out.extend_from_slice(&self.v[q]);
        }
        out.extend(self.monomers.iter().map(|&m| f64::from_bits(m)));
        out.extend_from_slice(&self.rg);
        out.extend_from_slice(&self.grain_mass);
    }

    /// The particles of words written by [`Particles::append_columns`] (a multiple of
    /// [`RECORD`] words).
    pub fn from_columns(w: &[f64]) -> Particles {
        assert_eq!(w.len() % RECORD, 0, "particle columns of {} words", w.len());
        let n = w.len() / RECORD;
        let col = |k: usize| &w[k * n..(k + 1) * n];
        let bits = |k: usize| col(k).iter().map(|x| x.to_bits()).collect();
        Particles {
            id: bits(0),
            mass: col(1).to_vec(),
            x: [col(2).to_vec(), col(3).to_vec(), col(4).to_vec()],
            v: [col(5).to_vec(), col(6).to_vec(), col(7).to_vec()],
            monomers: bits(8),
            rg: col(9).to_vec(),
            grain_mass: col(10).to_vec(),
            ..Default::default()
        }
    }

    /// Particle `i` as a record.
    pub fn get(&self, i: usize) -> Particle {
        Particle {
            id: self.id[i],
            mass: self.mass[i],
            x: [self.x[0][i], self.x[1][i], self.x[2][i]],
            v: [self.v[0][i], self.v[1][i], self.v[2][i]],
            monomers: self.monomers[i],
            rg: self.rg[i],
            grain_mass: self.grain_mass[i],
        }
    }

    /// Overwrites particle `i` with `p`.
    pub fn set(&mut self, i: usize, p: &Particle) {
        self.invalidate();
        self.unlogged_change();
        self.id[i] = p.id;
        self.mass[i] = p.mass;
        for q in 0..3 {
            self.x[q][i] = p.x[q];
            self.v[q][i] = p.v[q];
        }
        self.monomers[i] = p.monomers;
        self.rg[i] = p.rg;
        self.grain_mass[i] = p.grain_mass;
    }

    /// Keeps the first `n` particles.
    pub fn truncate(&mut self, n: usize) {
        self.invalidate();
        self.unlogged_change();
        self.id.truncate(n);
        self.mass.truncate(n);
        for q in 0..3 {
            self.x[q].truncate(n);
            self.v[q].truncate(n);
        }
        self.monomers.truncate(n);
        self.rg.truncate(n);
        self.grain_mass.truncate(n);
    }

    /// Removes particle `i` by moving the last one into its place.
    pub fn swap_remove(&mut self, i: usize) {
        // The stay flags follow the particles (migration removes particles while it walks
        // them); the kick cache is forgotten.
        self.cache.valid = false;
        if self.logging {
            let p = self.get(i);
            self.log.push(Change::Removed { at: i, p });
        }
        if self.stays_valid {
            self.stay.swap_remove(i);
        }
        self.id.swap_remove(i);
        self.mass.swap_remove(i);
        for q in 0..3 {
            self.x[q].swap_remove(i);
            self.v[q].swap_remove(i);
        }
        self.monomers.swap_remove(i);
        self.rg.swap_remove(i);
        self.grain_mass.swap_remove(i);
    }

    /// Reorders the particles by `keys` (one per particle; ties by id).
    pub fn sort_by_keys(&mut self, keys: &[u64], scratch: &mut Vec<usize>) {
        self.invalidate();
        let n = self.len();
        let kmax = keys.iter().copied().max().unwrap_or(0) as usize;
        scratch.clear();
        if kmax <= 8 * n + 4096 {
            // Counting sort by key (the keys are cell indices: few particles per key), then each
            // key's particles by id: the same permutation as the comparison sort below (ids are
            // unique), in O(n).
            let start = &mut self.sort_count;
            start.clear();
            start.resize(kmax + 2, 0);
            for &k in keys {
                start[k as usize + 1] += 1;
            }
            for j in 1..start.len() {
                start[j] += start[j - 1];
            }
            scratch.resize(n, 0);
            for (i, &k) in keys.iter().enumerate() {
                let s = &mut start[k as usize];
                scratch[*s] = i;
                *s += 1;
            }
            // Now start[k] is the end of key k's run.
            let mut a = 0;
            for &b in &start[..=kmax] {
                if b - a > 1 {
                    scratch[a..b].sort_unstable_by_key(|&i| self.id[i]);
                }
                a = b;
            }
        } else {
            scratch.extend(0..n);
            scratch.sort_unstable_by_key(|&i| (keys[i], self.id[i]));
        }
        if self.logging {
            let at = self.log_perm.len();
            self.log_perm.extend_from_slice(scratch);
            self.log.push(Change::Sorted { at, len: n });
        }
        self.permute(scratch, false);
    }

    /// Reorders every array by `perm`: new position k takes old particle perm[k], or with
    /// `inverse` old position perm[k] goes back to k's particle (the undoing of the first).
    fn permute(&mut self, perm: &[usize], inverse: bool) {
        fn apply<T: Copy>(v: &mut [T], perm: &[usize], inverse: bool, old: &mut Vec<T>) {
            old.clear();
            old.extend_from_slice(v);
            for (k, &i) in perm.iter().enumerate() {
                if inverse {
                    v[i] = old[k];
                } else {
                    v[k] = old[i];
                }
            }
        }
        let (sf, su) = (&mut self.sort_f, &mut self.sort_u);
        apply(&mut self.id, perm, inverse, su);
        apply(&mut self.mass, perm, inverse, sf);
        for q in 0..3 {
            apply(&mut self.x[q], perm, inverse, sf);
            apply(&mut self.v[q], perm, inverse, sf);
        }
        apply(&mut self.monomers, perm, inverse, su);
        apply(&mut self.rg, perm, inverse, sf);
        apply(&mut self.grain_mass, perm, inverse, sf);
    }
}

#[cfg(test)]
mod tests_columns {
    use super::*;

    #[test]
    fn columns_round_trip_to_the_bit() {
        let mut p = Particles::default();
        for i in 0..5u64 {
            p.push(&Particle {
                id: u64::MAX - i,
                mass: 1.0 / (i + 1) as f64,
                x: [i as f64, -0.0, f64::MIN_POSITIVE],
                v: [1e300, -(i as f64), 0.1],
                monomers: 1 << (60 - i),
                rg: 0.5 + i as f64,
                grain_mass: 3.0e-12 * i as f64,
            });
        }
        let mut w = vec![7.0];
        p.append_columns(&mut w);
        assert_eq!(w.len(), 1 + RECORD * 5);
        let q = Particles::from_columns(&w[1..]);
        assert_eq!(q.len(), 5);
        for i in 0..5 {
            assert_eq!(
                q.get(i).to_words().map(f64::to_bits),
                p.get(i).to_words().map(f64::to_bits)
            );
        }
        assert!(Particles::from_columns(&[]).is_empty());
    }
}
