//! Where the blocks go: the blocks in the order of a space-filling (Hilbert) curve over the
//! block grid, and each rank a contiguous run of that order whose summed cost is closest to
//! the mean. Neighbouring blocks tend to share a rank, so most ghost exchanges stay on it.
//!
//! The curve is Skilling's (2004, "Programming the Hilbert curve", AIP Conf. Proc. 707, 381)
//! over the block grid's dimensions with more than one block, on the smallest power-of-two
//! cube that holds the grid; blocks are taken in the order of their curve index (on a grid of
//! powers of two each block follows a face neighbour).

/// The coordinates in a grid of `nb` blocks of block `b` (x fastest).
#[inline]
pub fn block_coords(nb: [usize; 3], b: usize) -> [usize; 3] {
    [b % nb[0], (b / nb[0]) % nb[1], b / (nb[0] * nb[1])]
}

/// The ids of the blocks of a grid of `nb` blocks (x fastest) in the order of the Hilbert
/// curve.
pub fn curve_order(nb: [usize; 3]) -> Vec<usize> {
    let axes: Vec<usize> = (0..3).filter(|&d| nb[d] > 1).collect();
    let total = nb[0] * nb[1] * nb[2];
    if axes.is_empty() {
        return vec![0; total.min(1)];
    }
    let side = axes.iter().map(|&d| nb[d]).max().unwrap();
    let bits = usize::BITS - (side - 1).leading_zeros();
    let mut keyed: Vec<(u128, usize)> = (0..total)
        .map(|b| {
            let idx = block_coords(nb, b);
            let x: Vec<u64> = axes.iter().map(|&d| idx[d] as u64).collect();
            (hilbert_index(&x, bits.max(1)), b)
        })
        .collect();
    keyed.sort_unstable();
    keyed.into_iter().map(|(_, b)| b).collect()
}

/// The Hilbert index of the point `x` (each coordinate below 2^bits) of an n-dimensional
/// grid (Skilling's transposition, its bits then interleaved).
fn hilbert_index(x: &[u64], bits: u32) -> u128 {
    let n = x.len();
    let mut x = x.to_vec();
    let m = 1u64 << (bits - 1);
    // Inverse undo.
    let mut q = m;
    while q > 1 {
        let p = q - 1;
        for i in 0..n {
            if x[i] & q != 0 {
                x[0] ^= p;
            } else {
                let t = (x[0] ^ x[i]) & p;
                x[0] ^= t;
                x[i] ^= t;
            }
        }
        q >>= 1;
    }
    // Gray encode.
    for i in 1..n {
        x[i] ^= x[i - 1];
    }
    let mut t = 0;
    let mut q = m;
    while q > 1 {
        if x[n - 1] & q != 0 {
            t ^= q - 1;
        }
        q >>= 1;
    }
    for xi in x.iter_mut() {
        *xi ^= t;
    }
    let mut h = 0u128;
    for bit in (0..bits).rev() {
        for xi in &x {
            h = (h << 1) | ((xi >> bit) & 1) as u128;
        }
    }
    h
}

/// The rank of each position of a sequence of blocks of costs `costs` cut into `nranks`
/// contiguous runs: a block goes to the rank whose share of the total, [r T/P, (r+1) T/P),
/// holds the midpoint of its cumulative cost, so no rank exceeds the mean by more than one
/// block's cost; then every rank is given at least one block (with at least as many blocks
/// as ranks). Non-decreasing.
pub fn split(costs: &[f64], nranks: usize) -> Vec<usize> {
    let n = costs.len();
    assert!(nranks >= 1 && n >= nranks, "{n} blocks for {nranks} ranks");
    let total: f64 = costs.iter().sum();
    let mut rank = Vec::with_capacity(n);
    let mut before = 0.0;
    for &c in costs {
        let r = if total > 0.0 {
            ((before + 0.5 * c) / total * nranks as f64).floor() as usize
        } else {
            0
        };
        rank.push(r.min(nranks - 1));
        before += c;
    }
    if total <= 0.0 {
        return (0..n).map(|i| i * nranks / n).collect();
    }
    // The first position of each rank; then at least one block each, in order.
    let mut start = vec![n; nranks + 1];
    for (i, &r) in rank.iter().enumerate().rev() {
        start[r] = i;
    }
    start[0] = 0;
    for r in (0..nranks).rev() {
        start[r] = start[r].min(start[r + 1]);
    }
    for r in 1..nranks {
        start[r] = start[r].max(start[r - 1] + 1);
    }
    for r in (1..nranks).rev() {
        start[r] = start[r].min(n - (nranks - r));
        start[r - 1] = start[r - 1].min(start[r] - 1);
    }
    let mut out = vec![0; n];
    for r in 0..nranks {
        for o in out.iter_mut().take(start[r + 1].min(n)).skip(start[r]) {
            *o = r;
        }
    }
    out
}

/// The owner of every block of a grid of `nb` blocks with costs `cost` (by block id) on
/// `nranks` ranks: the curve order cut by [`split`].
pub fn place(nb: [usize; 3], cost: &[f64], nranks: usize) -> Vec<usize> {
    let order = curve_order(nb);
    let costs: Vec<f64> = order.iter().map(|&b| cost[b]).collect();
    let ranks = split(&costs, nranks);
    let mut owner = vec![0; order.len()];
    for (&b, &r) in order.iter().zip(&ranks) {
        owner[b] = r;
    }
    owner
}

/// The slowest rank's summed cost over the mean of the ranks, for the placement `owner`.
pub fn imbalance(owner: &[usize], cost: &[f64], nranks: usize) -> f64 {
    let mut per = vec![0.0; nranks];
    for (&r, &c) in owner.iter().zip(cost) {
        per[r] += c;
    }
    let mean = per.iter().sum::<f64>() / nranks as f64;
    if mean > 0.0 {
        per.iter().fold(0.0f64, |m, &x| m.max(x)) / mean
    } else {
        1.0
    }
}

/// The rank of each position of a sequence of costs `costs` cut into contiguous runs, one per
/// entry of `shares` (fractions of the total, summing to 1): a position goes to the first
/// rank whose cumulative share of the total exceeds the midpoint of its cumulative cost.
/// Runs may be empty. Non-decreasing.
fn cut_to_shares(costs: &[f64], shares: &[f64]) -> Vec<usize> {
    let total: f64 = costs.iter().sum();
    let n = shares.len();
    let mut bound = Vec::with_capacity(n);
    let mut acc = 0.0;
    for s in shares {
        acc += s;
        bound.push(acc * total);
    }
    let mut r = 0;
    let mut before = 0.0;
    costs
        .iter()
        .map(|&c| {
            let mid = before + 0.5 * c;
            before += c;
            while r + 1 < n && mid >= bound[r] {
                r += 1;
            }
            r
        })
        .collect()
}

/// The modelled step time of the placement `owner` whose work comes in phases that every
/// rank must finish before the next begins (the fluid sweeps, with ghost exchanges between
/// them; the particles' kicks and drift, with migration after): the sum over the phases of
/// the slowest rank's cost, over the mean of the ranks' total (1: every phase even).
pub fn phased_imbalance(owner: &[usize], phases: &[&[f64]], nranks: usize) -> f64 {
    let (mut slowest, mut total) = (0.0, 0.0);
    for cost in phases {
        let mut per = vec![0.0; nranks];
        for (&r, &c) in owner.iter().zip(cost.iter()) {
            per[r] += c;
        }
        slowest += per.iter().fold(0.0f64, |m, &x| m.max(x));
        total += per.iter().sum::<f64>();
    }
    if total > 0.0 {
        slowest / (total / nranks as f64)
    } else {
        1.0
    }
}

/// The owner of every block of a grid of `nb` blocks whose cost comes in two phases, the
/// fluid's `gas` and the particles' `part` (by block id), on `nranks` ranks: the placement
/// with the lowest [`phased_imbalance`] among [`place`] by the summed cost (each rank one
/// run of the curve) and the two-class cuts: the blocks where the particles cost more than
/// `k` times the gas (k = 1/4, 1, 4) taken in curve order and cut into runs of equal
/// particle cost, then the other blocks in curve order cut so that every rank's gas cost
/// comes as close to the mean as the first cut leaves possible (each rank two runs, one of
/// each class). A clump whose blocks one rank would take whole by the summed cost is shared
/// out, and the ranks that get it take fewer of the other blocks: both phases even.
pub fn place_phased(nb: [usize; 3], gas: &[f64], part: &[f64], nranks: usize) -> Vec<usize> {
    let sum: Vec<f64> = gas.iter().zip(part).map(|(g, p)| g + p).collect();
    let mut best = place(nb, &sum, nranks);
    let mut best_t = phased_imbalance(&best, &[gas, part], nranks);
    let order = curve_order(nb);
    let g_mean = gas.iter().sum::<f64>() / nranks as f64;
    for k in [0.25, 1.0, 4.0] {
        let (heavy, light): (Vec<usize>, Vec<usize>) = order.iter().partition(|&&b| part[b] > k * gas[b]);
        if heavy.is_empty() || light.is_empty() {
            continue;
        }
        let mut owner = vec![0; order.len()];
        let hc: Vec<f64> = heavy.iter().map(|&b| part[b]).collect();
        let mut g_have = vec![0.0; nranks];
        for (&b, r) in heavy.iter().zip(cut_to_shares(&hc, &vec![1.0 / nranks as f64; nranks])) {
            owner[b] = r;
            g_have[r] += gas[b];
        }
        let need: Vec<f64> = g_have.iter().map(|&h| (g_mean - h).max(0.0)).collect();
        let total_need: f64 = need.iter().sum();
        let shares: Vec<f64> = if total_need > 0.0 {
            need.iter().map(|n| n / total_need).collect()
        } else {
            vec![1.0 / nranks as f64; nranks]
        };
        let lc: Vec<f64> = light.iter().map(|&b| gas[b]).collect();
        for (&b, r) in light.iter().zip(cut_to_shares(&lc, &shares)) {
            owner[b] = r;
        }
        let mut count = vec![0usize; nranks];
        for &r in &owner {
            count[r] += 1;
        }
        if count.contains(&0) {
            continue;
        }
        let t = phased_imbalance(&owner, &[gas, part], nranks);
        if t < best_t {
            (best, best_t) = (owner, t);
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_curve_steps_to_a_face_neighbour_on_power_of_two_grids() {
        for nb in [[8, 8, 1], [4, 4, 4], [16, 1, 16], [2, 2, 2], [8, 1, 1], [1, 4, 8]] {
            let order = curve_order(nb);
            let total = nb[0] * nb[1] * nb[2];
            let mut seen = order.clone();
            seen.sort();
            assert_eq!(seen, (0..total).collect::<Vec<_>>(), "{nb:?}: every block once");
            let at = |b: usize| block_coords(nb, b);
            for w in order.windows(2) {
                let (a, b) = (at(w[0]), at(w[1]));
                let dist: usize = (0..3).map(|d| a[d].abs_diff(b[d])).sum();
                // A square or cube with unequal sides is not one curve: only equal sides.
                let cube = (0..3).filter(|&d| nb[d] > 1).map(|d| nb[d]).collect::<Vec<_>>();
                if cube.windows(2).all(|s| s[0] == s[1]) {
                    assert_eq!(dist, 1, "{nb:?}: {a:?} to {b:?}");
                }
            }
        }
        // Any grid: a permutation of the blocks.
        for nb in [[3, 5, 1], [6, 4, 3], [5, 1, 7]] {
            let mut seen = curve_order(nb);
            seen.sort();
            assert_eq!(seen, (0..nb.iter().product()).collect::<Vec<_>>());
        }
    }

    /// The least possible maximum load of a contiguous split (dynamic programming).
    fn best_contiguous(costs: &[f64], p: usize) -> f64 {
        let n = costs.len();
        let mut pre = vec![0.0; n + 1];
        for i in 0..n {
            pre[i + 1] = pre[i] + costs[i];
        }
        // best[k][i]: first i blocks on k ranks (each at least one block).
        let mut best = vec![vec![f64::INFINITY; n + 1]; p + 1];
        best[0][0] = 0.0;
        for k in 1..=p {
            for i in k..=n {
                for j in (k - 1)..i {
                    let v = best[k - 1][j].max(pre[i] - pre[j]);
                    if v < best[k][i] {
                        best[k][i] = v;
                    }
                }
            }
        }
        best[p][n]
    }

    #[test]
    fn the_split_is_within_one_block_of_the_best_contiguous_split() {
        let mut seed = 7u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for case in 0..300 {
            let n = 1 + case % 40;
            let p = 1 + (case / 7) % n.min(9);
            // Uniform, random, one heavy clump, and empty blocks with a few costly ones.
            let costs: Vec<f64> = (0..n)
                .map(|i| match case % 4 {
                    0 => 1.0,
                    1 => rnd(),
                    2 => {
                        if i * 4 / n == 1 {
                            50.0 * rnd()
                        } else {
                            rnd()
                        }
                    }
                    _ => {
                        if rnd() < 0.2 {
                            10.0
                        } else {
                            0.0
                        }
                    }
                })
                .collect();
            let ranks = split(&costs, p);
            assert_eq!(ranks.len(), n);
            assert!(ranks.windows(2).all(|w| w[0] <= w[1]), "contiguous runs");
            for r in 0..p {
                assert!(ranks.contains(&r), "case {case}: rank {r} has no block: {ranks:?}");
            }
            let mut load = vec![0.0; p];
            for (i, &r) in ranks.iter().enumerate() {
                load[r] += costs[i];
            }
            let max = load.iter().fold(0.0f64, |m, &x| m.max(x));
            let cmax = costs.iter().fold(0.0f64, |m, &x| m.max(x));
            let best = best_contiguous(&costs, p);
            assert!(
                max <= best + cmax + 1e-12,
                "case {case}: n {n} p {p}: max {max} against best {best} + block {cmax}: {costs:?} -> {ranks:?}"
            );
        }
    }

    #[test]
    fn uniform_costs_give_equal_counts() {
        for (nb, p) in [([4, 4, 1], 2), ([4, 4, 4], 4), ([6, 1, 6], 3), ([8, 8, 8], 8)] {
            let total: usize = nb.iter().product();
            let owner = place(nb, &vec![1.0; total], p);
            for r in 0..p {
                assert_eq!(owner.iter().filter(|&&o| o == r).count(), total / p, "{nb:?} on {p}");
            }
            assert!((imbalance(&owner, &vec![1.0; total], p) - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn a_clump_is_shared_out_in_both_phases() {
        // 4 x 4 x 4 blocks, the particles in the corner octant (the curve's first eight):
        // by the summed cost one rank takes six of the eight clump blocks and the other the
        // rest of the grid, each phase 1.5-1.8 times its mean; the two-class cut gives each
        // rank four clump blocks and half the cells.
        let nb = [4, 4, 4];
        let gas = vec![1.0; 64];
        let part: Vec<f64> = (0..64)
            .map(|b| {
                let c = block_coords(nb, b);
                if c.iter().all(|&x| x < 2) {
                    14.0
                } else {
                    0.0
                }
            })
            .collect();
        let sum: Vec<f64> = gas.iter().zip(&part).map(|(g, p)| g + p).collect();
        let single = place(nb, &sum, 2);
        let t_single = phased_imbalance(&single, &[&gas, &part], 2);
        let phased = place_phased(nb, &gas, &part, 2);
        let t_phased = phased_imbalance(&phased, &[&gas, &part], 2);
        assert!(imbalance(&single, &sum, 2) < 1.1);
        assert!(t_single > 1.3, "{t_single}");
        assert!(t_phased < 1.0 + 1e-12, "{t_phased}");
        for r in 0..2 {
            let clump = (0..64).filter(|&b| phased[b] == r && part[b] > 0.0).count();
            assert_eq!(clump, 4, "rank {r}");
        }
    }

    #[test]
    fn the_phased_placement_is_never_worse_than_the_summed_one() {
        let mut x = 12345u64;
        let mut rnd = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x % 1000) as f64 / 1000.0
        };
        for case in 0..200 {
            let nb = [[8, 8, 1], [4, 4, 4], [16, 4, 1], [6, 5, 1]][case % 4];
            let n: usize = nb.iter().product();
            let ranks = 2 + case % 7;
            let gas: Vec<f64> = (0..n).map(|_| 1.0 + 0.1 * rnd()).collect();
            let part: Vec<f64> = (0..n)
                .map(|_| {
                    let u = rnd();
                    if u < 0.15 {
                        30.0 * rnd()
                    } else {
                        0.2 * u
                    }
                })
                .collect();
            let sum: Vec<f64> = gas.iter().zip(&part).map(|(g, p)| g + p).collect();
            let single = phased_imbalance(&place(nb, &sum, ranks), &[&gas, &part], ranks);
            let owner = place_phased(nb, &gas, &part, ranks);
            assert!(
                (0..ranks).all(|r| owner.contains(&r)),
                "case {case}: a rank without blocks"
            );
            let phased = phased_imbalance(&owner, &[&gas, &part], ranks);
            assert!(phased <= single, "case {case}: {phased} > {single}");
        }
    }

    #[test]
    fn cuts_to_shares_follow_the_shares() {
        assert_eq!(cut_to_shares(&[1.0; 8], &[0.25, 0.75]), vec![0, 0, 1, 1, 1, 1, 1, 1]);
        assert_eq!(cut_to_shares(&[1.0; 4], &[0.0, 1.0, 0.0]), vec![1, 1, 1, 1]);
        assert_eq!(cut_to_shares(&[1.0, 0.0, 3.0], &[0.5, 0.5]), vec![0, 0, 1]);
    }
}
