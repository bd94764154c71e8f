//! The blocks' work of a recorded state replayed through the placement for any rank count:
//! the particles of an output counted per block for a chosen block size (the box tiled, or
//! each block taken as a finer one with as many particles per cell, to reach large rank
//! counts), each block's cost from a model of cells and particles fitted to
//! a run's timers, the blocks placed along the Hilbert curve as a run places them
//! ([`crate::mesh::balance::place_phased`]), and the step time as the slowest rank's fluid
//! work, plus the slowest rank's particle work (each phase ends with an exchange every rank
//! waits for), plus the slowest rank's ghost exchange under the latency–bandwidth model of
//! `docs/performance.md`. It predicts the load imbalance and the parallel efficiency, with
//! the placement weighted by cost and with the equal-count placement of a static run.

use crate::mesh::balance;

/// A block's cost: seconds per cell update and per particle update.
#[derive(Debug, Clone, Copy)]
pub struct CostModel {
    /// Seconds per cell and step (the sweeps).
    pub cell_s: f64,
    /// Seconds per particle and step (everything the particles cost).
    pub particle_s: f64,
}

/// The network: latency per message, bandwidth of packing, transfer and unpacking together,
/// and what a ghost exchange moves.
#[derive(Debug, Clone, Copy)]
pub struct NetModel {
    /// Seconds per message.
    pub latency_s: f64,
    /// Bytes per second.
    pub bandwidth: f64,
    /// Variables in the ghost slabs.
    pub vars: usize,
    /// Ghost layers per face.
    pub ghosts: usize,
    /// Ghost exchanges per step (each face's slab once per exchange).
    pub exchanges: usize,
    /// Bytes of one particle record crossing a rank edge (halo copies, per exchange).
    pub particle_bytes: f64,
}

/// The prediction for one block size and rank count.
#[derive(Debug, Clone, Copy)]
pub struct Prediction {
    /// Blocks per dimension.
    pub nb: [usize; 3],
    /// Ranks.
    pub ranks: usize,
    /// The slowest ranks' work, summed over the phases, over the mean (cost-weighted
    /// placement; [`balance::phased_imbalance`]).
    pub imbalance: f64,
    /// The same with as many blocks on each rank (no balancing).
    pub imbalance_static: f64,
    /// Work over ranks × step time (cost-weighted placement).
    pub efficiency: f64,
    /// The same without balancing.
    pub efficiency_static: f64,
    /// The step time (cost-weighted placement), seconds.
    pub step_s: f64,
}

/// The particles of a box of `n` cells (`lo`, `hi`, `active` dimensions) at positions `x`,
/// the box tiled `tile` times along each active dimension, counted per block of `bs` cells
/// per active dimension: the block grid and the counts (block id x fastest). `None` when `bs`
/// does not divide the tiled grid.
pub fn block_counts(
    n: [usize; 3],
    lo: [f64; 3],
    hi: [f64; 3],
    active: [bool; 3],
    x: &[Vec<f64>; 3],
    tile: usize,
    bs: usize,
) -> Option<([usize; 3], Vec<f64>)> {
    let nt: [usize; 3] = std::array::from_fn(|d| if active[d] { n[d] * tile } else { 1 });
    if bs == 0 || (0..3).any(|d| active[d] && !nt[d].is_multiple_of(bs)) {
        return None;
    }
    let nb: [usize; 3] = std::array::from_fn(|d| if active[d] { nt[d] / bs } else { 1 });
    let total = nb[0] * nb[1] * nb[2];
    let mut counts = vec![0.0; total];
    let cells_per_tile: [usize; 3] = std::array::from_fn(|d| if active[d] { n[d] } else { 1 });
    let tiles: [usize; 3] = std::array::from_fn(|d| if active[d] { tile } else { 1 });
    for i in 0..x[0].len() {
        // The particle's cell in the original box.
        let c: [usize; 3] = std::array::from_fn(|d| {
            if active[d] {
                let f = (x[d][i] - lo[d]) / (hi[d] - lo[d]) * n[d] as f64;
                (f.floor().max(0.0) as usize).min(n[d] - 1)
            } else {
                0
            }
        });
        for tz in 0..tiles[2] {
            for ty in 0..tiles[1] {
                for tx in 0..tiles[0] {
                    let t = [tx, ty, tz];
                    let b: [usize; 3] = std::array::from_fn(|d| (t[d] * cells_per_tile[d] + c[d]) / bs);
                    counts[b[0] + nb[0] * (b[1] + nb[1] * b[2])] += 1.0;
                }
            }
        }
    }
    Some((nb, counts))
}

/// The fluid work, the particle work and the ghost exchange time of each rank for the
/// placement `owner` of blocks of `bs` cells per active dimension with particle counts
/// `counts` on the block grid `nb` (periodic).
#[allow(clippy::too_many_arguments)]
fn rank_times(
    active: [bool; 3],
    nb: [usize; 3],
    bs: f64,
    counts: &[f64],
    owner: &[usize],
    ranks: usize,
    cost: &CostModel,
    net: &NetModel,
) -> [Vec<f64>; 3] {
    let active: Vec<usize> = (0..3).filter(|&d| active[d]).collect();
    let nd = active.len().max(1);
    let cells = bs.powi(nd as i32);
    let face = bs.powi(nd as i32 - 1);
    let (mut gas, mut part) = (vec![0.0; ranks], vec![0.0; ranks]);
    let mut bytes = vec![0.0; ranks];
    let mut peers: Vec<std::collections::BTreeSet<usize>> = vec![Default::default(); ranks];
    for b in 0..counts.len() {
        let r = owner[b];
        gas[r] += cost.cell_s * cells;
        part[r] += cost.particle_s * counts[b];
        let i = balance::block_coords(nb, b);
        for &d in &active {
            if nb[d] == 1 {
                continue;
            }
            for s in [nb[d] - 1, 1] {
                let mut j = i;
                j[d] = (i[d] + s) % nb[d];
                let nbk = j[0] + nb[0] * (j[1] + nb[1] * j[2]);
                let q = owner[nbk];
                if q != r {
                    // The ghost slab received, and the halo particles within a cell of the face.
                    bytes[r] += net.exchanges as f64 * (net.ghosts as f64 * face * net.vars as f64 * 8.0);
                    bytes[r] += net.exchanges as f64 * net.particle_bytes * counts[nbk] / bs;
                    peers[r].insert(q);
                }
            }
        }
    }
    let allreduce = net.latency_s * (ranks as f64).log2().ceil();
    let comm = (0..ranks)
        .map(|r| bytes[r] / net.bandwidth + net.latency_s * (net.exchanges * peers[r].len()) as f64 + allreduce)
        .collect();
    [gas, part, comm]
}

/// The prediction for the blocks `nb` of `bs` cells per `active` dimension with particle
/// counts `counts` on `ranks` ranks (at least one block each), each block taken `scale` times
/// finer along every active dimension (`scale`^d times the cells and the particles: the same
/// state at a higher resolution and as many particles per cell).
#[allow(clippy::too_many_arguments)]
pub fn predict(
    active: [bool; 3],
    nb: [usize; 3],
    bs: usize,
    counts: &[f64],
    ranks: usize,
    scale: f64,
    cost: &CostModel,
    net: &NetModel,
) -> Prediction {
    let nd = active.iter().filter(|&&a| a).count().max(1) as i32;
    let bs = bs as f64 * scale;
    let counts: Vec<f64> = counts.iter().map(|&c| c * scale.powi(nd)).collect();
    let gas = vec![cost.cell_s * bs.powi(nd); counts.len()];
    let part: Vec<f64> = counts.iter().map(|&c| cost.particle_s * c).collect();
    let eval = |owner: &[usize]| {
        let phases = rank_times(active, nb, bs, &counts, owner, ranks, cost, net);
        let max = |v: &[f64]| v.iter().fold(0.0f64, |m, &x| m.max(x));
        let step = phases.iter().map(|v| max(v)).sum::<f64>();
        let total: f64 = phases[..2].iter().flatten().sum();
        (
            balance::phased_imbalance(owner, &[&gas, &part], ranks),
            total / (ranks as f64 * step),
            step,
        )
    };
    let weighted = balance::place_phased(nb, &gas, &part, ranks);
    let even = balance::place(nb, &vec![1.0; counts.len()], ranks);
    let (imbalance, efficiency, step_s) = eval(&weighted);
    let (imbalance_static, efficiency_static, _) = eval(&even);
    Prediction {
        nb,
        ranks,
        imbalance,
        imbalance_static,
        efficiency,
        efficiency_static,
        step_s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_particles_balance_and_clumps_are_spread() {
        let cost = CostModel {
            cell_s: 1e-8,
            particle_s: 4e-7,
        };
        let net = NetModel {
            latency_s: 0.0,
            bandwidth: f64::INFINITY,
            vars: 4,
            ghosts: 4,
            exchanges: 7,
            particle_bytes: 96.0,
        };
        // One particle per cell on a lattice in 64^2: every placement is even.
        let n = 64;
        let mut x = [Vec::new(), Vec::new(), Vec::new()];
        for j in 0..n {
            for i in 0..n {
                x[0].push((i as f64 + 0.5) / n as f64);
                x[1].push((j as f64 + 0.5) / n as f64);
                x[2].push(0.5);
            }
        }
        let (lo, hi, act) = ([0.0; 3], [1.0; 3], [true, true, false]);
        let (nb, counts) = block_counts([n, n, 1], lo, hi, act, &x, 2, 16).unwrap();
        assert_eq!(nb, [8, 8, 1]);
        assert!(counts.iter().all(|&c| c == 256.0), "tiled lattice: 256 per block");
        let p = predict(act, nb, 16, &counts, 16, 1.0, &cost, &net);
        assert!(
            (p.imbalance - 1.0).abs() < 1e-12 && (p.efficiency - 1.0).abs() < 1e-12,
            "{p:?}"
        );
        // All the particles in the corner quarter [0, 0.25)^2 of the untiled box, four blocks
        // of 8^2 that follow each other on the curve: the even placement puts them on one or
        // two ranks, far above the mean; the weighted one shares them out.
        let mut corner: [Vec<f64>; 3] = [Vec::new(), Vec::new(), Vec::new()];
        for k in 0..4096 {
            corner[0].push(0.25 * ((k % 64) as f64 + 0.5) / 64.0);
            corner[1].push(0.25 * ((k / 64) as f64 + 0.5) / 64.0);
            corner[2].push(0.5);
        }
        let (nb, counts) = block_counts([n, n, 1], lo, hi, act, &corner, 1, 8).unwrap();
        let p = predict(act, nb, 8, &counts, 8, 4.0, &cost, &net);
        assert!(p.imbalance_static > 4.0, "{p:?}");
        assert!(p.imbalance < 0.6 * p.imbalance_static, "{p:?}");
        assert!(block_counts([n, n, 1], lo, hi, act, &x, 1, 24).is_none());
    }
}
