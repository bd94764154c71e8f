//! Messages of particle records between neighbouring ranks: migration after a drift, and
//! halo copies for the neighbour searches. Each rank talks only to the ranks that own a block
//! next to one of its own (faces, edges and corners, periodic images included), one message
//! each way per exchange, so the cost grows with the particles that cross, not with the
//! number of ranks.

use mpi::request::scope;
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use smallvec::SmallVec;

use crate::mesh::{Decomposition, Domain};

/// The neighbour blocks (up to 26) of block `b`, with the periodic shift (in domain lengths,
/// -1, 0 or 1 per dimension) under which each is seen from `b`. A block may appear several
/// times with different shifts (periodic with few blocks). `b` itself appears with non-zero
/// shifts only.
pub fn neighbour_blocks(dom: &Domain, dec: &Decomposition, b: usize) -> Vec<(usize, [i32; 3])> {
    let mut out = Vec::new();
    let bi = dec.blocks[b].bidx;
    let r = |d: usize| if dom.active[d] { -1i32..=1 } else { 0..=0 };
    for dz in r(2) {
        for dy in r(1) {
            for dx in r(0) {
                let off = [dx, dy, dz];
                if off == [0, 0, 0] {
                    continue;
                }
                let mut idx = [0usize; 3];
                let mut shift = [0i32; 3];
                let mut ok = true;
                for d in 0..3 {
                    let n = dec.nb[d] as i64;
                    let mut c = bi[d] as i64 + off[d] as i64;
                    if c < 0 || c >= n {
                        if dom.bc[d][if c < 0 { 0 } else { 1 }] != crate::mesh::Boundary::Periodic {
                            ok = false;
                            break;
                        }
                        shift[d] = if c < 0 { -1 } else { 1 };
                        c = c.rem_euclid(n);
                    }
                    idx[d] = c as usize;
                }
                if !ok {
                    continue;
                }
                let nb = idx[0] + dec.nb[0] * (idx[1] + dec.nb[1] * idx[2]);
                if nb == b && shift == [0, 0, 0] {
                    continue;
                }
                if !out.contains(&(nb, shift)) {
                    out.push((nb, shift));
                }
            }
        }
    }
    out
}

/// The ranks this rank exchanges particle records with.
#[derive(Debug, Clone, Default)]
pub struct Peers {
    /// Neighbour ranks (other than this one), ascending.
    pub ranks: Vec<usize>,
    counts_out: Vec<u64>,
    counts_in: Vec<u64>,
}

impl Peers {
    /// The neighbour ranks of `rank`'s blocks.
    /// With shear-periodic x faces, a block at one of them also has every block at the
    /// opposite face as a neighbour (the shift of the faces moves along y).
    pub fn new(dom: &Domain, dec: &Decomposition, rank: usize) -> Peers {
        let mut ranks: Vec<usize> = dec
            .local_blocks(rank)
            .into_iter()
            .flat_map(|b| {
                let mut nbs: Vec<usize> = neighbour_blocks(dom, dec, b).into_iter().map(|(nb, _)| nb).collect();
                for side in 0..2 {
                    nbs.extend(across_shear_face(dom, dec, b, side));
                }
                nbs
            })
            .map(|nb| dec.owner[nb])
            .filter(|&r| r != rank)
            .collect();
        ranks.sort_unstable();
        ranks.dedup();
        let n = ranks.len();
        Peers {
            ranks,
            counts_out: vec![0; n],
            counts_in: vec![0; n],
        }
    }

    /// Position of `rank` among the peers.
    pub fn index(&self, rank: usize) -> Option<usize> {
        self.ranks.binary_search(&rank).ok()
    }

    /// Sends `out[i]` to peer `i` and receives into `inp[i]` from it (buffers are reused:
    /// `inp[i]` is resized to the incoming length). Collective among neighbours.
    pub fn exchange(&mut self, comm: &SimpleCommunicator, out: &[Vec<f64>], inp: &mut [Vec<f64>]) -> u64 {
        let n = self.ranks.len();
        if n == 0 {
            return 0;
        }
        for i in 0..n {
            self.counts_out[i] = out[i].len() as u64;
        }
        let tag_n = 100;
        let tag_d = 101;
        let (ranks, co, ci) = (&self.ranks, &self.counts_out, &mut self.counts_in);
        scope(|sc| {
            let mut reqs: SmallVec<[_; 16]> = SmallVec::new();
            for (c, &r) in ci.iter_mut().zip(ranks) {
                reqs.push(
                    comm.process_at_rank(r as i32)
                        .immediate_receive_into_with_tag(sc, c, tag_n),
                );
            }
            let mut sreqs: SmallVec<[_; 16]> = SmallVec::new();
            for (c, &r) in co.iter().zip(ranks) {
                sreqs.push(comm.process_at_rank(r as i32).immediate_send_with_tag(sc, c, tag_n));
            }
            for r in reqs {
                r.wait();
            }
            for r in sreqs {
                r.wait();
            }
        });
        for (b, &c) in inp.iter_mut().zip(ci.iter()) {
            b.resize(c as usize, 0.0);
        }
        let mut sent = 0u64;
        scope(|sc| {
            let mut reqs: SmallVec<[_; 16]> = SmallVec::new();
            for (b, &r) in inp.iter_mut().zip(ranks) {
                if !b.is_empty() {
                    reqs.push(
                        comm.process_at_rank(r as i32)
                            .immediate_receive_into_with_tag(sc, &mut b[..], tag_d),
                    );
                }
            }
            let mut sreqs: SmallVec<[_; 16]> = SmallVec::new();
            for (b, &r) in out.iter().zip(ranks) {
                if !b.is_empty() {
                    sent += b.len() as u64;
                    sreqs.push(
                        comm.process_at_rank(r as i32)
                            .immediate_send_with_tag(sc, &b[..], tag_d),
                    );
                }
            }
            for r in reqs {
                r.wait();
            }
            for r in sreqs {
                r.wait();
            }
        });
        sent
    }
}

/// The blocks at the domain's x face opposite to face `side` (0 low, 1 high) of block `b`,
/// when that face of `b` is a shear-periodic face of the domain (none otherwise).
pub fn across_shear_face(dom: &Domain, dec: &Decomposition, b: usize, side: usize) -> Vec<usize> {
    let bx = dec.blocks[b].bidx[0];
    let at = if side == 0 { bx == 0 } else { bx + 1 == dec.nb[0] };
    if !dom.shear_periodic || !at {
        return Vec::new();
    }
    let other = if side == 0 { dec.nb[0] - 1 } else { 0 };
    (0..dec.blocks.len())
        .filter(|&g| dec.blocks[g].bidx[0] == other)
        .collect()
}

/// The neighbourhood of each local block for halo copies: (neighbour block seen from here,
/// periodic shift of positions into that block's frame). Images across shear-periodic x
/// faces move with the shear and are found per particle ([`shear_halo_targets`]).
pub fn halo_targets(dom: &Domain, dec: &Decomposition, block: usize) -> Vec<(usize, [f64; 3])> {
    neighbour_blocks(dom, dec, block)
        .into_iter()
        .filter(|(_, s)| !(dom.shear_periodic && s[0] != 0))
        .map(|(nb, s)| {
            // `nb` lies beyond the domain edge on the `s` side of `block`: our particles
            // appear there shifted by -s domain lengths.
            (nb, [0, 1, 2].map(|d| -(s[d] as f64) * (dom.hi[d] - dom.lo[d])))
        })
        .collect()
}

/// Whether a particle at `x` (already in the frame of block `b`) has its cell within `w[d]`
/// cells outside the interior of `b` along each dimension d.
pub fn in_halo(dom: &Domain, dec: &Decomposition, b: usize, x: [f64; 3], w: [i64; 3]) -> bool {
    let g = &dec.blocks[b];
    (0..3).all(|d| {
        if !dom.active[d] {
            return true;
        }
        let c = ((x[d] - dom.lo[d]) / dom.dx[d]).floor() as i64;
        let (lo, hi) = (g.off[d] as i64, (g.off[d] + g.n[d]) as i64);
        c >= lo - w[d] && c < hi + w[d]
    })
}

/// The halo copies of a particle at `x` of block `b` across the shear-periodic x faces of
/// the domain, whose images lie shifted by ±`shear_dy` in y: every (block, shift) whose halo
/// of `w` cells holds the image (periodic images along y and z included), appended to `out`.
pub fn shear_halo_targets(
    dom: &Domain,
    dec: &Decomposition,
    b: usize,
    x: [f64; 3],
    w: [i64; 3],
    shear_dy: f64,
    out: &mut Vec<(usize, [f64; 3])>,
) {
    let len = [0, 1, 2].map(|d| dom.hi[d] - dom.lo[d]);
    let periodic_z = dom.active[2] && dom.bc[2] == [crate::mesh::Boundary::Periodic; 2];
    let zs: &[f64] = if periodic_z { &[0.0, -1.0, 1.0] } else { &[0.0] };
    for side in 0..2 {
        // Through the high face the image is at (x - L_x, y + dy), through the low one at
        // (x + L_x, y - dy).
        let (sx, sy) = if side == 1 {
            (-len[0], shear_dy)
        } else {
            (len[0], -shear_dy)
        };
        for nb in across_shear_face(dom, dec, b, side) {
            // (The shift, in [0, L_y), can take the image past either y face: several periodic
            // images along y may lie in a halo.)
            for ky in [0.0, -1.0, 1.0, -2.0, 2.0] {
                for &kz in zs {
                    let shift = [sx, sy + ky * len[1], kz * len[2]];
                    let xs = [x[0] + shift[0], x[1] + shift[1], x[2] + shift[2]];
                    if in_halo(dom, dec, nb, xs, w) && !out.contains(&(nb, shift)) {
                        out.push((nb, shift));
                    }
                }
            }
        }
    }
}
