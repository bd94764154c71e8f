//! The particles a back-reacting kick of one block visits, in the order of its deposits.
//!
//! A block's list holds its own particles and the halo copies of its neighbours' whose
//! kernels reach its interior, each with its stencil (first cell and weights), velocity and
//! mass, sorted by (the block-layout index of the stencil's first cell, id). Within a block
//! the layout index runs as the global cell (z, y, x) lexicographically, and halo copies carry
//! the positions their images have everywhere, so every interior cell receives its deposits
//! in the same order on any decomposition: the fixed order that makes the sums the same to the
//! last bit. The order is found with a counting sort over the block's cells (linear in the
//! particles and cells; a comparison sort where the block is nearly empty), ties by id within
//! a cell.
//!
//! The passes over the list, dust deposit, gather of gas and dust at each particle and the
//! deposit of what the drag took from the gas, are compiled per stencil shape (cells per
//! dimension as constants), and the gather reads one interleaved record per cell
//! ([`CellTable`]).

use super::sticking::Halo;
use super::{Kernel, Particles};
use crate::fluid::{Block, Fluid, MX, RHO};
use crate::mesh::{BlockGeom, Domain};

/// The bit of [`KickList::src`] that marks a halo copy (the rest is its index among the
/// block's halo copies).
pub const HALO: u32 = 1 << 31;

/// One block's particles and halo copies in the deposit order, with their stencils.
#[derive(Debug, Default, Clone)]
pub struct KickList {
    /// Per entry: the index of the block's own particle, or [`HALO`] with the index of the
    /// halo copy.
    pub src: Vec<u32>,
    /// Block-layout index of the stencil's first cell.
    pub cell: Vec<u32>,
    /// Whether every cell of the stencil is an interior cell of the block.
    pub inside: Vec<bool>,
    /// The stencil's weights per dimension.
    pub w: Vec<[[f64; 3]; 3]>,
    /// Velocity.
    pub v: Vec<[f64; 3]>,
    /// Mass.
    pub mass: Vec<f64>,
    /// Height (the z coordinate of the position; empty unless built with extras).
    pub z: Vec<f64>,
    /// Mass of one grain (empty unless built with extras).
    pub grain_mass: Vec<f64>,
    /// Cells of the stencil per dimension (the same for every entry).
    shape: [usize; 3],
    /// Per block-layout cell: interior.
    interior: Vec<bool>,
    /// Scratch of [`KickList::deposit_dust`]: per cell the four sums.
    acc: Vec<[f64; 4]>,
    tmp: Vec<Unsorted>,
    /// Per entry before the sort: whether its stencil is inside, its weights.
    tmp_st: Vec<(bool, [[f64; 3]; 3])>,
    /// Per halo entry before the sort: its index among the halo copies.
    tmp_halo: Vec<u32>,
    perm: Vec<(u64, u32)>,
    count: Vec<u32>,
}

/// An entry before the sort: its key.
#[derive(Debug, Clone, Copy)]
struct Unsorted {
    cell: u32,
    id: u64,
}

/// What a back-reacting kick reads at a particle's stencil: the gas density and velocity
/// (interpolated as velocity), the sound speed where asked for, the deposited dust density
/// and its mass-weighted mean velocity (the particle's own velocity where no dust is
/// deposited).
#[derive(Debug, Clone, Copy)]
pub struct AtParticle {
    /// Gas density.
    pub rho_g: f64,
    /// Gas velocity.
    pub u: [f64; 3],
    /// Gas sound speed (0 unless the table has sound speeds).
    pub cs: f64,
    /// Dust density.
    pub rho_d: f64,
    /// Mean dust velocity.
    pub vbar: [f64; 3],
}

/// Entries kicked together: their gathers, then their kicks (independent of each other, so
/// that the core overlaps them and a plain kick vectorizes), then their deposits in the
/// list's order.
pub const CHUNK: usize = 64;

/// What the kicks of up to [`CHUNK`] consecutive entries read (see [`AtParticle`]), one
/// array per quantity, indexed by the entry's place in the chunk. The dust's mean velocity
/// is left as its momentum density, to be divided by its density where the kick's loop
/// vectorizes the division ([`AtChunk::vbar`]).
#[derive(Debug, Clone)]
pub struct AtChunk {
    /// Gas density.
    pub rho_g: [f64; CHUNK],
    /// Gas velocity, per component.
    pub u: [[f64; CHUNK]; 3],
    /// Gas sound speed (0 unless the table has sound speeds).
    pub cs: [f64; CHUNK],
    /// Dust density (0 where none is deposited).
    pub rho_d: [f64; CHUNK],
    /// Dust momentum density, per component.
    pub pd: [[f64; CHUNK]; 3],
}

impl Default for AtChunk {
    fn default() -> AtChunk {
        AtChunk {
            rho_g: [0.0; CHUNK],
            u: [[0.0; CHUNK]; 3],
            cs: [0.0; CHUNK],
            rho_d: [0.0; CHUNK],
            pd: [[0.0; CHUNK]; 3],
        }
    }
}

impl AtChunk {
    /// The mean dust velocity at place `j` of the chunk, whose particle moves at `v` (its
    /// own velocity where no dust is deposited).
    #[inline(always)]
    pub fn vbar(&self, j: usize, v: [f64; 3]) -> [f64; 3] {
        let r = self.rho_d[j];
        let ir = 1.0 / r;
        let pick = |q: usize| if r <= 0.0 { v[q] } else { self.pd[q][j] * ir };
        [pick(0), pick(1), pick(2)]
    }

    /// What the entry at place `j` of the chunk, moving at `v`, reads.
    #[inline(always)]
    pub fn at(&self, j: usize, v: [f64; 3]) -> AtParticle {
        AtParticle {
            rho_g: self.rho_g[j],
            u: [self.u[0][j], self.u[1][j], self.u[2][j]],
            cs: self.cs[j],
            rho_d: self.rho_d[j],
            vbar: self.vbar(j, v),
        }
    }
}

/// Per block-layout cell the values the gather interpolates, interleaved: gas density,
/// the gas velocity's three components, dust density and the dust momentum's three.
#[derive(Debug, Default, Clone)]
pub struct CellTable {
    /// One record per cell.
    pub cells: Vec<CellRecord>,
    /// Per cell the gas sound speed (empty unless asked for).
    pub cs: Vec<f64>,
    /// Scratch: a row's inverse densities.
    inv: Vec<f64>,
}

/// One cell of a [`CellTable`], on a cache line of its own.
#[derive(Debug, Default, Clone, Copy)]
#[repr(C, align(64))]
pub struct CellRecord(pub [f64; 8]);

impl CellTable {
    /// The table of block `b` for gas `gas` and the deposited dust `dust` (density and
    /// momenta, block-layout arrays one after the other); with `sound` also the sound speed
    /// (`field` the face-centred field of an ionized gas). Only the cells a stencil of
    /// `reach` cells beyond a particle's own can touch are filled: the interior and
    /// `reach` + 1 ghost layers around it (a halo copy lies up to `reach` cells out, and its
    /// stencil one more).
    pub fn fill(&mut self, b: &Block, gas: &Fluid, field: Option<usize>, dust: &[f64], sound: bool, reach: usize) {
        let g = &b.geom;
        let len = g.len;
        let var = |q: usize| &b.u[(gas.var0 + q) * len..(gas.var0 + q + 1) * len];
        let (rho, m0, m1, m2) = (var(RHO), var(MX), var(MX + 1), var(MX + 2));
        let d = |q: usize| &dust[q * len..(q + 1) * len];
        let (d0, d1, d2, d3) = (d(0), d(1), d(2), d(3));
        self.cells.resize(len, CellRecord::default());
        if sound {
            self.cs.resize(len, 0.0);
        } else {
            self.cs.clear();
        }
        let r = |d: usize| if g.ng[d] > 0 { (reach + 1).min(g.ng[d]) } else { 0 };
        let lo: [usize; 3] = std::array::from_fn(|d| g.ng[d] - r(d));
        let hi: [usize; 3] = std::array::from_fn(|d| g.ng[d] + g.n[d] + r(d));
        for k in lo[2]..hi[2] {
            for j in lo[1]..hi[1] {
                let row = g.idx(0, j, k);
                let (c0, c1) = (row + lo[0], row + hi[0]);
                // The row's inverse densities first (a loop that vectorizes), then the records.
                self.inv.clear();
                self.inv.extend(rho[c0..c1].iter().map(|r| 1.0 / r));
                for ((c, rec), ir) in (c0..c1).zip(&mut self.cells[c0..c1]).zip(&self.inv) {
                    *rec = CellRecord([rho[c], m0[c] * ir, m1[c] * ir, m2[c] * ir, d0[c], d1[c], d2[c], d3[c]]);
                }
                if sound {
                    // (Not in the outermost ghost layer on the high sides, whose cell-centred
                    // field would need the face beyond the block: no stencil reaches it.)
                    let edge = |c: usize| {
                        let ijk = g.ijk(c);
                        (0..3).any(|d| g.ng[d] > 0 && ijk[d] + 1 == g.nt[d])
                    };
                    for c in c0..c1 {
                        self.cs[c] = if edge(c) {
                            0.0
                        } else {
                            super::push::sound_speed(b, gas, field, c, rho[c], [m0[c], m1[c], m2[c]])
                        };
                    }
                }
            }
        }
    }
}

/// Calls `$f::<NX, NY, NZ>($args)` for the stencil shape `$shape` (cells per dimension).
macro_rules! by_shape {
    ($shape:expr, $f:ident $(::<$g:ident>)? ( $($args:expr),* )) => {
        match $shape {
            [1, 1, 1] => $f::<$($g,)? 1, 1, 1>($($args),*),
            [2, 1, 1] => $f::<$($g,)? 2, 1, 1>($($args),*),
            [3, 1, 1] => $f::<$($g,)? 3, 1, 1>($($args),*),
            [1, 2, 1] => $f::<$($g,)? 1, 2, 1>($($args),*),
            [2, 2, 1] => $f::<$($g,)? 2, 2, 1>($($args),*),
            [3, 3, 1] => $f::<$($g,)? 3, 3, 1>($($args),*),
            [1, 1, 2] => $f::<$($g,)? 1, 1, 2>($($args),*),
            [2, 1, 2] => $f::<$($g,)? 2, 1, 2>($($args),*),
            [3, 1, 3] => $f::<$($g,)? 3, 1, 3>($($args),*),
            [1, 2, 2] => $f::<$($g,)? 1, 2, 2>($($args),*),
            [2, 2, 2] => $f::<$($g,)? 2, 2, 2>($($args),*),
            [3, 3, 3] => $f::<$($g,)? 3, 3, 3>($($args),*),
            [1, 3, 1] => $f::<$($g,)? 1, 3, 1>($($args),*),
            [1, 1, 3] => $f::<$($g,)? 1, 1, 3>($($args),*),
            [1, 3, 3] => $f::<$($g,)? 1, 3, 3>($($args),*),
            s => unreachable!("stencil shape {s:?}"),
        }
    };
}

/// Calls `f(cell, weight)` for every cell of the stencil with first cell `c0` and weights
/// `w`, z slowest and x fastest, the weight the product w_z w_y w_x formed as (w_z w_y) w_x.
#[inline(always)]
fn walk<const NX: usize, const NY: usize, const NZ: usize>(
    st: [usize; 2],
    c0: usize,
    w: &[[f64; 3]; 3],
    mut f: impl FnMut(usize, f64),
) {
    for kz in 0..NZ {
        for ky in 0..NY {
            let wzy = w[2][kz] * w[1][ky];
            let row = c0 + ky * st[0] + kz * st[1];
            for kx in 0..NX {
                f(row + kx, wzy * w[0][kx]);
            }
        }
    }
}

/// Calls `add(cell, weight)` for the interior cells of entry `e`'s stencil.
#[inline(always)]
fn deposit_entry<const NX: usize, const NY: usize, const NZ: usize>(
    l: &KickList,
    st: [usize; 2],
    e: usize,
    mut add: impl FnMut(usize, f64),
) {
    let inside = l.inside[e];
    walk::<NX, NY, NZ>(st, l.cell[e] as usize, &l.w[e], |c, w| {
        if inside || l.interior[c] {
            add(c, w);
        }
    });
}

fn deposit_dust_shaped<const NX: usize, const NY: usize, const NZ: usize>(
    l: &KickList,
    g: &BlockGeom,
    inv_vol: f64,
    acc: &mut [[f64; 4]],
) {
    let st = strides(g);
    for e in 0..l.src.len() {
        let m = l.mass[e] * inv_vol;
        let v = l.v[e];
        let values = [m, m * v[0], m * v[1], m * v[2]];
        deposit_entry::<NX, NY, NZ>(l, st, e, |c, w| {
            let a = &mut acc[c];
            for q in 0..4 {
                a[q] += values[q] * w;
            }
        });
    }
}

fn kick_each_shaped<const N: usize, const NX: usize, const NY: usize, const NZ: usize>(
    l: &KickList,
    g: &BlockGeom,
    t: &CellTable,
    inv_vol: f64,
    arr: &mut [f64],
    first: usize,
    f: &mut impl FnMut(std::ops::Range<usize>, &AtChunk, &mut [[f64; 4]]),
) {
    let st = strides(g);
    let len = g.len;
    let sound = !t.cs.is_empty();
    let mut at = AtChunk::default();
    let mut gain = [[0.0; 4]; CHUNK];
    let n = l.src.len();
    let mut e0 = 0;
    while e0 < n {
        let e1 = (e0 + CHUNK).min(n);
        for e in e0..e1 {
            let j = e - e0;
            let mut s = [0.0; 8];
            let mut cs = 0.0;
            walk::<NX, NY, NZ>(st, l.cell[e] as usize, &l.w[e], |c, w| {
                let r = &t.cells[c].0;
                for q in 0..8 {
                    s[q] += w * r[q];
                }
                if sound {
                    cs += w * t.cs[c];
                }
            });
            at.rho_g[j] = s[0];
            at.cs[j] = cs;
            for q in 0..3 {
                at.u[q][j] = s[1 + q];
            }
            at.rho_d[j] = if s[4] <= 0.0 { 0.0 } else { s[4] };
            for q in 0..3 {
                at.pd[q][j] = s[5 + q];
            }
        }
        f(e0..e1, &at, &mut gain[..e1 - e0]);
        for e in e0..e1 {
            let v: [f64; N] = std::array::from_fn(|q| -gain[e - e0][q] * inv_vol);
            deposit_entry::<NX, NY, NZ>(l, st, e, |c, w| {
                for q in 0..N {
                    arr[(first + q) * len + c] += v[q] * w;
                }
            });
        }
        e0 = e1;
    }
}

/// The strides of y and z of the block layout.
#[inline]
fn strides(g: &BlockGeom) -> [usize; 2] {
    [g.nt[0], g.nt[0] * g.nt[1]]
}

impl KickList {
    /// Number of entries.
    pub fn len(&self) -> usize {
        self.src.len()
    }

    /// Whether the list is empty.
    pub fn is_empty(&self) -> bool {
        self.src.is_empty()
    }

    /// The index of entry `e`'s particle among the block's own, or None for a halo copy.
    #[inline(always)]
    pub fn own_index(&self, e: usize) -> Option<usize> {
        let s = self.src[e];
        (s & HALO == 0).then_some(s as usize)
    }

    /// Takes the velocities of the entries again from `own` and `halos`, the particles the
    /// list was built from, in the same places, whose velocities alone have changed since
    /// (the stencils, masses and order stay).
    pub fn refresh_velocities(&mut self, own: &Particles, halos: &[Halo]) {
        for (v, &s) in self.v.iter_mut().zip(&self.src) {
            *v = if s & HALO == 0 {
                let i = s as usize;
                [own.v[0][i], own.v[1][i], own.v[2][i]]
            } else {
                halos[(s & !HALO) as usize].p.v
            };
        }
    }

    /// The list of block `g` holding `own` and the halo copies `halos` (positions shifted by
    /// their `shift`), for the kernel `k`; the heights and grain masses only `with_extras`
    /// (otherwise [`KickList::z`] and [`KickList::grain_mass`] are left empty).
    pub fn build(
        &mut self,
        dom: &Domain,
        k: Kernel,
        g: &BlockGeom,
        own: &Particles,
        halos: &[Halo],
        with_extras: bool,
    ) {
        let nk = match k {
            Kernel::Ngp => 1,
            Kernel::Cic => 2,
            Kernel::Tsc => 3,
        };
        self.shape = std::array::from_fn(|d| if dom.active[d] { nk } else { 1 });
        if self.interior.len() != g.len {
            self.interior = (0..g.len)
                .map(|c| {
                    let ijk = g.ijk(c);
                    (0..3).all(|d| ijk[d] >= g.ng[d] && ijk[d] < g.ng[d] + g.n[d])
                })
                .collect();
        }
        let shape = self.shape;
        let inv_dx = dom.dx.map(|d| 1.0 / d);
        let n_own = own.len();
        let halo_x = |h: &Halo| -> [f64; 3] { std::array::from_fn(|d| h.p.x[d] + h.shift[d]) };
        // The stencil and id of every entry, own particles first, found once; their order.
        self.tmp.clear();
        self.tmp_st.clear();
        for i in 0..n_own {
            let (cell, inside, w, _) = stencil(dom, inv_dx, k, g, shape, [own.x[0][i], own.x[1][i], own.x[2][i]]);
            self.tmp.push(Unsorted { cell, id: own.id[i] });
            self.tmp_st.push((inside, w));
        }
        // (A halo copy whose stencil has no interior cell deposits nothing here, and its kick
        // is its owner's: it is left out.)
        self.tmp_halo.clear();
        for (hi, h) in halos.iter().enumerate() {
            let (cell, inside, w, touches) = stencil(dom, inv_dx, k, g, shape, halo_x(h));
            if touches {
                self.tmp.push(Unsorted { cell, id: h.p.id });
                self.tmp_st.push((inside, w));
                self.tmp_halo.push(hi as u32);
            }
        }
        sort_entries(&self.tmp, g.len, &mut self.count, &mut self.perm);
        // The entries in that order.
        let (perm, tmp, st, th) = (&self.perm, &self.tmp, &self.tmp_st, &self.tmp_halo);
        let halo = |j: usize| &halos[th[j - n_own] as usize];
        let order = || perm.iter().map(|&(_, j)| j as usize);
        self.src.clear();
        self.src
            .extend(order().map(|j| if j < n_own { j as u32 } else { HALO | th[j - n_own] }));
        self.cell.clear();
        self.cell.extend(order().map(|j| tmp[j].cell));
        self.inside.clear();
        self.inside.extend(order().map(|j| st[j].0));
        self.w.clear();
        self.w.extend(order().map(|j| st[j].1));
        self.v.clear();
        self.v.extend(order().map(|j| {
            if j < n_own {
                [own.v[0][j], own.v[1][j], own.v[2][j]]
            } else {
                halo(j).p.v
            }
        }));
        self.mass.clear();
        self.mass
            .extend(order().map(|j| if j < n_own { own.mass[j] } else { halo(j).p.mass }));
        self.z.clear();
        self.grain_mass.clear();
        if !with_extras {
            return;
        }
        self.z
            .extend(order().map(|j| if j < n_own { own.x[2][j] } else { halo_x(halo(j))[2] }));
        self.grain_mass.extend(order().map(|j| {
            if j < n_own {
                own.grain_mass[j]
            } else {
                halo(j).p.grain_mass
            }
        }));
    }

    /// Deposits every entry's density and momentum (mass / `vol`, mass × velocity / `vol`)
    /// into the interior cells of `g` in `arr` (density and three momenta, block-layout arrays
    /// one after the other, which it overwrites: zero outside the interior), in the list's
    /// order. (The sums go into one record of four per cell first, the same additions in the
    /// same order, so that each deposit is one vector addition.)
    pub fn deposit_dust(&mut self, g: &BlockGeom, vol: f64, arr: &mut [f64]) {
        let mut acc = std::mem::take(&mut self.acc);
        acc.clear();
        acc.resize(g.len, [0.0; 4]);
        by_shape!(self.shape, deposit_dust_shaped(self, g, 1.0 / vol, &mut acc));
        let len = g.len;
        for (c, a) in acc.iter().enumerate() {
            for q in 0..4 {
                arr[q * len + c] = a[q];
            }
        }
        self.acc = acc;
    }

    /// Calls `f(entries, what the kicks read there, gains)` for runs of at most [`CHUNK`]
    /// consecutive entries in the list's order, from the table `t` of the block `g`; `f`
    /// puts each entry's gain (three momenta and the energy) at its place in the run. After
    /// each run minus the gains / `vol` go into variables `first..first + N` of `arr`
    /// (`N` = 4 with the energy), entry by entry, interior cells only. (The table is a copy:
    /// the deposits do not change what later entries read.)
    pub fn kick_each<const N: usize>(
        &self,
        g: &BlockGeom,
        t: &CellTable,
        vol: f64,
        arr: &mut [f64],
        first: usize,
        mut f: impl FnMut(std::ops::Range<usize>, &AtChunk, &mut [[f64; 4]]),
    ) {
        by_shape!(
            self.shape,
            kick_each_shaped::<N>(self, g, t, 1.0 / vol, arr, first, &mut f)
        )
    }
}

/// The stencil of a particle at `x` in block `g` (`inv_dx` the inverse cell sizes): the
/// block-layout index of its first cell, whether all its cells are interior, its weights per
/// dimension, and whether any of its cells is interior.
#[inline(always)]
fn stencil(
    dom: &Domain,
    inv_dx: [f64; 3],
    k: Kernel,
    g: &BlockGeom,
    shape: [usize; 3],
    x: [f64; 3],
) -> (u32, bool, [[f64; 3]; 3], bool) {
    let mut first = [0usize; 3];
    let mut w = [[1.0, 0.0, 0.0]; 3];
    let mut inside = true;
    let mut touches = true;
    for d in 0..3 {
        if dom.active[d] {
            let s = k.stencil_at((x[d] - dom.lo[d]) * inv_dx[d] - 0.5);
            let f = s.first + g.ng[d] as i64 - g.off[d] as i64;
            debug_assert!(f >= 0 && f as usize + shape[d] <= g.nt[d], "stencil outside the block");
            first[d] = f as usize;
            w[d] = s.w;
            inside &= first[d] >= g.ng[d] && first[d] + shape[d] <= g.ng[d] + g.n[d];
            touches &= first[d] + shape[d] > g.ng[d] && first[d] < g.ng[d] + g.n[d];
        }
    }
    (g.idx(first[0], first[1], first[2]) as u32, inside, w, touches)
}

/// The order of `tmp` by (cell, id) into `perm` as (id, index) pairs: a stable counting
/// sort over the `len` cells, then the ties by id (a comparison sort where the block holds
/// few entries).
fn sort_entries(tmp: &[Unsorted], len: usize, count: &mut Vec<u32>, perm: &mut Vec<(u64, u32)>) {
    let n = tmp.len();
    perm.clear();
    if n * 4 < len {
        perm.extend(tmp.iter().enumerate().map(|(i, t)| (t.id, i as u32)));
        perm.sort_unstable_by_key(|&(id, i)| (tmp[i as usize].cell, id));
        return;
    }
    count.clear();
    count.resize(len + 1, 0);
    for t in tmp {
        count[t.cell as usize + 1] += 1;
    }
    for c in 0..len {
        count[c + 1] += count[c];
    }
    perm.resize(n, (0, 0));
    for (i, t) in tmp.iter().enumerate() {
        let c = &mut count[t.cell as usize];
        perm[*c as usize] = (t.id, i as u32);
        *c += 1;
    }
    // The runs of one cell (count[c] is now the end of cell c's), by id.
    let mut a = 0;
    for &end in count[..len].iter() {
        let end = end as usize;
        if end > a + 1 {
            let run = &mut perm[a..end];
            if run.len() > 16 {
                run.sort_unstable_by_key(|&(id, _)| id);
            } else {
                for k in 1..run.len() {
                    let mut j = k;
                    while j > 0 && run[j - 1].0 > run[j].0 {
                        run.swap(j - 1, j);
                        j -= 1;
                    }
                }
            }
        }
        a = end;
    }
}

#[cfg(test)]
mod tests {
    use super::super::kernel::Stencil1;
    use super::*;

    /// The reference deposit: `values × weight` of a particle's stencil into variables
    /// `first + q` of `arr`, interior cells of `g` only, with the shape known at run time.
    fn deposit_vars<const N: usize>(
        g: &BlockGeom,
        st: &[Stencil1; 3],
        values: [f64; N],
        arr: &mut [f64],
        first: usize,
    ) {
        let len = g.len;
        for kz in 0..st[2].n {
            let lz = st[2].first + kz as i64;
            if lz < g.ng[2] as i64 || lz >= (g.ng[2] + g.n[2]) as i64 {
                continue;
            }
            for ky in 0..st[1].n {
                let ly = st[1].first + ky as i64;
                if ly < g.ng[1] as i64 || ly >= (g.ng[1] + g.n[1]) as i64 {
                    continue;
                }
                let wzy = st[2].w[kz] * st[1].w[ky];
                for kx in 0..st[0].n {
                    let lx = st[0].first + kx as i64;
                    if lx < g.ng[0] as i64 || lx >= (g.ng[0] + g.n[0]) as i64 {
                        continue;
                    }
                    let c = g.idx(lx as usize, ly as usize, lz as usize);
                    let w = wzy * st[0].w[kx];
                    for q in 0..N {
                        arr[(first + q) * len + c] += values[q] * w;
                    }
                }
            }
        }
    }

    #[test]
    fn counting_sort_orders_by_cell_then_id() {
        let mk = |cell, id| Unsorted { cell, id };
        let mut ids: Vec<u64> = (0..200).collect();
        // A scrambled order, many entries per cell and one crowded cell.
        for i in 0..ids.len() {
            ids.swap(i, (i * 7919 + 13) % 200);
        }
        let tmp: Vec<Unsorted> = ids
            .iter()
            .map(|&id| mk(if id % 3 == 0 { 5 } else { (id % 11) as u32 }, id))
            .collect();
        let (mut count, mut perm) = (Vec::new(), Vec::new());
        for len in [12, 10_000] {
            sort_entries(&tmp, len, &mut count, &mut perm);
            let keys: Vec<(u32, u64)> = perm.iter().map(|&(id, i)| (tmp[i as usize].cell, id)).collect();
            let mut want = keys.clone();
            want.sort();
            assert_eq!(keys, want, "len {len}");
            assert_eq!(perm.len(), tmp.len());
        }
    }

    /// A 2D domain of 16 × 12 cells in 2 × 2 blocks and 600 particles spread over it (ids
    /// scrambled).
    fn scene() -> (Domain, crate::mesh::Decomposition, Vec<super::super::Particle>) {
        use crate::mesh::{Boundary, Decomposition};
        let dom = Domain {
            ndim: 2,
            n: [16, 12, 1],
            lo: [0.0; 3],
            hi: [1.0, 0.75, 1.0],
            dx: [1.0 / 16.0, 1.0 / 16.0, 1.0],
            active: [true, true, false],
            bc: [
                [Boundary::Periodic; 2],
                [Boundary::Periodic; 2],
                [Boundary::Periodic; 2],
            ],
            shear_periodic: false,
        };
        let dec = Decomposition::new(&dom, Some(&[2, 2]), 1).unwrap();
        let mut seed = 99u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let parts = (0..600u64)
            .map(|i| super::super::Particle {
                id: (i * 7919) % 600,
                mass: 0.5 + rnd(),
                x: [rnd(), 0.75 * rnd(), 0.5],
                v: [rnd() - 0.5, rnd() - 0.5, 0.0],
                monomers: 1,
                rg: 0.0,
                grain_mass: 1.0,
            })
            .collect();
        (dom, dec, parts)
    }

    #[test]
    fn deposits_match_the_stencil_sums_in_cell_then_id_order() {
        use super::super::backreaction::{local_stencils, DUST_VARS};
        for k in [Kernel::Ngp, Kernel::Cic, Kernel::Tsc] {
            let (dom, dec, parts) = scene();
            let g = &dec.blocks[1];
            // The block's own particles; the others stand in for halo copies wherever their
            // stencils reach the block's interior (no shifts: the block is inside the domain).
            let mut own = Particles::default();
            let mut halos = Vec::new();
            let inside = |x: [f64; 3]| {
                (0..2).all(|d| {
                    let c = ((x[d] - dom.lo[d]) / dom.dx[d]).floor() as i64;
                    c >= g.off[d] as i64 && c < (g.off[d] + g.n[d]) as i64
                })
            };
            let near = |x: [f64; 3]| {
                (0..2).all(|d| {
                    let c = ((x[d] - dom.lo[d]) / dom.dx[d]).floor() as i64;
                    c >= g.off[d] as i64 - 1 && c < (g.off[d] + g.n[d]) as i64 + 1
                })
            };
            for p in &parts {
                if inside(p.x) {
                    own.push(p);
                } else if near(p.x) {
                    halos.push(Halo { p: *p, shift: [0.0; 3] });
                }
            }
            let mut l = KickList::default();
            l.build(&dom, k, g, &own, &halos, true);
            // Every own particle and every halo copy whose stencil reaches an interior cell.
            let reaching = halos
                .iter()
                .filter(|h| {
                    let st = local_stencils(&dom, k, h.p.x, g);
                    (0..2).all(|d| {
                        let (ng, n) = (g.ng[d] as i64, g.n[d] as i64);
                        st[d].first + st[d].n as i64 > ng && st[d].first < ng + n
                    })
                })
                .count();
            assert_eq!(l.len(), own.len() + reaching);
            if k == Kernel::Cic {
                assert!(reaching < halos.len(), "some CIC halo copies reach no interior cell");
            }
            // Every own particle once; the keys in order.
            let mut seen: Vec<u32> = (0..l.len()).filter_map(|e| l.own_index(e)).map(|i| i as u32).collect();
            seen.sort();
            assert_eq!(seen, (0..own.len() as u32).collect::<Vec<_>>());
            let id_of = |e: usize| l.own_index(e).map(|i| own.id[i]);
            for e in 1..l.len() {
                assert!(l.cell[e - 1] <= l.cell[e], "{k:?}: cells out of order at {e}");
                if let (true, Some(a), Some(b)) = (l.cell[e - 1] == l.cell[e], id_of(e - 1), id_of(e)) {
                    assert!(a < b, "{k:?}: ids out of order in a cell");
                }
            }
            // The deposit against the per-particle stencil sums.
            let vol = dom.cell_volume();
            let mut a = vec![0.0; DUST_VARS * g.len];
            l.deposit_dust(g, vol, &mut a);
            let mut b = vec![0.0; DUST_VARS * g.len];
            let all = (0..own.len()).map(|i| own.get(i)).chain(halos.iter().map(|h| h.p));
            for p in all {
                let st = local_stencils(&dom, k, p.x, g);
                let m = p.mass / vol;
                deposit_vars(g, &st, [m, m * p.v[0], m * p.v[1], m * p.v[2]], &mut b, 0);
            }
            let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            for (c, (x, y)) in a.iter().zip(&b).enumerate() {
                assert!((x - y).abs() <= 1e-13 * scale, "{k:?}: cell {c}: {x} vs {y}");
            }
            assert!(scale > 0.0);
        }
    }

    #[test]
    fn refreshed_velocities_are_those_of_a_new_list() {
        let (dom, dec, parts) = scene();
        let g = &dec.blocks[2];
        let mut own = Particles::default();
        let mut halos = Vec::new();
        for p in &parts {
            let c = [0, 1].map(|d| ((p.x[d] - dom.lo[d]) / dom.dx[d]).floor() as i64);
            let (lo, hi) = (
                [0, 1].map(|d| g.off[d] as i64),
                [0, 1].map(|d| (g.off[d] + g.n[d]) as i64),
            );
            if (0..2).all(|d| c[d] >= lo[d] && c[d] < hi[d]) {
                own.push(p);
            } else if (0..2).all(|d| c[d] >= lo[d] - 1 && c[d] <= hi[d]) {
                halos.push(Halo { p: *p, shift: [0.0; 3] });
            }
        }
        assert!(own.len() > 10 && halos.len() > 10);
        let mut l = KickList::default();
        l.build(&dom, Kernel::Tsc, g, &own, &halos, false);
        for i in 0..own.len() {
            for q in 0..3 {
                own.v[q][i] = (i * 3 + q) as f64 * 0.25;
            }
        }
        for (j, h) in halos.iter_mut().enumerate() {
            h.p.v = [-(j as f64), 0.5 * j as f64, 7.0];
        }
        l.refresh_velocities(&own, &halos);
        let mut fresh = KickList::default();
        fresh.build(&dom, Kernel::Tsc, g, &own, &halos, false);
        assert_eq!(l.v, fresh.v);
        assert_eq!(l.src, fresh.src);
    }
}
