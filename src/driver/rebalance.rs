//! Blocks follow the work: the ranks' work measured between checks, each block's cost
//! modelled from it, the Hilbert curve cut anew ([`crate::mesh::balance::place_phased`]) and
//! the blocks whose owner changes moved, fields and particles, through
//! [`crate::exchange::blocks::move_blocks`], with every plan that depends on the placement
//! rebuilt.
//!
//! A block's cost comes in two phases, which every rank must finish before the next begins
//! (the ghost exchanges between the sweeps, the migration after the drift): the fluid's
//! α·cells_b and the particles' β·particles_b + c_b. α is the seconds per cell update of
//! everything but the particles (sweeps, field steps, sources) and β the seconds per
//! particle step (kicks, drift, deposits, collisions, the migration and the halo copies;
//! their messages and waits excluded), both summed over all ranks since
//! the last check; c_b is the block's own seconds of Monte Carlo coagulation, whose cost
//! grows with the square of the swarms per cell rather than with their number. Rates summed over ranks are smooth where one block's
//! timer is not; the model holds because every cell runs the same scheme and the particle
//! step is linear in the particles. The imbalance that a check measures and a placement is
//! judged by is the sum over the phases of the slowest rank's work over the mean total
//! ([`crate::mesh::balance::phased_imbalance`]): a placement even in the sum but not in each
//! phase still makes the ranks wait.
//!
//! Moves happen between steps (after the closing kick and the collisions, before outputs
//! and checkpoints), so no step-internal state travels: a block's conserved variables with
//! their ghost layers (as they are: a later fill overwrites the same layers as on the old
//! owner) and its particles' records. What the kicks cache about particles is forgotten
//! with the move; it is rebuilt from the same numbers. Results do not depend on the
//! placement, to the last bit.

use mpi::collective::SystemOperation;
use mpi::traits::*;
use rand::{Rng, SeedableRng};

use super::Sim;
use crate::exchange::GhostExchange;
use crate::fluid::Block;
use crate::mesh::balance;
use crate::particles::Particles;

/// Work seconds and counts of one rank, indexed by [`WORK`], [`PART`], [`COAG`], [`CELLS`]
/// and [`PARTICLES`].
type Totals = [f64; 5];
/// All the work of the steps (exchanges excluded).
const WORK: usize = 0;
/// The particles' part of it.
const PART: usize = 1;
/// The coagulation's part of that.
const COAG: usize = 2;
/// Cell updates.
const CELLS: usize = 3;
/// Particle steps.
const PARTICLES: usize = 4;

/// The measurement and the record of the load balance on one rank.
#[derive(Debug, Clone, Default)]
pub struct Balancer {
    /// Steps between checks (0: off).
    pub every: u64,
    /// The excess of the slowest rank's work over the mean that moves blocks.
    pub tolerance: f64,
    /// `PIERNIK_MPI_BALANCE=shuffle`: every check draws a new placement at random (keyed by
    /// the step), whatever the work: the tests of placement independence.
    shuffle: bool,
    /// This rank's [`Totals`] since the last check, and the steps they cover.
    since: Totals,
    steps: u64,
    /// The same over the whole run.
    run: Totals,
    /// Checks made, placements changed, blocks moved (over the run).
    pub checks: u64,
    pub moves: u64,
    pub blocks_moved: u64,
    /// The slowest ranks' work, summed over the phases, over the mean at the last check.
    pub last_imbalance: f64,
    /// Wall seconds of the checks and moves (this rank).
    pub time_s: f64,
}

impl Balancer {
    /// The balance of a scene: `balance.every`, `balance.tolerance`, and the test mode of
    /// `PIERNIK_MPI_BALANCE`.
    pub fn new(cfg: &crate::config::Config) -> Balancer {
        let mode = std::env::var("PIERNIK_MPI_BALANCE").unwrap_or_default();
        Balancer {
            every: cfg.balance_every(),
            tolerance: cfg.balance_tolerance(),
            shuffle: mode == "shuffle",
            last_imbalance: 1.0,
            ..Default::default()
        }
    }

    /// Counts `s` seconds of particle work (exchanges excluded) of the step under way.
    pub(super) fn particle_work(&mut self, s: f64) {
        self.add(PART, s);
    }

    /// Counts `s` seconds of coagulation (part of the particle work).
    pub(super) fn coag_work(&mut self, s: f64) {
        self.add(COAG, s);
    }

    /// Counts a step done: `work` seconds in all (exchanges excluded), over `cells` cells
    /// and `particles` particles.
    pub(super) fn record(&mut self, work: f64, cells: usize, particles: usize) {
        self.add(WORK, work);
        self.add(CELLS, cells as f64);
        self.add(PARTICLES, particles as f64);
        self.steps += 1;
    }

    /// Adds `x` to entry `k` of the totals since the last check and of the run's.
    fn add(&mut self, k: usize, x: f64) {
        self.since[k] += x;
        self.run[k] += x;
    }

    /// The rates of the whole run, summed over the ranks: seconds per cell update (all but
    /// the particle work) and per particle step (the particle work without coagulation).
    /// Collective.
    pub(super) fn run_rates(&self, comm: &mpi::topology::SimpleCommunicator) -> (f64, f64) {
        let mut s = Totals::default();
        comm.all_reduce_into(&self.run[..], &mut s[..], SystemOperation::sum());
        rates(&s)
    }

    fn reset(&mut self) {
        (self.since, self.steps) = (Totals::default(), 0);
    }
}

/// α (seconds per cell update) and β (seconds per particle step) from the sums of work,
/// particle work, coagulation work, cell updates and particle steps.
fn rates(s: &Totals) -> (f64, f64) {
    let per = |work: f64, count: f64| if count > 0.0 { work.max(0.0) / count } else { 0.0 };
    let alpha = per(s[WORK] - s[PART], s[CELLS]);
    let beta = per(s[PART] - s[COAG], s[PARTICLES]);
    (alpha, beta)
}

/// A placement of `nb` blocks on `nranks` ranks drawn at random from `seed`, every rank at
/// least one block.
fn shuffled(nb: usize, nranks: usize, seed: u64) -> Vec<usize> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut ids: Vec<usize> = (0..nb).collect();
    for i in (1..nb).rev() {
        ids.swap(i, rng.random_range(0..=i));
    }
    let mut owner = vec![0; nb];
    for (k, &b) in ids.iter().enumerate() {
        owner[b] = if k < nranks { k } else { rng.random_range(0..nranks) };
    }
    owner
}

/// Steps into a run (from its start or its restart) of the first check of the balance,
/// when `balance.every` is larger.
pub const FIRST_CHECK: u64 = 2;

impl Sim<'_> {
    /// After an accepted step: on the steps of a check (the first [`FIRST_CHECK`] steps
    /// into the run, then every `balance.every`), the ranks' work since the last one
    /// compared, phase by phase, and, when the slowest ranks' sum exceeds the mean by more
    /// than the tolerance and a new placement is predicted to be better by at least half of
    /// it, the blocks moved. Collective.
    pub(super) fn balance_check(&mut self) {
        let every = self.bal.every;
        // The first check comes [`FIRST_CHECK`] steps into the run (a run that starts clumped
        // need not wait `every` steps), then on the multiples of `every`.
        let early = self.bal.checks == 0 && self.bal.steps == FIRST_CHECK && every > FIRST_CHECK;
        if every == 0 || !(early || self.step.is_multiple_of(every)) || self.setup.dec.nranks == 1 {
            return;
        }
        let t0 = std::time::Instant::now();
        let b = &self.bal;
        let mut sum = Totals::default();
        self.comm
            .all_reduce_into(&b.since[..], &mut sum[..], SystemOperation::sum());
        // The slowest rank in each phase: the fluid's (all but the particle work) and the
        // particles'.
        let phases = [b.since[WORK] - b.since[PART], b.since[PART]];
        let mut max = [0.0; 2];
        self.comm
            .all_reduce_into(&phases[..], &mut max[..], SystemOperation::max());
        let n = self.setup.dec.nranks;
        let measured = if sum[WORK] > 0.0 {
            (max[0] + max[1]) / (sum[WORK] / n as f64)
        } else {
            1.0
        };
        let steps = b.steps.max(1) as f64;
        self.bal.last_imbalance = measured;
        self.bal.checks += 1;
        // Rank 0's word decides (the reductions give every rank the same numbers, but a
        // placement that differed between ranks would not be noticed until too late).
        let mut due = [(self.bal.shuffle || measured > 1.0 + self.bal.tolerance) as u8];
        self.comm.process_at_rank(0).broadcast_into(&mut due[..]);
        if due[0] != 0 {
            // The rates: seconds per cell update, per particle step.
            let (alpha, beta) = rates(&sum);
            let (gas, part) = self.block_costs(alpha, beta, steps);
            let dec = &self.setup.dec;
            let new = if self.bal.shuffle {
                shuffled(dec.blocks.len(), n, self.step)
            } else {
                balance::place_phased(dec.nb, &gas, &part, n)
            };
            let (now, then) = (
                balance::phased_imbalance(&dec.owner, &[&gas, &part], n),
                balance::phased_imbalance(&new, &[&gas, &part], n),
            );
            let better = then <= now - 0.5 * self.bal.tolerance && then < now;
            let go = new != dec.owner && (self.bal.shuffle || better);
            let mut msg: Vec<u64> = std::iter::once(go as u64)
                .chain(new.iter().map(|&r| r as u64))
                .collect();
            self.comm.process_at_rank(0).broadcast_into(&mut msg[..]);
            if msg[0] != 0 {
                if self.rank == 0 {
                    log::debug!(
                        "step {}: work imbalance {measured:.3}, predicted {now:.3} -> {then:.3} (alpha {alpha:.3e} s/cell, beta {beta:.3e} s/particle): blocks move",
                        self.step
                    );
                }
                self.move_blocks_to(msg[1..].iter().map(|&r| r as usize).collect());
            }
        }
        self.bal.reset();
        if let Some(ps) = self.parts.as_mut() {
            ps.coag_block_s.iter_mut().for_each(|c| *c = 0.0);
        }
        self.bal.time_s += t0.elapsed().as_secs_f64();
    }

    /// The modelled cost of every block in the fluid's phase (α per cell) and in the
    /// particles' (β per particle and its coagulation seconds per step), the same on every
    /// rank. Collective.
    fn block_costs(&self, alpha: f64, beta: f64, steps: f64) -> (Vec<f64>, Vec<f64>) {
        let dec = &self.setup.dec;
        let nb = dec.blocks.len();
        let mut local = vec![0.0; 2 * nb];
        for (li, b) in self.blocks.iter().enumerate() {
            let id = b.geom.id;
            local[id] = alpha * b.geom.n.iter().product::<usize>() as f64;
            if let Some(ps) = &self.parts {
                local[nb + id] = beta * ps.blocks[li].len() as f64 + ps.coag_block_s[li] / steps;
            }
        }
        let mut cost = vec![0.0; 2 * nb];
        self.comm
            .all_reduce_into(&local[..], &mut cost[..], SystemOperation::sum());
        let part = cost.split_off(nb);
        (cost, part)
    }

    /// Gives the blocks the owners `new` (a rank per block id): the blocks leaving this rank
    /// are sent with their particles, those arriving are unpacked in block id order, and the
    /// ghost exchange, the particles' neighbour ranks and halo targets and every per-block
    /// array are rebuilt. Collective.
    pub(super) fn move_blocks_to(&mut self, new: Vec<usize>) {
        let me = self.rank;
        let nvar = self.setup.fluids.nvar;
        let old_ids = self.setup.dec.local_blocks(me);
        let moved = new.iter().zip(&self.setup.dec.owner).filter(|(a, b)| a != b).count();
        // The local blocks by id: fields, and particles when the scene has them.
        let mut held: std::collections::BTreeMap<usize, (Block, Option<Particles>)> = Default::default();
        let blocks = std::mem::take(&mut self.blocks);
        let mut parts = self.parts.as_mut().map(|ps| ps.take_blocks().into_iter());
        for (id, block) in old_ids.iter().copied().zip(blocks) {
            held.insert(id, (block, parts.as_mut().and_then(|p| p.next())));
        }
        let out: Vec<usize> = old_ids.into_iter().filter(|&id| new[id] != me).collect();
        let mut arrived = Vec::new();
        let dec = &self.setup.dec;
        crate::exchange::blocks::move_blocks(
            self.comm,
            &new,
            &out,
            |id, buf| {
                // Fields with their ghosts, then the particle count and columns.
                let (block, p) = held.remove(&id).expect("a local block");
                buf.extend_from_slice(&block.u);
                if let Some(p) = p {
                    buf.push(f64::from_bits(p.len() as u64));
                    p.append_columns(buf);
                }
            },
            |id, words| {
                let geom = dec.blocks[id].clone();
                let nu = nvar * geom.len;
                let block = Block {
                    geom,
                    u: words[..nu].to_vec(),
                };
                let p = (words.len() > nu).then(|| {
                    let p = Particles::from_columns(&words[nu + 1..]);
                    assert_eq!(
                        p.len() as u64,
                        words[nu].to_bits(),
                        "block {id}: particle records lost in the move"
                    );
                    p
                });
                arrived.push((id, (block, p)));
            },
        );
        held.extend(arrived);
        self.setup.dec.set_owners(new);
        let dec = &self.setup.dec;
        // In id order, the order of the local index.
        debug_assert!(held.keys().copied().eq(dec.local_blocks(me)));
        let mut pblocks = Vec::with_capacity(held.len());
        for (_, (b, p)) in held {
            self.blocks.push(b);
            if let Some(p) = p {
                pblocks.push(p);
            }
        }
        let (messages, values) = (self.exch.messages, self.exch.values_sent);
        self.exch = GhostExchange::new(&self.setup.dom, dec, me);
        (self.exch.messages, self.exch.values_sent) = (messages, values);
        self.exch.set_shear_offset(self.shear_offset(self.t));
        self.shear_flux.clear();
        self.out_bufs.clear();
        if let Some(ps) = self.parts.as_mut() {
            ps.set_layout(&self.setup, me, pblocks);
        }
        self.bal.moves += 1;
        self.bal.blocks_moved += moved as u64;
    }
}

#[cfg(test)]
mod tests {
    use super::shuffled;

    #[test]
    fn a_shuffled_placement_gives_every_rank_a_block() {
        for seed in 0..50 {
            for (nb, nr) in [(4, 4), (5, 2), (16, 3), (64, 4)] {
                let o = shuffled(nb, nr, seed);
                assert_eq!(o.len(), nb);
                for r in 0..nr {
                    assert!(o.contains(&r), "seed {seed}: rank {r} of {nr} has no block of {nb}");
                }
                assert!(o.iter().all(|&r| r < nr));
            }
        }
        assert_ne!(shuffled(16, 3, 1), shuffled(16, 3, 2));
    }
}
