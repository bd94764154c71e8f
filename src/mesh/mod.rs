//! The Cartesian domain, its cut into equal blocks, and the assignment of blocks to ranks.
//!
//! Dimensions with more than one cell are *active*: they carry [`NG`] ghost cells on each
//! side of every block and are swept by the solver. A dimension with one cell (or one not
//! listed in `domain.n`) is inactive: no ghosts, no sweep, unit extent in the output.
//!
//! Block arrays are stored x fastest: index = i + nx_tot (j + ny_tot k) with ghost-inclusive
//! sizes, one contiguous array per variable.
//!
//! Owns the geometry (domain, blocks, ghost-inclusive indexing, owners). A kernel layer: no
//! MPI, no files, no physics; it imports only the configuration.

pub mod balance;
pub mod remap;

use crate::config::Config;
pub use crate::config::{Boundary, NG};
use crate::error::{input_err, RunError};

/// The global grid.
#[derive(Debug, Clone)]
pub struct Domain {
    /// Number of entries in `domain.n` (1, 2 or 3).
    pub ndim: usize,
    /// Cells per dimension (1 for unused).
    pub n: [usize; 3],
    /// Low corner (0 for unused dimensions).
    pub lo: [f64; 3],
    /// High corner (1 for unused dimensions).
    pub hi: [f64; 3],
    /// Cell widths.
    pub dx: [f64; 3],
    /// Dimensions that have more than one cell.
    pub active: [bool; 3],
    /// Boundary kinds, per dimension and face (low, high).
    pub bc: [[Boundary; 2]; 3],
    /// The x faces are shear-periodic (a shearing box with an azimuthal dimension): the
    /// image across a radial face lies shifted in y by the accumulated shear, which the
    /// caller hands the exchange and the particle moves.
    pub shear_periodic: bool,
}

impl Domain {
    /// The domain of a validated scene.
    pub fn from_config(cfg: &Config) -> Domain {
        let d = &cfg.domain;
        let mut n = [1; 3];
        let mut lo = [0.0; 3];
        let mut hi = [1.0; 3];
        let nd = d.n.len();
        n[..nd].copy_from_slice(&d.n);
        lo[..nd].copy_from_slice(&d.lo);
        hi[..nd].copy_from_slice(&d.hi);
        let dx = [0, 1, 2].map(|i| (hi[i] - lo[i]) / n[i] as f64);
        let active = n.map(|x| x > 1);
        Domain {
            ndim: d.n.len(),
            n,
            lo,
            hi,
            dx,
            active,
            bc: cfg.boundaries(),
            shear_periodic: cfg.shearing_box.is_some() && active[0] && active[1],
        }
    }

    /// The periodic unit box of `n` cells (for tests).
    #[cfg(test)]
    pub(crate) fn periodic_unit_box(n: [usize; 3]) -> Domain {
        Domain {
            ndim: 3,
            n,
            lo: [0.0; 3],
            hi: [1.0; 3],
            dx: n.map(|x| 1.0 / x as f64),
            active: n.map(|x| x > 1),
            bc: [[Boundary::Periodic; 2]; 3],
            shear_periodic: false,
        }
    }

    /// Total number of cells.
    pub fn ncells(&self) -> u64 {
        self.n.iter().map(|&x| x as u64).product()
    }

    /// Ghost cells per side in dimension `d`.
    pub fn ng(&self, d: usize) -> usize {
        if self.active[d] {
            NG
        } else {
            0
        }
    }

    /// Cell volume (unit extent in unused dimensions).
    pub fn cell_volume(&self) -> f64 {
        self.dx[0] * self.dx[1] * self.dx[2]
    }
}

/// Geometry of one block: where it sits and how its arrays are laid out.
#[derive(Debug, Clone)]
pub struct BlockGeom {
    /// Global block number (x fastest over the block grid).
    pub id: usize,
    /// Block coordinates in the block grid.
    pub bidx: [usize; 3],
    /// Global index of the first interior cell.
    pub off: [usize; 3],
    /// Interior cells per dimension.
    pub n: [usize; 3],
    /// Ghost cells per side per dimension.
    pub ng: [usize; 3],
    /// Ghost-inclusive sizes.
    pub nt: [usize; 3],
    /// Ghost-inclusive cell count (length of one variable's array).
    pub len: usize,
}

impl BlockGeom {
    /// Flat index of ghost-inclusive local cell (i, j, k).
    #[inline]
    pub fn idx(&self, i: usize, j: usize, k: usize) -> usize {
        i + self.nt[0] * (j + self.nt[1] * k)
    }

    /// Ghost-inclusive local cell (i, j, k) of flat index `c` (the inverse of [`Self::idx`]).
    #[inline]
    pub fn ijk(&self, c: usize) -> [usize; 3] {
        [
            c % self.nt[0],
            (c / self.nt[0]) % self.nt[1],
            c / (self.nt[0] * self.nt[1]),
        ]
    }

    /// Array strides per dimension.
    pub fn strides(&self) -> [usize; 3] {
        [1, self.nt[0], self.nt[0] * self.nt[1]]
    }

    /// Centre coordinate of local (ghost-inclusive) cell index `l` along `d`.
    pub fn x_centre(&self, dom: &Domain, d: usize, l: usize) -> f64 {
        let g = self.off[d] as f64 + l as f64 - self.ng[d] as f64;
        dom.lo[d] + (g + 0.5) * dom.dx[d]
    }
}

/// The cut of the domain into blocks and their owners.
#[derive(Debug, Clone)]
pub struct Decomposition {
    /// Blocks per dimension.
    pub nb: [usize; 3],
    /// Interior cells per block per dimension.
    pub bsize: [usize; 3],
    /// Every block of the domain.
    pub blocks: Vec<BlockGeom>,
    /// Owner rank of each block.
    pub owner: Vec<usize>,
    /// Index of each block among its owner's blocks ([`Decomposition::local_blocks`]).
    pub local_index: Vec<usize>,
    /// Number of ranks.
    pub nranks: usize,
}

impl Decomposition {
    /// Cuts `dom` into blocks (`blocks` given, or chosen for `nranks`) and assigns them to
    /// ranks along the space-filling curve, as many to each ([`balance::place`] with equal
    /// costs).
    pub fn new(dom: &Domain, blocks: Option<&[usize]>, nranks: usize) -> Result<Self, RunError> {
        let nb = match blocks {
            Some(b) => {
                let mut nb = [1; 3];
                nb[..b.len()].copy_from_slice(b);
                let total: usize = nb.iter().product();
                if total < nranks {
                    return input_err(format!(
                        "domain.blocks = {b:?} gives {total} block(s) for {nranks} ranks: every rank needs at least one block; give at least {nranks} blocks or run on fewer ranks"
                    ));
                }
                nb
            }
            None => auto_blocks(dom, nranks)?,
        };
        let bsize = [0, 1, 2].map(|d| dom.n[d] / nb[d]);
        let ng = [0, 1, 2].map(|d| dom.ng(d));
        let nt = [0, 1, 2].map(|d| bsize[d] + 2 * ng[d]);
        let mut blocks = Vec::new();
        for bk in 0..nb[2] {
            for bj in 0..nb[1] {
                for bi in 0..nb[0] {
                    let bidx = [bi, bj, bk];
                    blocks.push(BlockGeom {
                        id: blocks.len(),
                        bidx,
                        off: [0, 1, 2].map(|d| bidx[d] * bsize[d]),
                        n: bsize,
                        ng,
                        nt,
                        len: nt[0] * nt[1] * nt[2],
                    });
                }
            }
        }
        let nbt = blocks.len();
        let owner = balance::place(nb, &vec![1.0; nbt], nranks);
        let mut dec = Decomposition {
            nb,
            bsize,
            blocks,
            owner: Vec::new(),
            local_index: Vec::new(),
            nranks,
        };
        dec.set_owners(owner);
        Ok(dec)
    }

    /// Gives the blocks the owners `owner` (a rank per block id).
    pub fn set_owners(&mut self, owner: Vec<usize>) {
        assert_eq!(owner.len(), self.blocks.len(), "an owner per block");
        let mut count = vec![0; self.nranks];
        self.local_index = owner
            .iter()
            .map(|&r| {
                count[r] += 1;
                count[r] - 1
            })
            .collect();
        self.owner = owner;
    }

    /// The ids of the blocks that `rank` owns, in increasing order.
    pub fn local_blocks(&self, rank: usize) -> Vec<usize> {
        (0..self.blocks.len()).filter(|&b| self.owner[b] == rank).collect()
    }

    /// The block across face `side` (0 low, 1 high) of block `b` in dimension `d`, wrapping
    /// periodic boundaries; `None` at a physical (non-periodic) boundary.
    pub fn neighbour(&self, dom: &Domain, b: usize, d: usize, side: usize) -> Option<usize> {
        let mut idx = self.blocks[b].bidx;
        let nb = self.nb[d];
        if side == 0 {
            if idx[d] == 0 {
                if dom.bc[d][0] != Boundary::Periodic {
                    return None;
                }
                idx[d] = nb - 1;
            } else {
                idx[d] -= 1;
            }
        } else if idx[d] + 1 == nb {
            if dom.bc[d][1] != Boundary::Periodic {
                return None;
            }
            idx[d] = 0;
        } else {
            idx[d] += 1;
        }
        Some(idx[0] + self.nb[0] * (idx[1] + self.nb[1] * idx[2]))
    }
}

/// Chooses blocks per dimension for `nranks` ranks: the smallest multiple of the rank count
/// (up to 8 blocks per rank) that cuts the grid into blocks at least [`NG`] thick, and among
/// those the most cube-like cut (least block surface). When no multiple fits (e.g. 3 ranks on
/// a 64^3 grid), the block count with the best balance (at most 64 blocks per rank) is taken.
fn auto_blocks(dom: &Domain, nranks: usize) -> Result<[usize; 3], RunError> {
    for mult in 1..=8 {
        if let Some(nb) = best_cut(dom, nranks * mult) {
            return Ok(nb);
        }
    }
    let mut best: Option<([usize; 3], f64)> = None;
    for total in nranks..=64 * nranks {
        if let Some(nb) = best_cut(dom, total) {
            let per = total.div_ceil(nranks) as f64 / (total as f64 / nranks as f64);
            if best.is_none_or(|(_, b)| per < b - 1e-12) {
                best = Some((nb, per));
            }
        }
    }
    if let Some((nb, _)) = best {
        return Ok(nb);
    }
    input_err(format!(
        "cannot cut the domain {:?} into blocks for {nranks} ranks (each block needs at least {NG} cells per dimension); set domain.blocks or change the rank count",
        &dom.n[..dom.ndim]
    ))
}

/// The cut into exactly `target` blocks with the least block surface, if one exists.
fn best_cut(dom: &Domain, target: usize) -> Option<[usize; 3]> {
    let mut best: Option<([usize; 3], f64)> = None;
    for bx in divisors(dom.n[0]) {
        for by in divisors(dom.n[1]) {
            if !target.is_multiple_of(bx * by) {
                continue;
            }
            let bz = target / (bx * by);
            if !dom.n[2].is_multiple_of(bz) {
                continue;
            }
            let nb = [bx, by, bz];
            let ok = (0..3).all(|d| nb[d] == 1 || dom.n[d] / nb[d] >= NG);
            if !ok {
                continue;
            }
            let s = [0, 1, 2].map(|d| (dom.n[d] / nb[d]) as f64);
            let surf: f64 = (0..3)
                .filter(|&d| dom.active[d])
                .map(|d| s.iter().product::<f64>() / s[d])
                .sum();
            if best.is_none_or(|(_, bs)| surf < bs) {
                best = Some((nb, surf));
            }
        }
    }
    best.map(|(nb, _)| nb)
}

fn divisors(n: usize) -> Vec<usize> {
    (1..=n).filter(|d| n.is_multiple_of(*d)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dom(n: [usize; 3]) -> Domain {
        Domain::periodic_unit_box(n)
    }

    #[test]
    fn auto_is_cubic_and_balanced() {
        let d = dom([64, 64, 64]);
        let dec = Decomposition::new(&d, None, 8).unwrap();
        assert_eq!(dec.nb, [2, 2, 2]);
        let dec = Decomposition::new(&d, None, 3).unwrap();
        let counts: Vec<usize> = (0..3).map(|r| dec.local_blocks(r).len()).collect();
        let (lo, hi) = (*counts.iter().min().unwrap(), *counts.iter().max().unwrap());
        assert!(hi - lo <= 1 && lo >= 8, "3 ranks on 64^3: {counts:?}");
        let d = dom([48, 48, 48]);
        let dec = Decomposition::new(&d, None, 3).unwrap();
        assert_eq!(dec.blocks.len(), 3);
    }

    #[test]
    fn periodic_neighbours_wrap() {
        let d = dom([16, 16, 1]);
        let dec = Decomposition::new(&d, Some(&[2, 2, 1]), 1).unwrap();
        assert_eq!(dec.neighbour(&d, 0, 0, 0), Some(1));
        assert_eq!(dec.neighbour(&d, 0, 1, 1), Some(2));
        assert_eq!(dec.neighbour(&d, 3, 1, 1), Some(1));
    }
}
