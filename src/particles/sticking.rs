//! Hit-and-stick collisions: particles that meet merge into one aggregate.
//!
//! Two variants, as in the Piernik particle module:
//! - `cell`: all particles in the same grid cell after a step merge into one aggregate.
//!   A cell lies inside one block, so this needs no neighbour data.
//! - `radius`: two particles closer than the sticking radius r merge. The rule, applied in
//!   rounds until no pair closer than r is left:
//!   every particle finds its nearest neighbour closer than r (ties by the smaller id);
//!   each mutual pair merges. In each round the globally closest pair is mutual, so the
//!   rounds end; a particle takes part in at most one merge per round.
//!
//! The aggregate gets the summed mass, the centre-of-mass position and velocity, the smaller
//! id and the summed monomer count; its radius of gyration combines those of its parts and
//! their distance (the monomers frozen where they touched):
//! M Rg^2 = m1 Rg1^2 + m2 Rg2^2 + m1 m2 |x1 - x2|^2 / M.
//!
//! Decomposition independence. The nearest neighbour of a particle needs every particle
//! within r of it. Each block therefore sees halo copies of the particles within 2r (plus one
//! cell of margin) of its faces, from the neighbouring blocks on its own and other ranks and
//! from periodic images: then for an own particle and any partner within r, the partner's own
//! neighbourhood is complete too, and both blocks that hold one of the two decide the same.
//! Separations are taken from the particles' unshifted positions with the minimum-image rule
//! (x_b - x_a, minus the period when it exceeds half of it). Rounding is symmetric under
//! negation, so the separation of b from a is exactly minus that of a from b, whichever block
//! computes it. The block that owns the smaller id builds the aggregate from the same bits in
//! every decomposition (its own record and the partner's record or halo copy); the block of
//! the other particle removes it. The aggregate then migrates to the block that owns its new
//! position.

use super::{Particle, Particles};
use crate::config::ParticlesCfg;
use crate::mesh::{BlockGeom, Boundary, Domain};

/// "No neighbour" in the nearest-neighbour table.
const NONE: u32 = u32::MAX;
/// "Not computed yet".
const UNKNOWN: u32 = u32::MAX - 1;

/// The minimum-image separation `xb - xa` along each active dimension (0 along inactive
/// ones); `period[d]` is the domain length along periodic dimensions, 0 otherwise.
#[inline(always)]
pub fn separation(xa: &[f64; 3], xb: &[f64; 3], period: &[f64; 3], active: &[bool; 3]) -> [f64; 3] {
    std::array::from_fn(|d| {
        if !active[d] {
            return 0.0;
        }
        let s = xb[d] - xa[d];
        let p = period[d];
        if p > 0.0 && s.abs() > 0.5 * p {
            if s > 0.0 {
                s - p
            } else {
                s + p
            }
        } else {
            s
        }
    })
}

/// The aggregate of `a` (the one with the smaller id) and `b`, whose minimum-image
/// separation from `a` is `sep`. The position may lie outside the domain (it is wrapped by the
/// migration that follows).
pub fn merge_pair(a: &Particle, b: &Particle, sep: &[f64; 3]) -> Particle {
    let m = a.mass + b.mass;
    let fb = b.mass / m;
    let r2: f64 = sep.iter().map(|s| s * s).sum();
    let rg2 = (a.mass * a.rg * a.rg + b.mass * b.rg * b.rg) / m + a.mass * b.mass * r2 / (m * m);
    Particle {
        id: a.id.min(b.id),
        mass: m,
        x: std::array::from_fn(|d| a.x[d] + fb * sep[d]),
        v: std::array::from_fn(|d| (a.mass * a.v[d] + b.mass * b.v[d]) / m),
        monomers: a.monomers + b.monomers,
        rg: rg2.sqrt(),
        grain_mass: a.grain_mass + b.grain_mass,
    }
}

/// A halo copy: the particle with its unshifted position, and the shift that takes that
/// position into the frame of the block holding the copy.
#[derive(Debug, Clone, Copy)]
pub struct Halo {
    /// The particle as its owner holds it.
    pub p: Particle,
    /// Periodic shift into the receiving block's frame.
    pub shift: [f64; 3],
}

/// Scratch of the collision passes, sized once and reused.
#[derive(Debug, Default)]
pub struct StickWork {
    /// Per entry (the block's particles, then the halo copies): bin.
    bin: Vec<u32>,
    /// Start of each bin in the sorted arrays (prefix sums, one more than bins).
    start: Vec<u32>,
    /// Next free place of each bin while sorting.
    fill: Vec<u32>,
    /// Entries in bin order: unshifted position, id and entry index, packed so that the
    /// neighbour bins' entries are read from contiguous memory.
    spos: Vec<[f64; 3]>,
    sid: Vec<u64>,
    sent: Vec<u32>,
    /// Place of each entry in the sorted arrays.
    place: Vec<u32>,
    /// Nearest neighbour of each entry (entry index, NONE or UNKNOWN).
    nn: Vec<u32>,
    /// What becomes of each of the block's particles.
    fate: Vec<Fate>,
    /// Cell keys (cell mode) and the order of the particles by them.
    keys: Vec<(u64, u64, u32)>,
}

#[derive(Debug, Clone, Copy)]
enum Fate {
    Keep,
    Remove,
    Become(Particle),
}

/// The sticking geometry of a scene: radius, periods, active dimensions, halo width.
#[derive(Debug, Clone)]
pub struct Sticking {
    /// Sticking radius (radius mode).
    pub r: f64,
    period: [f64; 3],
    active: [bool; 3],
    /// Width of the halo in cells: ceil(2r/dx) + 1 along each active dimension.
    pub halo: [i64; 3],
}

impl Sticking {
    /// The search set-up for radius `r` in `dom`.
    pub fn new(dom: &Domain, r: f64) -> Sticking {
        let period = std::array::from_fn(|d| {
            if dom.active[d] && dom.bc[d][0] == Boundary::Periodic {
                dom.hi[d] - dom.lo[d]
            } else {
                0.0
            }
        });
        let halo = std::array::from_fn(|d| {
            if dom.active[d] {
                (2.0 * r / dom.dx[d]).ceil() as i64 + 1
            } else {
                0
            }
        });
        Sticking {
            r,
            period,
            active: dom.active,
            halo,
        }
    }

    /// One round of the radius rule on block `g` holding `p`, with the halo copies `halo`.
    /// Applies the merges whose aggregate this block builds, removes the particles merged
    /// into another block's aggregate, and returns the number of merges it built.
    pub fn radius_round(
        &self,
        dom: &Domain,
        g: &BlockGeom,
        p: &mut Particles,
        halo: &[Halo],
        w: &mut StickWork,
    ) -> u64 {
        let nloc = p.len();
        let n = nloc + halo.len();
        // The cell list: bins of width >= r over the block and its halo (in the block's
        // frame), about two entries per bin when the particles are dense.
        let nd = self.active.iter().filter(|&&a| a).count().max(1) as i32;
        let mut region = 1.0;
        let mut x0 = [0.0; 3];
        let mut span = [0.0; 3];
        for d in (0..3).filter(|&d| self.active[d]) {
            x0[d] = dom.lo[d] + (g.off[d] as f64 - self.halo[d] as f64) * dom.dx[d];
            span[d] = (g.n[d] as f64 + 2.0 * self.halo[d] as f64) * dom.dx[d];
            region *= span[d];
        }
        let target = (2.0 * region / n.max(1) as f64).powf(1.0 / nd as f64);
        let mut nbin = [1i64; 3];
        let mut inv_bw = [0.0; 3];
        for d in (0..3).filter(|&d| self.active[d]) {
            let bw = self.r.max(target);
            nbin[d] = ((span[d] / bw).floor() as i64).max(1);
            inv_bw[d] = nbin[d] as f64 / span[d];
        }
        let nbins = (nbin[0] * nbin[1] * nbin[2]) as usize;
        let bin_of = |x: &[f64; 3]| -> u32 {
            let mut b = [0i64; 3];
            for d in 0..3 {
                if self.active[d] {
                    b[d] = (((x[d] - x0[d]) * inv_bw[d]).floor() as i64).clamp(0, nbin[d] - 1);
                }
            }
            (b[0] + nbin[0] * (b[1] + nbin[1] * b[2])) as u32
        };
        let pos = |k: usize| -> [f64; 3] {
            if k < nloc {
                [p.x[0][k], p.x[1][k], p.x[2][k]]
            } else {
                halo[k - nloc].p.x
            }
        };
        let id_of = |k: usize| -> u64 {
            if k < nloc {
                p.id[k]
            } else {
                halo[k - nloc].p.id
            }
        };
        w.bin.clear();
        for k in 0..n {
            let x = pos(k);
            let xb = if k < nloc {
                x
            } else {
                let s = halo[k - nloc].shift;
                [x[0] + s[0], x[1] + s[1], x[2] + s[2]]
            };
            w.bin.push(bin_of(&xb));
        }
        w.start.clear();
        w.start.resize(nbins + 1, 0);
        for &b in &w.bin {
            w.start[b as usize + 1] += 1;
        }
        for i in 0..nbins {
            w.start[i + 1] += w.start[i];
        }
        w.fill.clear();
        w.fill.extend_from_slice(&w.start[..nbins]);
        w.spos.resize(n, [0.0; 3]);
        w.sid.resize(n, 0);
        w.sent.resize(n, 0);
        w.place.resize(n, 0);
        for k in 0..n {
            let f = &mut w.fill[w.bin[k] as usize];
            let s = *f as usize;
            *f += 1;
            w.spos[s] = pos(k);
            w.sid[s] = id_of(k);
            w.sent[s] = k as u32;
            w.place[k] = s as u32;
        }
        w.nn.clear();
        w.nn.resize(n, UNKNOWN);
        let r2 = self.r * self.r;
        // Only the neighbour bins that the ball of radius r around the particle reaches are
        // read (with a relative margin far above rounding, so no partner is ever missed: the
        // result does not depend on the bin layout, which differs between decompositions).
        let reach = self.r * (1.0 + 1e-9);
        let bw: [f64; 3] = std::array::from_fn(|d| if self.active[d] { 1.0 / inv_bw[d] } else { 0.0 });
        let nearest = |k: usize, w: &StickWork| -> u32 {
            let s0 = w.place[k] as usize;
            let b = w.bin[k] as i64;
            let (a, aid) = (w.spos[s0], w.sid[s0]);
            let xb = if k < nloc {
                a
            } else {
                let s = halo[k - nloc].shift;
                [a[0] + s[0], a[1] + s[1], a[2] + s[2]]
            };
            let bc = [b % nbin[0], (b / nbin[0]) % nbin[1], b / (nbin[0] * nbin[1])];
            let mut best = (f64::INFINITY, u64::MAX, NONE);
            let rng = |d: usize| -> (i64, i64) {
                if self.active[d] {
                    let lo_edge = x0[d] + bc[d] as f64 * bw[d];
                    let lo = if xb[d] - lo_edge < reach {
                        (bc[d] - 1).max(0)
                    } else {
                        bc[d]
                    };
                    let hi = if lo_edge + bw[d] - xb[d] < reach {
                        (bc[d] + 1).min(nbin[d] - 1)
                    } else {
                        bc[d]
                    };
                    (lo, hi)
                } else {
                    (0, 0)
                }
            };
            let ((x0, x1), (y0, y1), (z0, z1)) = (rng(0), rng(1), rng(2));
            for bz in z0..=z1 {
                for by in y0..=y1 {
                    // Bins x0..=x1 of one row are contiguous in the sorted arrays.
                    let row = nbin[0] * (by + nbin[1] * bz);
                    let (lo, hi) = (
                        w.start[(row + x0) as usize] as usize,
                        w.start[(row + x1 + 1) as usize] as usize,
                    );
                    for c in lo..hi {
                        let qid = w.sid[c];
                        if qid == aid {
                            continue;
                        }
                        let s = separation(&a, &w.spos[c], &self.period, &self.active);
                        let d2 = s[0] * s[0] + s[1] * s[1] + s[2] * s[2];
                        if d2 < r2 && (d2 < best.0 || (d2 == best.0 && qid < best.1)) {
                            best = (d2, qid, w.sent[c]);
                        }
                    }
                }
            }
            best.2
        };
        w.fate.clear();
        w.fate.resize(nloc, Fate::Keep);
        let mut merges = 0u64;
        // Own particles in bin order, so that the searches walk memory in order.
        for si in 0..n {
            let i = w.sent[si] as usize;
            if i >= nloc {
                continue;
            }
            if w.nn[i] == UNKNOWN {
                w.nn[i] = nearest(i, w);
            }
            let j = w.nn[i];
            if j == NONE {
                continue;
            }
            let j = j as usize;
            if w.nn[j] == UNKNOWN {
                w.nn[j] = nearest(j, w);
            }
            let back = w.nn[j];
            if back == NONE || id_of(back as usize) != p.id[i] {
                continue;
            }
            let (a, b) = (p.get(i), if j < nloc { p.get(j) } else { halo[j - nloc].p });
            if a.id < b.id {
                let s = separation(&a.x, &b.x, &self.period, &self.active);
                w.fate[i] = Fate::Become(merge_pair(&a, &b, &s));
                merges += 1;
            } else {
                w.fate[i] = Fate::Remove;
            }
        }
        apply_fates(p, &w.fate);
        merges
    }
}

/// Applies the outcome of a pass to the block's particles: merged records replace their
/// first part, absorbed particles are removed; the order of the rest is kept.
fn apply_fates(p: &mut Particles, fate: &[Fate]) {
    if fate.iter().all(|f| matches!(f, Fate::Keep)) {
        return;
    }
    let mut k = 0;
    for i in 0..p.len() {
        let rec = match fate[i] {
            Fate::Remove => continue,
            Fate::Keep => p.get(i),
            Fate::Become(q) => q,
        };
        p.set(k, &rec);
        k += 1;
    }
    p.truncate(k);
}

/// The `cell` rule on one block: every group of particles in the same cell becomes one
/// aggregate (its parts combined in id order). Returns the particles removed.
pub fn stick_cells(dom: &Domain, p: &mut Particles, w: &mut StickWork) -> u64 {
    let n = p.len();
    w.keys.clear();
    for i in 0..n {
        let key = super::global_cell(dom, [p.x[0][i], p.x[1][i], p.x[2][i]]);
        w.keys.push((key, p.id[i], i as u32));
    }
    w.keys.sort_unstable();
    w.fate.clear();
    w.fate.resize(n, Fate::Keep);
    let mut merges = 0u64;
    let mut s = 0;
    while s < n {
        let mut e = s + 1;
        while e < n && w.keys[e].0 == w.keys[s].0 {
            e += 1;
        }
        if e - s > 1 {
            let first = w.keys[s].2 as usize;
            let mut agg = p.get(first);
            // Mass-weighted sums in id order; positions relative to the first part.
            let (mut m, mut mx, mut mv, mut mr) = (0.0, [0.0; 3], [0.0; 3], 0.0);
            let mut mono = 0u64;
            let mut grain = 0.0;
            for k in s..e {
                let q = p.get(w.keys[k].2 as usize);
                m += q.mass;
                for d in 0..3 {
                    mx[d] += q.mass * (q.x[d] - agg.x[d]);
                    mv[d] += q.mass * q.v[d];
                }
                mr += q.mass * q.rg * q.rg;
                mono += q.monomers;
                grain += q.grain_mass;
            }
            let xc: [f64; 3] = std::array::from_fn(|d| agg.x[d] + mx[d] / m);
            // Second moment about the centre of mass.
            let mut mr2 = mr;
            for k in s..e {
                let q = p.get(w.keys[k].2 as usize);
                let r2: f64 = (0..3)
                    .filter(|&d| dom.active[d])
                    .map(|d| (q.x[d] - xc[d]).powi(2))
                    .sum();
                mr2 += q.mass * r2;
            }
            agg.mass = m;
            agg.x = xc;
            agg.v = mv.map(|x| x / m);
            agg.monomers = mono;
            agg.rg = (mr2 / m).sqrt();
            agg.grain_mass = grain;
            w.fate[first] = Fate::Become(agg);
            for k in s + 1..e {
                w.fate[w.keys[k].2 as usize] = Fate::Remove;
            }
            merges += (e - s - 1) as u64;
        }
        s = e;
    }
    apply_fates(p, &w.fate);
    merges
}

/// The sticking radius of a scene in length units (default: the smallest cell width).
pub fn sticking_radius(dom: &Domain, pc: &ParticlesCfg) -> f64 {
    let dx_min = (0..3)
        .filter(|&d| dom.active[d])
        .map(|d| dom.dx[d])
        .fold(f64::INFINITY, f64::min);
    pc.sticking.radius_in(dx_min)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn part(id: u64, m: f64, x: [f64; 3], v: [f64; 3]) -> Particle {
        Particle {
            id,
            mass: m,
            x,
            v,
            monomers: 1,
            rg: 0.0,
            grain_mass: m,
        }
    }

    #[test]
    fn separation_is_antisymmetric_across_the_period() {
        let per = [1.0, 0.0, 0.0];
        let act = [true, true, false];
        let a = [0.01, 0.3, 0.0];
        let b = [0.97, 0.31, 0.0];
        let s = separation(&a, &b, &per, &act);
        let t = separation(&b, &a, &per, &act);
        assert!((s[0] + 0.04).abs() < 1e-15 && (s[1] - 0.01).abs() < 1e-15);
        assert_eq!(s.map(|x| -x), t);
    }

    #[test]
    fn merge_conserves_mass_momentum_and_combines_gyration() {
        let a = part(3, 1.0, [0.0; 3], [1.0, 0.0, 0.0]);
        let b = part(7, 3.0, [0.4, 0.0, 0.0], [-1.0, 2.0, 0.0]);
        let s = [0.4, 0.0, 0.0];
        let c = merge_pair(&a, &b, &s);
        assert_eq!((c.id, c.monomers), (3, 2));
        assert_eq!(c.mass, 4.0);
        assert!((c.x[0] - 0.3).abs() < 1e-15);
        assert!((c.mass * c.v[0] - (1.0 - 3.0)).abs() < 1e-15 && (c.mass * c.v[1] - 6.0).abs() < 1e-15);
        // Two point masses 1 and 3 at distance 0.4: Rg^2 = 1*3*0.16/16.
        assert!((c.rg - (0.03f64).sqrt()).abs() < 1e-15);
        // A third monomer at the centre of mass adds no spread but lowers the mean square.
        let d = part(9, 4.0, c.x, [0.0; 3]);
        let e = merge_pair(&c, &d, &[0.0; 3]);
        assert!((e.rg * e.rg - 0.03 * 0.5).abs() < 1e-15);
    }

    /// The radius rule of the cell-list search against a direct O(N^2) implementation of the
    /// same rule (mutual nearest neighbours closer than r, ties by id, in rounds), on one
    /// block without halo: the same aggregates to the last bit.
    #[test]
    fn radius_rounds_match_direct_search() {
        use crate::mesh::{Decomposition, Domain};
        for (count, r_cells) in [(3000usize, 1.3), (800, 0.2), (4000, 3.0)] {
            let n = 32;
            let dom = Domain {
                ndim: 2,
                n: [n, n, 1],
                lo: [0.0; 3],
                hi: [1.0; 3],
                dx: [1.0 / n as f64, 1.0 / n as f64, 1.0],
                active: [true, true, false],
                bc: [[Boundary::Outflow; 2], [Boundary::Outflow; 2], [Boundary::Periodic; 2]],
                shear_periodic: false,
            };
            let dec = Decomposition::new(&dom, Some(&[1, 1]), 1).unwrap();
            let g = &dec.blocks[0];
            let r = r_cells / n as f64;
            let st = Sticking::new(&dom, r);
            // A small LCG: positions in the unit square, unequal masses.
            let mut seed = 12345u64;
            let mut rnd = || {
                seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                (seed >> 11) as f64 / (1u64 << 53) as f64
            };
            let mut set: Vec<Particle> = (0..count as u64)
                .map(|id| part(id, 0.5 + rnd(), [rnd(), rnd(), 0.5], [rnd() - 0.5, rnd() - 0.5, 0.0]))
                .collect();
            let mut p = Particles::default();
            for q in &set {
                p.push(q);
            }
            let mut w = StickWork::default();
            while st.radius_round(&dom, g, &mut p, &[], &mut w) > 0 {}
            // Direct search.
            let none = [0.0; 3];
            loop {
                let nn: Vec<Option<usize>> = (0..set.len())
                    .map(|i| {
                        let mut best: Option<(f64, u64, usize)> = None;
                        for j in 0..set.len() {
                            if j == i {
                                continue;
                            }
                            let s = separation(&set[i].x, &set[j].x, &none, &dom.active);
                            let d2 = s[0] * s[0] + s[1] * s[1] + s[2] * s[2];
                            if d2 < r * r && best.is_none_or(|b| (d2, set[j].id) < (b.0, b.1)) {
                                best = Some((d2, set[j].id, j));
                            }
                        }
                        best.map(|b| b.2)
                    })
                    .collect();
                let mut next = Vec::new();
                let mut merged = 0;
                for i in 0..set.len() {
                    match nn[i] {
                        Some(j) if nn[j] == Some(i) => {
                            if set[i].id < set[j].id {
                                let s = separation(&set[i].x, &set[j].x, &none, &dom.active);
                                next.push(merge_pair(&set[i], &set[j], &s));
                                merged += 1;
                            }
                        }
                        _ => next.push(set[i]),
                    }
                }
                set = next;
                if merged == 0 {
                    break;
                }
            }
            let mut got: Vec<Particle> = (0..p.len()).map(|i| p.get(i)).collect();
            got.sort_by_key(|q| q.id);
            set.sort_by_key(|q| q.id);
            assert_eq!(got.len(), set.len(), "{count} particles, r = {r_cells} cells");
            assert!(set.len() < count, "no merges");
            for (a, b) in got.iter().zip(&set) {
                assert_eq!(a, b, "{count} particles, r = {r_cells} cells");
            }
        }
    }
}
