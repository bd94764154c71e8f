//! Ghost-cell exchange: the only place that moves field data between blocks and ranks.
//!
//! An exchange fills the ghost layers of one dimension `d` of every local block: from the
//! neighbouring block's interior (a copy when it is local, one non-blocking message per
//! neighbouring rank otherwise, carrying every slab that rank pair needs), or from the
//! block's own interior at a physical boundary (outflow: zero gradient; reflecting: mirror,
//! with per-variable signs). Slabs span either the interior of the transverse dimensions, or
//! with `corners` their ghosts too; exchanging x, then y, then z with corners fills edge and
//! corner ghosts as well.
//!
//! The code knows nothing of physics: arrays are `nvar` variables of the block layout of
//! [`crate::mesh::BlockGeom`], and reflection signs come from the caller.
//!
//! Owns every MPI message of field and particle data (ghost layers, particle migration and
//! halos). No physics here: it copies the variables and particles it is handed, with the
//! signs a boundary asks for; it imports only the mesh.

pub mod blocks;
pub mod particles;
mod shear;

use mpi::request::scope;
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use smallvec::SmallVec;

use crate::mesh::{BlockGeom, Boundary, Decomposition, Domain};

/// One ghost slab to fill: ghost side `side` (0 low, 1 high) of local block `dst`.
#[derive(Debug, Clone, Copy)]
struct Slab {
    /// Local index of the receiving block.
    dst: usize,
    /// Local index of the sending block (same rank) or its global id (other rank).
    src: usize,
    side: usize,
}

#[derive(Debug, Default)]
struct Peer {
    rank: i32,
    /// Slabs in message order (sorted by receiving block global id, then side).
    slabs: Vec<Slab>,
    buf: Vec<f64>,
}

#[derive(Debug, Default)]
struct DirPlan {
    local: Vec<Slab>,
    sends: Vec<Peer>,
    recvs: Vec<Peer>,
    /// (local block, side, boundary kind).
    physical: Vec<(usize, usize, Boundary)>,
}

/// The exchange pattern of this rank's blocks, built once from the decomposition.
#[derive(Debug)]
pub struct GhostExchange {
    plans: [DirPlan; 3],
    geom: BlockGeom,
    active: [bool; 3],
    /// Ghost layers filled per side (at most the blocks' ghost width).
    depth: usize,
    /// Number of MPI messages sent so far (diagnostics).
    pub messages: u64,
    /// Number of f64 values sent over MPI so far.
    pub values_sent: u64,
    /// The shear-periodic x faces' part, when the domain has them.
    shear: Option<shear::ShearPlan>,
    /// Global ids of the local blocks.
    local_ids: Vec<usize>,
}

/// A box of cells in ghost-inclusive block indices, per dimension [lo, hi).
type Range3 = [[usize; 2]; 3];

impl GhostExchange {
    /// The plan of `rank` for decomposition `dec` of `dom`.
    pub fn new(dom: &Domain, dec: &Decomposition, rank: usize) -> GhostExchange {
        let local = dec.local_blocks(rank);
        let lidx = |g: usize| local.iter().position(|&b| b == g);
        let mut plans: [DirPlan; 3] = Default::default();
        for d in 0..3 {
            if !dom.active[d] {
                continue;
            }
            let plan = &mut plans[d];
            // Receives: for each local block and side, who provides the slab.
            let mut recv: std::collections::BTreeMap<usize, Vec<Slab>> = Default::default();
            // Shear-periodic x faces are filled by the shear plan.
            let wraps = |g: usize, side: usize| {
                d == 0 && dom.shear_periodic && {
                    let bx = dec.blocks[g].bidx[0];
                    (side == 0 && bx == 0) || (side == 1 && bx + 1 == dec.nb[0])
                }
            };
            for (li, &g) in local.iter().enumerate() {
                for side in 0..2 {
                    if wraps(g, side) {
                        continue;
                    }
                    match dec.neighbour(dom, g, d, side) {
                        None => plan.physical.push((li, side, dom.bc[d][side])),
                        Some(nb) => {
                            if let Some(ls) = lidx(nb) {
                                plan.local.push(Slab { dst: li, src: ls, side });
                            } else {
                                recv.entry(dec.owner[nb])
                                    .or_default()
                                    .push(Slab { dst: li, src: nb, side });
                            }
                        }
                    }
                }
            }
            // Sends: every remote block whose ghost slab is fed by one of ours, in the order
            // the receiver expects (its block id, then side).
            let mut send: std::collections::BTreeMap<usize, Vec<(usize, usize, usize)>> = Default::default();
            for g in 0..dec.blocks.len() {
                if dec.owner[g] == rank {
                    continue;
                }
                for side in 0..2 {
                    if wraps(g, side) {
                        continue;
                    }
                    if let Some(nb) = dec.neighbour(dom, g, d, side) {
                        if let Some(ls) = lidx(nb) {
                            send.entry(dec.owner[g]).or_default().push((g, side, ls));
                        }
                    }
                }
            }
            for (r, slabs) in recv {
                plan.recvs.push(Peer {
                    rank: r as i32,
                    slabs,
                    buf: Vec::new(),
                });
            }
            for (r, mut items) in send {
                items.sort();
                let slabs = items
                    .into_iter()
                    .map(|(g, side, ls)| Slab { dst: g, src: ls, side })
                    .collect();
                plan.sends.push(Peer {
                    rank: r as i32,
                    slabs,
                    buf: Vec::new(),
                });
            }
        }
        GhostExchange {
            plans,
            depth: crate::mesh::NG,
            geom: dec.blocks[0].clone(),
            active: dom.active,
            messages: 0,
            values_sent: 0,
            shear: dom.shear_periodic.then(|| shear::ShearPlan::new(dom, dec, rank)),
            local_ids: local,
        }
    }

    /// Sets the shift in y, in cells, between a cell and its image across a shear-periodic
    /// x face (the accumulated shear q Omega L_x t over the cell width): the image of (x, y)
    /// beyond the high face is the cell at (x - L_x, y + offset). No effect without such faces.
    pub fn set_shear_offset(&mut self, offset: f64) {
        if let Some(p) = self.shear.as_mut() {
            p.offset = offset;
        }
    }

    /// Fills only the shear-periodic x faces' first ghost layer of `arrays` (variables
    /// `vars`, interior rows), from the layer next to the opposite face remapped by the shear
    /// offset: for arrays that hold a face's values in the cells beside it (the face fluxes
    /// of a sweep). No effect without such faces.
    pub fn shear_faces<T: AsRef<[f64]> + AsMut<[f64]>>(
        &mut self,
        comm: &SimpleCommunicator,
        arrays: &mut [T],
        vars: std::ops::Range<usize>,
    ) {
        self.fill_shear(comm, false, arrays, vars, 1);
    }

    /// The local index of local block `g` (global id).
    fn local_index(&self, g: usize) -> usize {
        self.local_ids.iter().position(|&b| b == g).expect("a local block")
    }

    /// Ghost layers along `e` that an exchange of `depth` layers fills (0 along inactive
    /// dimensions).
    fn w(&self, e: usize, depth: usize) -> usize {
        depth.min(self.geom.ng[e])
    }

    /// Transverse extent of slabs normal to `d`.
    fn base_range(&self, d: usize, corners: bool, depth: usize) -> Range3 {
        let g = &self.geom;
        let mut r = [[0; 2]; 3];
        for e in 0..3 {
            let w = self.w(e, depth);
            r[e] = if corners || e == d {
                [g.ng[e] - w, g.ng[e] + g.n[e] + w]
            } else {
                [g.ng[e], g.ng[e] + g.n[e]]
            };
        }
        r
    }

    /// The ghost cells of side `side` along `d`.
    fn ghost_range(&self, d: usize, side: usize, corners: bool, depth: usize) -> Range3 {
        let g = &self.geom;
        let w = self.w(d, depth);
        let mut r = self.base_range(d, corners, depth);
        r[d] = if side == 0 {
            [g.ng[d] - w, g.ng[d]]
        } else {
            [g.ng[d] + g.n[d], g.ng[d] + g.n[d] + w]
        };
        r
    }

    /// The interior cells of the neighbour that feed ghost side `side` along `d`.
    fn source_range(&self, d: usize, side: usize, corners: bool, depth: usize) -> Range3 {
        let g = &self.geom;
        let w = self.w(d, depth);
        let mut r = self.base_range(d, corners, depth);
        r[d] = if side == 0 {
            [g.ng[d] + g.n[d] - w, g.ng[d] + g.n[d]]
        } else {
            [g.ng[d], g.ng[d] + w]
        };
        r
    }

    fn slab_len(&self, d: usize, corners: bool, nvar: usize, depth: usize) -> usize {
        let r = self.ghost_range(d, 0, corners, depth);
        nvar * (0..3).map(|e| r[e][1] - r[e][0]).product::<usize>()
    }

    /// Fills the ghosts along `d` of every local block array in `arrays` (each `nvar`
    /// variables of the common block layout). `signs[v]` multiplies variable `v` when mirrored
    /// at a reflecting face. Collective over `comm` for ranks that share block faces.
    pub fn exchange<T: AsRef<[f64]> + AsMut<[f64]>>(
        &mut self,
        comm: &SimpleCommunicator,
        d: usize,
        corners: bool,
        arrays: &mut [T],
        nvar: usize,
        signs: &[f64],
    ) {
        let depth = self.depth;
        self.exchange_vars(comm, d, corners, arrays, 0..nvar, depth, signs);
    }

    /// Like [`GhostExchange::exchange`] for the variables `vars` only and the `depth` ghost
    /// layers next to each face (at most the pattern's depth). With `corners`, the slabs span
    /// the transverse ghosts to the same depth: those must have been filled first, to the
    /// depth the caller reads.
    #[allow(clippy::too_many_arguments)]
    pub fn exchange_vars<T: AsRef<[f64]> + AsMut<[f64]>>(
        &mut self,
        comm: &SimpleCommunicator,
        d: usize,
        corners: bool,
        arrays: &mut [T],
        vars: std::ops::Range<usize>,
        depth: usize,
        signs: &[f64],
    ) {
        self.exchange_overlapped(comm, d, corners, arrays, vars, depth, signs, |_, _| {});
    }

    /// Like [`GhostExchange::exchange_vars`], running `work` on the arrays while the messages
    /// travel: after the sends are packed, the receives and sends posted and the local and
    /// physical ghosts filled, and before the wait for the messages and the unpacking. So
    /// the cells the exchange reads (the interior within `depth` of the faces normal to `d`,
    /// with `corners` their transverse ghosts too) must be final before the call, and `work`
    /// must neither change them nor read or write the ghosts along `d` (a write there would
    /// survive on local and physical faces and be overwritten on remote ones). `work` gets a
    /// `poll` to call now and then, which tests the messages so that the MPI library moves
    /// them on.
    #[allow(clippy::too_many_arguments)]
    pub fn exchange_overlapped<T: AsRef<[f64]> + AsMut<[f64]>>(
        &mut self,
        comm: &SimpleCommunicator,
        d: usize,
        corners: bool,
        arrays: &mut [T],
        vars: std::ops::Range<usize>,
        depth: usize,
        signs: &[f64],
        work: impl FnOnce(&mut [T], &mut dyn FnMut()),
    ) {
        let depth = depth.min(self.depth);
        if !self.active[d] || depth == 0 || vars.is_empty() {
            work(arrays, &mut || {});
            return;
        }
        let slab = self.slab_len(d, corners, vars.len(), depth);
        let len = self.geom.len;
        let tag = d as i32;
        let gr = [
            self.ghost_range(d, 0, corners, depth),
            self.ghost_range(d, 1, corners, depth),
        ];
        let sr = [
            self.source_range(d, 0, corners, depth),
            self.source_range(d, 1, corners, depth),
        ];
        let geom = self.geom.clone();
        let mut plan = std::mem::take(&mut self.plans[d]);
        // Pack.
        for p in plan.sends.iter_mut() {
            p.buf.resize(slab * p.slabs.len(), 0.0);
            let mut o = 0;
            for s in &p.slabs {
                o += pack(
                    &geom,
                    arrays[s.src].as_ref(),
                    vars.clone(),
                    len,
                    &sr[s.side],
                    &mut p.buf[o..],
                );
            }
        }
        for p in plan.recvs.iter_mut() {
            p.buf.resize(slab * p.slabs.len(), 0.0);
        }
        let mut sent = 0u64;
        scope(|sc| {
            // Request lists on the stack: no allocation per exchange (a block face has at
            // most a few neighbour ranks per direction).
            let mut reqs: SmallVec<[_; 8]> = SmallVec::new();
            for p in plan.recvs.iter_mut() {
                reqs.push(
                    comm.process_at_rank(p.rank)
                        .immediate_receive_into_with_tag(sc, &mut p.buf[..], tag),
                );
            }
            let mut sreqs: SmallVec<[_; 8]> = SmallVec::new();
            for p in plan.sends.iter() {
                sent += p.buf.len() as u64;
                sreqs.push(
                    comm.process_at_rank(p.rank)
                        .immediate_send_with_tag(sc, &p.buf[..], tag),
                );
            }
            // Local copies and physical boundaries overlap the messages: they fill other
            // ghost slabs than the messages do, from interior cells (blocks are at least as
            // thick as the ghost depth, so the layers a physical face copies from are never
            // ghosts this exchange fills).
            for s in &plan.local {
                copy_box(&geom, arrays, s.src, s.dst, vars.clone(), len, &sr[s.side], &gr[s.side]);
            }
            for &(b, side, kind) in &plan.physical {
                physical_fill(
                    &geom,
                    arrays[b].as_mut(),
                    vars.clone(),
                    len,
                    d,
                    side,
                    kind,
                    &gr[side],
                    signs,
                );
            }
            let mut reqs: SmallVec<[_; 8]> = reqs.into_iter().map(Some).collect();
            let mut sreqs: SmallVec<[_; 8]> = sreqs.into_iter().map(Some).collect();
            let mut poll = || {
                for q in reqs.iter_mut() {
                    *q = q.take().and_then(|r| r.test().err());
                }
                for q in sreqs.iter_mut() {
                    *q = q.take().and_then(|r| r.test().err());
                }
            };
            work(arrays, &mut poll);
            for r in reqs.into_iter().flatten() {
                r.wait();
            }
            for r in sreqs.into_iter().flatten() {
                r.wait();
            }
        });
        self.messages += plan.sends.len() as u64;
        self.values_sent += sent;
        for p in &plan.recvs {
            let mut o = 0;
            for s in &p.slabs {
                o += unpack(
                    &geom,
                    arrays[s.dst].as_mut(),
                    vars.clone(),
                    len,
                    &gr[s.side],
                    &p.buf[o..],
                );
            }
        }
        self.plans[d] = plan;
        if d == 0 {
            self.fill_shear(comm, corners, arrays, vars, depth);
        }
    }
}

fn pack(g: &BlockGeom, a: &[f64], vars: std::ops::Range<usize>, len: usize, r: &Range3, out: &mut [f64]) -> usize {
    let mut o = 0;
    let w = r[0][1] - r[0][0];
    for v in vars.clone() {
        for k in r[2][0]..r[2][1] {
            for j in r[1][0]..r[1][1] {
                let s = v * len + g.idx(r[0][0], j, k);
                out[o..o + w].copy_from_slice(&a[s..s + w]);
                o += w;
            }
        }
    }
    o
}

fn unpack(g: &BlockGeom, a: &mut [f64], vars: std::ops::Range<usize>, len: usize, r: &Range3, inp: &[f64]) -> usize {
    let mut o = 0;
    let w = r[0][1] - r[0][0];
    for v in vars.clone() {
        for k in r[2][0]..r[2][1] {
            for j in r[1][0]..r[1][1] {
                let s = v * len + g.idx(r[0][0], j, k);
                a[s..s + w].copy_from_slice(&inp[o..o + w]);
                o += w;
            }
        }
    }
    o
}

#[allow(clippy::too_many_arguments)]
fn copy_box<T: AsRef<[f64]> + AsMut<[f64]>>(
    g: &BlockGeom,
    arrays: &mut [T],
    src: usize,
    dst: usize,
    vars: std::ops::Range<usize>,
    len: usize,
    sr: &Range3,
    dr: &Range3,
) {
    let w = sr[0][1] - sr[0][0];
    let di = [
        dr[0][0] as isize - sr[0][0] as isize,
        dr[1][0] as isize - sr[1][0] as isize,
        dr[2][0] as isize - sr[2][0] as isize,
    ];
    let shift = di[0] + g.nt[0] as isize * (di[1] + g.nt[1] as isize * di[2]);
    for v in vars.clone() {
        for k in sr[2][0]..sr[2][1] {
            for j in sr[1][0]..sr[1][1] {
                let s = v * len + g.idx(sr[0][0], j, k);
                let t = (s as isize + shift) as usize;
                if src == dst {
                    arrays[dst].as_mut().copy_within(s..s + w, t);
                } else {
                    let (a, b) = if src < dst {
                        let (lo, hi) = arrays.split_at_mut(dst);
                        (lo[src].as_ref(), hi[0].as_mut())
                    } else {
                        let (lo, hi) = arrays.split_at_mut(src);
                        (hi[0].as_ref(), lo[dst].as_mut())
                    };
                    b[t..t + w].copy_from_slice(&a[s..s + w]);
                }
            }
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn physical_fill(
    g: &BlockGeom,
    a: &mut [f64],
    vars: std::ops::Range<usize>,
    len: usize,
    d: usize,
    side: usize,
    kind: Boundary,
    gr: &Range3,
    signs: &[f64],
) {
    let ng = g.ng[d];
    // Ghost layer q (0 = next to the face) along d, and the interior layer it copies.
    let layer = |q: usize| -> (usize, usize) {
        let (ghost, edge) = if side == 0 {
            (ng - 1 - q, ng)
        } else {
            (ng + g.n[d] + q, ng + g.n[d] - 1)
        };
        let src = match kind {
            Boundary::Outflow => edge,
            Boundary::Reflecting => {
                if side == 0 {
                    edge + q
                } else {
                    edge - q
                }
            }
            Boundary::Periodic => unreachable!("periodic faces are exchanged"),
        };
        (ghost, src)
    };
    for v in vars.clone() {
        let sign = if kind == Boundary::Reflecting { signs[v] } else { 1.0 };
        let off = v * len;
        for k in gr[2][0]..gr[2][1] {
            for j in gr[1][0]..gr[1][1] {
                if d == 0 {
                    let row = off + g.idx(0, j, k);
                    for q in 0..gr[0][1] - gr[0][0] {
                        let (lg, ls) = layer(q);
                        a[row + lg] = sign * a[row + ls];
                    }
                } else {
                    let (i0, i1) = (gr[0][0], gr[0][1]);
                    let mut c = [i0, j, k];
                    let l = c[d];
                    let q = if side == 0 { ng - 1 - l } else { l - (ng + g.n[d]) };
                    let (lg, ls) = layer(q);
                    debug_assert_eq!(lg, l);
                    c[d] = ls;
                    let t = off + g.idx(i0, j, k);
                    let s = off + g.idx(c[0], c[1], c[2]);
                    let w = i1 - i0;
                    if sign == 1.0 {
                        a.copy_within(s..s + w, t);
                    } else {
                        for x in 0..w {
                            a[t + x] = sign * a[s + x];
                        }
                    }
                }
            }
        }
    }
}
