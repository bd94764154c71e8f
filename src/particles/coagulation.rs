//! Monte Carlo coagulation of representative particles (Zsom & Dullemond 2008, A&A 489, 931).
//!
//! Each particle represents a swarm of identical grains: the swarm's mass M (the particle's
//! `mass`, fixed) and the mass m of one of its grains (`grain_mass`); the swarm holds
//! N = M / m grains. In a cell of volume V the representative grain of swarm i meets the
//! grains of swarm k (k = i included: the grains of its own swarm) at the rate
//!
//!   r_ik = N_k K(m_i, m_k) / V,
//!
//! and when it does, only the representative changes: it sticks to one grain of swarm k,
//! m_i <- m_i + m_k, and its swarm keeps its mass M_i (its grain count falls). Swarm k is not
//! changed: the mass it would lose is, statistically, the mass that other swarms' grains
//! gain. The representatives' grain masses then sample the mass-weighted distribution
//! m^2 f(m) of the Smoluchowski equation.
//!
//! Events follow in continuous time within the step: the waiting time to the next event in
//! a cell is -ln(u) / R with R = sum over i, k of r_ik; the event's pair (i, k) is drawn with
//! probability r_ik / R. After an event only row i and column i of the rate table change
//! (particle i's grain mass; N_i = M_i / m_i): the row sums are updated by them, O(n) per
//! event for n swarms in the cell, not all n^2 (and no n^2 table is stored).
//!
//! Velocities are left as they are: a swarm's momentum M v does not change in an event, so
//! momentum is conserved exactly; the drag then relaxes each grain to the velocity its new
//! stopping time gives. Positions do not change either, so nothing migrates.
//!
//! Decomposition independence: a cell lies in one block, its particles are taken in id
//! order, and its random numbers come from a ChaCha8 stream keyed by the seed, with the
//! global cell index as the stream and the step as the position in it (`set_stream`,
//! `set_word_pos`): the same numbers on any rank count and block layout, and after a restart
//! (nothing to store).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{global_cell, Particles};
use crate::config::CoagKernel;
use crate::mesh::Domain;

/// Words of the random stream each step may use per cell (2^40: far more than any step's
/// events need).
const WORDS_PER_STEP: u128 = 1 << 40;

/// The coagulation of a scene.
#[derive(Debug, Clone, Copy)]
pub struct Coagulation {
    /// The collision kernel.
    pub kernel: CoagKernel,
    /// Its coefficient.
    pub k0: f64,
    /// Seed of the random streams.
    pub seed: u64,
}

/// Scratch of the coagulation pass, reused.
#[derive(Debug, Default, Clone)]
pub struct CoagWork {
    /// (global cell, id, index) of the block's particles, sorted.
    keys: Vec<(u64, u64, u32)>,
    /// The grains per volume of the cell's swarms, and their rows' rate sums.
    grains: Vec<f64>,
    row: Vec<f64>,
    /// Grain masses and swarm masses of the cell's particles, in id order.
    m: Vec<f64>,
    big_m: Vec<f64>,
}

/// What a coagulation pass did.
#[derive(Debug, Default, Clone, Copy, PartialEq)]
pub struct CoagCount {
    /// Collision events.
    pub events: u64,
    /// Cells with at least one particle.
    pub cells: u64,
    /// Cells where a grain outgrew the dust mass of the cell (runaway growth: the pass
    /// stopped there).
    pub runaway: u64,
}

/// Advances the grain masses of the particles of one block by `dt` of Monte Carlo
/// coagulation at step `step` (see the module comment).
pub fn coagulate_block(
    dom: &Domain,
    p: &mut Particles,
    c: &Coagulation,
    step: u64,
    dt: f64,
    w: &mut CoagWork,
) -> CoagCount {
    let n = p.len();
    let mut count = CoagCount::default();
    if n == 0 || dt <= 0.0 {
        return count;
    }
    w.keys.clear();
    for i in 0..n {
        let x = [p.x[0][i], p.x[1][i], p.x[2][i]];
        w.keys.push((global_cell(dom, x), p.id[i], i as u32));
    }
    w.keys.sort_unstable();
    let inv_v = 1.0 / dom.cell_volume();
    let mut s = 0;
    while s < n {
        let mut e = s + 1;
        while e < n && w.keys[e].0 == w.keys[s].0 {
            e += 1;
        }
        count.cells += 1;
        let cell = w.keys[s].0;
        let idx: Vec<usize> = w.keys[s..e].iter().map(|k| k.2 as usize).collect();
        w.m.clear();
        w.big_m.clear();
        for &i in &idx {
            w.m.push(p.grain_mass[i]);
            w.big_m.push(p.mass[i]);
        }
        let (events, runaway) = coagulate_cell(c, &mut w.m, &w.big_m, inv_v, cell, step, dt, &mut w.grains, &mut w.row);
        count.events += events;
        count.runaway += u64::from(runaway);
        for (j, &i) in idx.iter().enumerate() {
            p.grain_mass[i] = w.m[j];
        }
        s = e;
    }
    count
}

/// The events of one cell over `dt`: grain masses `m` (changed in place) of swarms of
/// masses `big_m`, in id order; `inv_v` the inverse cell volume. Returns the events, and
/// whether a grain outgrew the dust mass of the cell (a runaway: the product kernel's
/// gelation, where a representative above about (swarms in the cell) times the mean mass
/// keeps doubling on its own swarm; the cell's events stop there).
///
/// No n^2 table is kept: the row sums R_i = sum_k N_k K(m_i, m_k) / V are kept, and the
/// rates of a row are recomputed from the masses when the row is drawn; after an event that
/// changed m_i (and N_i) the row sums change by the old and new column i, O(n) without a
/// stored column. The row sums are recomputed from scratch every n events, so their
/// round-off does not build up.
#[allow(clippy::too_many_arguments)]
pub fn coagulate_cell(
    c: &Coagulation,
    m: &mut [f64],
    big_m: &[f64],
    inv_v: f64,
    cell: u64,
    step: u64,
    dt: f64,
    grains: &mut Vec<f64>,
    row: &mut Vec<f64>,
) -> (u64, bool) {
    let k0 = c.k0;
    // The kernel chosen once per cell, so that the loops over the swarms are compiled for it.
    match c.kernel {
        CoagKernel::Constant => cell_events(c.seed, |_, _| k0, m, big_m, inv_v, cell, step, dt, grains, row),
        CoagKernel::Sum => cell_events(
            c.seed,
            |a, b| k0 * (a + b),
            m,
            big_m,
            inv_v,
            cell,
            step,
            dt,
            grains,
            row,
        ),
        CoagKernel::Product => cell_events(c.seed, |a, b| k0 * a * b, m, big_m, inv_v, cell, step, dt, grains, row),
    }
}

/// [`coagulate_cell`] with the kernel `kern`.
#[allow(clippy::too_many_arguments)]
#[inline(never)]
fn cell_events<K: Fn(f64, f64) -> f64>(
    seed: u64,
    kern: K,
    m: &mut [f64],
    big_m: &[f64],
    inv_v: f64,
    cell: u64,
    step: u64,
    dt: f64,
    grains: &mut Vec<f64>,
    row: &mut Vec<f64>,
) -> (u64, bool) {
    let n = m.len();
    let cell_mass: f64 = big_m.iter().sum();
    // N_k / V, the grains of swarm k per volume.
    grains.clear();
    grains.extend(big_m.iter().zip(m.iter()).map(|(bm, mk)| bm / mk * inv_v));
    row.clear();
    row.resize(n, 0.0);
    let row_sum = |m: &[f64], grains: &[f64], i: usize| -> f64 {
        let mi = m[i];
        let mut sum = 0.0;
        for k in 0..n {
            sum += grains[k] * kern(mi, m[k]);
        }
        sum
    };
    let all_rows = |m: &[f64], grains: &[f64], row: &mut [f64]| {
        for i in 0..n {
            row[i] = row_sum(m, grains, i);
        }
    };
    all_rows(m, grains, row);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(cell);
    rng.set_word_pos(WORDS_PER_STEP * step as u128);
    let mut t = 0.0;
    let mut events = 0u64;
    loop {
        let total: f64 = row.iter().sum();
        // No partners (or a NaN total): nothing more happens in this cell.
        if total.is_nan() || total <= 0.0 {
            break;
        }
        // 1 - u lies in (0, 1]: the logarithm is finite.
        let u: f64 = rng.random();
        t += -(1.0 - u).ln() / total;
        if t > dt {
            break;
        }
        // The pair: i by its row sum, k by its rate in row i.
        let mut target = rng.random::<f64>() * total;
        let mut i = n - 1;
        for (j, &x) in row.iter().enumerate() {
            if target < x {
                i = j;
                break;
            }
            target -= x;
        }
        let mut target = rng.random::<f64>() * row[i];
        let mi = m[i];
        let mut k = n - 1;
        for j in 0..n {
            let x = grains[j] * kern(mi, m[j]);
            if target < x {
                k = j;
                break;
            }
            target -= x;
        }
        let (old_m, old_n) = (mi, grains[i]);
        m[i] = mi + m[k];
        grains[i] = big_m[i] / m[i] * inv_v;
        events += 1;
        if m[i].is_nan() || m[i] > cell_mass {
            return (events, true);
        }
        if events.is_multiple_of(n as u64) {
            all_rows(m, grains, row);
            continue;
        }
        // Column i changed in every row: R_j += N_i' K(m_j, m_i') - N_i K(m_j, m_i).
        // (Row i too, then recomputed whole: the loop has no exception and vectorises.)
        let (new_m, new_n) = (m[i], grains[i]);
        for (r, &mj) in row.iter_mut().zip(m.iter()) {
            *r += new_n * kern(mj, new_m) - old_n * kern(mj, old_m);
        }
        row[i] = row_sum(m, grains, i);
    }
    (events, false)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One cell of unit volume with `n` swarms of mass 1/n each of grains of mass `m0`
    /// (dust density 1): the mass-weighted mean grain mass after time t against the exact
    /// Smoluchowski value, averaged over cells (independent streams).
    fn mean_mass(kernel: CoagKernel, n: usize, cells: u64, t: f64) -> f64 {
        let c = Coagulation {
            kernel,
            k0: 1.0,
            seed: 7,
        };
        let (mut rate, mut row) = (vec![], vec![]);
        let big_m = vec![1.0 / n as f64; n];
        let mut acc = 0.0;
        for cell in 0..cells {
            let mut m = vec![1e-3; n];
            let (_, runaway) = coagulate_cell(&c, &mut m, &big_m, 1.0, cell, 0, t, &mut rate, &mut row);
            assert!(!runaway);
            acc += m.iter().zip(&big_m).map(|(a, b)| a * b).sum::<f64>();
        }
        acc / cells as f64
    }

    #[test]
    fn mean_grain_mass_follows_the_exact_solutions() {
        // rho_d = 1, m0 = 1e-3 (N0 = 1000), k0 = 1.
        let m0 = 1e-3;
        // Constant: m0 (1 + k0 N0 t) at tau = 10; sum: m0 exp(2 k0 rho_d t) at t = 1.5;
        // product: m0 / (1 - k0 m0 rho_d t) at T = 0.5.
        for (kernel, t, exact) in [
            (CoagKernel::Constant, 0.01, m0 * 11.0),
            (CoagKernel::Sum, 1.5, m0 * 3.0f64.exp()),
            (CoagKernel::Product, 500.0, m0 / 0.5),
        ] {
            let got = mean_mass(kernel, 200, 40, t);
            let rel = (got / exact - 1.0).abs();
            println!(
                "{kernel:?}: mean grain mass {got:.4e}, exact {exact:.4e} ({:.2}%)",
                100.0 * rel
            );
            assert!(rel < 0.03, "{kernel:?}: {got:e} against {exact:e}");
        }
    }

    #[test]
    fn the_same_cell_and_step_give_the_same_events() {
        let c = Coagulation {
            kernel: CoagKernel::Sum,
            k0: 1.0,
            seed: 3,
        };
        let (mut rate, mut row) = (vec![], vec![]);
        let big_m = vec![0.1; 10];
        let run = |cell, step, rate: &mut Vec<f64>, row: &mut Vec<f64>| {
            let mut m = vec![1e-2; 10];
            let (e, runaway) = coagulate_cell(&c, &mut m, &big_m, 1.0, cell, step, 0.5, rate, row);
            assert!(!runaway);
            (e, m)
        };
        let a = run(5, 2, &mut rate, &mut row);
        assert_eq!(a, run(5, 2, &mut rate, &mut row));
        assert_ne!(a.1, run(5, 3, &mut rate, &mut row).1, "another step, other numbers");
        assert_ne!(a.1, run(6, 2, &mut rate, &mut row).1, "another cell, other numbers");
        assert!(a.0 > 0);
    }
}
