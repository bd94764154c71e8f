//! The ghosts of shear-periodic radial faces: the image of a cell across an x face of a
//! shearing box lies shifted in y by the accumulated shear (Hawley, Gammie & Balbus 1995):
//! f(x, y) = f(x - L_x, y + delta) beyond the high face and f(x + L_x, y - delta) beyond the
//! low one, delta = q Omega L_x t. The exchange gathers, for each x face and each z row of
//! blocks, the whole periodic y column of the layers next to the opposite face (from every
//! block along y, wherever it lives), and fills the ghosts with its conservative remap by
//! delta ([`crate::mesh::remap`]). The column is assembled from interiors by global cell, so
//! the ghosts are the same bits on any decomposition.

use mpi::request::scope;
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use smallvec::SmallVec;

use super::{pack, GhostExchange, Range3};
use crate::mesh::remap::shifted_average;
use crate::mesh::{Decomposition, Domain};

/// Who sends and receives the face layers of one ghost side (0: the low x face's ghosts, fed
/// by the blocks at the high face; 1: the high face's, fed by those at the low face).
#[derive(Debug, Default)]
struct SidePlan {
    /// Local blocks whose ghosts on this side are remapped: (local index, z block index).
    recv: Vec<(usize, usize)>,
    /// Local source blocks any local receiver reads: (local index, global id).
    local: Vec<(usize, usize)>,
    /// Per peer rank: the local source blocks it reads, by global id.
    sends: Vec<(i32, Vec<usize>, Vec<f64>)>,
    /// Per peer rank: the source blocks (global ids) this rank reads from it.
    recvs: Vec<(i32, Vec<usize>, Vec<f64>)>,
}

/// The shear-periodic part of an exchange along x (built when the domain's x faces are
/// shear-periodic; the plain plan then leaves those faces out).
#[derive(Debug, Default)]
pub(super) struct ShearPlan {
    sides: [SidePlan; 2],
    /// The shift delta in y cells.
    pub(super) offset: f64,
    /// Global cells along y.
    ny: usize,
    /// Global block index along y and z, and y offset, of every block.
    bidx: Vec<[usize; 3]>,
    yoff: Vec<usize>,
    /// The column strips being assembled, one per z block index.
    strips: Vec<Vec<f64>>,
}

/// Whether block `g` lies at the x face that feeds ghost side `side`.
fn is_source(dec: &Decomposition, g: usize, side: usize) -> bool {
    let bx = dec.blocks[g].bidx[0];
    if side == 1 {
        bx == 0
    } else {
        bx + 1 == dec.nb[0]
    }
}

/// Whether block `g` has ghosts on `side` at the x face.
fn is_receiver(dec: &Decomposition, g: usize, side: usize) -> bool {
    is_source(dec, g, 1 - side)
}

impl ShearPlan {
    pub(super) fn new(dom: &Domain, dec: &Decomposition, rank: usize) -> ShearPlan {
        let local = dec.local_blocks(rank);
        let lidx = |g: usize| local.iter().position(|&b| b == g).unwrap();
        let mut sides: [SidePlan; 2] = Default::default();
        for (side, sp) in sides.iter_mut().enumerate() {
            // The z rows of blocks each rank receives on this side.
            let mut wants = vec![Vec::<usize>::new(); dec.nranks];
            for g in 0..dec.blocks.len() {
                if is_receiver(dec, g, side) {
                    let kz = dec.blocks[g].bidx[2];
                    let w = &mut wants[dec.owner[g]];
                    if !w.contains(&kz) {
                        w.push(kz);
                    }
                    if dec.owner[g] == rank {
                        sp.recv.push((lidx(g), kz));
                    }
                }
            }
            let mut sends: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
            let mut recvs: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
            for g in (0..dec.blocks.len()).filter(|&g| is_source(dec, g, side)) {
                let kz = dec.blocks[g].bidx[2];
                let owner = dec.owner[g];
                for (r, w) in wants.iter().enumerate() {
                    if !w.contains(&kz) {
                        continue;
                    }
                    match (owner == rank, r == rank) {
                        (true, true) => sp.local.push((lidx(g), g)),
                        (true, false) => sends.entry(r).or_default().push(g),
                        (false, true) => recvs.entry(owner).or_default().push(g),
                        (false, false) => {}
                    }
                }
            }
            sp.sends = sends.into_iter().map(|(r, v)| (r as i32, v, Vec::new())).collect();
            sp.recvs = recvs.into_iter().map(|(r, v)| (r as i32, v, Vec::new())).collect();
        }
        ShearPlan {
            sides,
            offset: 0.0,
            ny: dom.n[1],
            bidx: dec.blocks.iter().map(|b| b.bidx).collect(),
            yoff: dec.blocks.iter().map(|b| b.off[1]).collect(),
            strips: vec![Vec::new(); dec.nb[2]],
        }
    }
}

impl GhostExchange {
    /// Fills the ghosts of the shear-periodic x faces of the local blocks (variables `vars`,
    /// `depth` layers; with `corners` over the transverse ghosts too, the y ones from the
    /// periodic column) by the remap of the opposite face's layers by the shift set with
    /// [`GhostExchange::set_shear_offset`].
    pub(super) fn fill_shear<T: AsRef<[f64]> + AsMut<[f64]>>(
        &mut self,
        comm: &SimpleCommunicator,
        corners: bool,
        arrays: &mut [T],
        vars: std::ops::Range<usize>,
        depth: usize,
    ) {
        let Some(mut plan) = self.shear.take() else {
            return;
        };
        let geom = self.geom.clone();
        let len = geom.len;
        let (w, ng, n) = (self.w(0, depth), geom.ng, geom.n);
        let nv = vars.len();
        for side in 0..2 {
            let mut sr: Range3 = self.source_range(0, side, corners, depth);
            sr[1] = [ng[1], ng[1] + n[1]];
            let gr = self.ghost_range(0, side, corners, depth);
            let zr = sr[2][1] - sr[2][0];
            let block_len = nv * zr * n[1] * w;
            let sp = &mut plan.sides[side];
            for (_, srcs, buf) in sp.sends.iter_mut() {
                buf.resize(block_len * srcs.len(), 0.0);
                let mut o = 0;
                for &g in srcs.iter() {
                    let li = self.local_index(g);
                    o += pack(&geom, arrays[li].as_ref(), vars.clone(), len, &sr, &mut buf[o..]);
                }
            }
            for (_, srcs, buf) in sp.recvs.iter_mut() {
                buf.resize(block_len * srcs.len(), 0.0);
            }
            let tag = 16 + side as i32;
            let mut sent = 0u64;
            scope(|sc| {
                let mut reqs: SmallVec<[_; 8]> = SmallVec::new();
                for (r, _, buf) in sp.recvs.iter_mut() {
                    reqs.push(
                        comm.process_at_rank(*r)
                            .immediate_receive_into_with_tag(sc, &mut buf[..], tag),
                    );
                }
                let mut sreqs: SmallVec<[_; 8]> = SmallVec::new();
                for (r, _, buf) in sp.sends.iter() {
                    sent += buf.len() as u64;
                    sreqs.push(comm.process_at_rank(*r).immediate_send_with_tag(sc, &buf[..], tag));
                }
                for r in reqs {
                    r.wait();
                }
                for r in sreqs {
                    r.wait();
                }
            });
            self.messages += sp.sends.len() as u64;
            self.values_sent += sent;
            // Assemble the columns: strip[kz][((v zr + kk) w + i) ny + jg].
            let ny = plan.ny;
            let strip_len = nv * zr * w * ny;
            let place = |strips: &mut Vec<Vec<f64>>, g: usize, data: &[f64]| {
                let (kz, y0) = (plan.bidx[g][2], plan.yoff[g]);
                let s = &mut strips[kz];
                s.resize(strip_len, 0.0);
                let mut o = 0;
                for v in 0..nv {
                    for kk in 0..zr {
                        for jj in 0..n[1] {
                            for i in 0..w {
                                s[((v * zr + kk) * w + i) * ny + y0 + jj] = data[o];
                                o += 1;
                            }
                        }
                    }
                }
            };
            let mut tmp = vec![0.0; block_len];
            for &(li, g) in &sp.local {
                pack(&geom, arrays[li].as_ref(), vars.clone(), len, &sr, &mut tmp);
                place(&mut plan.strips, g, &tmp);
            }
            for (_, srcs, buf) in sp.recvs.iter() {
                for (q, &g) in srcs.iter().enumerate() {
                    place(&mut plan.strips, g, &buf[q * block_len..(q + 1) * block_len]);
                }
            }
            // The remap: ghosts beyond the high face read the low face's column at y + delta,
            // those beyond the low face the high face's at y - delta.
            let shift = if side == 1 { plan.offset } else { -plan.offset };
            for &(li, kz) in &sp.recv {
                let g = self.local_ids[li];
                let y0 = plan.yoff[g] as isize - ng[1] as isize;
                let s = &plan.strips[kz];
                let a = arrays[li].as_mut();
                for (v, var) in vars.clone().enumerate() {
                    for (kk, k) in (gr[2][0]..gr[2][1]).enumerate() {
                        for (i, gi) in (gr[0][0]..gr[0][1]).enumerate() {
                            let col = &s[((v * zr + kk) * w + i) * ny..][..ny];
                            let f = |q: isize| col[q.rem_euclid(ny as isize) as usize];
                            for j in gr[1][0]..gr[1][1] {
                                a[var * len + geom.idx(gi, j, k)] = shifted_average(f, y0 + j as isize, shift);
                            }
                        }
                    }
                }
            }
        }
        self.shear = Some(plan);
    }
}
