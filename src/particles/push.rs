//! The particle push of one block: gas quantities interpolated to the particles, the drag
//! kick, the drift, and the placement of a particle after its drift (domain boundaries and
//! the block that owns it).

use super::drag::{epstein, kick, KickFactors};
use super::kernel::{Stencil1, FLAT};
use super::{DragLaw, Kernel, KickCache, Particles};
use crate::config::FluidKind;
use crate::fluid::{Block, Fluid, EN, MX, RHO};
use crate::mesh::{Boundary, Decomposition, Domain};

/// What a kick needs besides the particles and the gas.
#[derive(Debug, Clone)]
pub struct KickPar {
    /// Interpolation kernel.
    pub kernel: Kernel,
    /// Stopping-time law.
    pub law: DragLaw,
    /// Constant stopping time (drag = constant).
    pub t_stop: f64,
    /// Grain material density and radius (Epstein).
    pub grain: (f64, f64),
    /// Epstein: each particle's radius from its grain mass and the material density
    /// `grain.0` (growing grains), instead of the one radius `grain.1`.
    pub size_from_mass: bool,
    /// External acceleration.
    pub accel: [f64; 3],
    /// The gas fluid of the drag.
    pub gas: Option<Fluid>,
    /// First variable of the face-centred magnetic field, when the drag gas is the ionized
    /// fluid (its thermal pressure, which the Epstein law needs, excludes the field's energy).
    pub field: Option<usize>,
    /// The rotating frame of a shearing box (None: an inertial frame).
    pub frame: Option<crate::disk::Frame>,
}

impl KickPar {
    /// How the particles' grain radii follow from their grain masses.
    pub fn grain_size(&self) -> super::GrainSize {
        if self.size_from_mass {
            super::GrainSize::FromMass(self.grain.0)
        } else if self.law == DragLaw::Epstein {
            super::GrainSize::Fixed(self.grain.1)
        } else {
            super::GrainSize::Unknown
        }
    }

    /// The Epstein stopping time of a grain of mass `grain_mass` in gas of density `rho` and
    /// sound speed `cs`.
    #[inline]
    pub fn epstein_time(&self, grain_mass: f64, rho: f64, cs: f64) -> f64 {
        let a = if self.size_from_mass {
            super::coagulation::grain_radius(grain_mass, self.grain.0)
        } else {
            self.grain.1
        };
        epstein(self.grain.0, a, rho, cs)
    }
}

/// The three components of `vel` interpolated at a particle's stencil (one walk over the
/// stencil for all three).
#[inline(always)]
fn interpolate3(g: &crate::mesh::BlockGeom, st: &[Stencil1; 3], vel: &[Vec<f64>; 3]) -> [f64; 3] {
    let mut s = [0.0; 3];
    let (sy, sz) = (g.nt[0], g.nt[0] * g.nt[1]);
    let base = st[0].first as usize + sy * st[1].first as usize + sz * st[2].first as usize;
    let (u0, u1, u2) = (&vel[0][..g.len], &vel[1][..g.len], &vel[2][..g.len]);
    for kz in 0..st[2].n {
        for ky in 0..st[1].n {
            let wzy = st[2].w[kz] * st[1].w[ky];
            let row = base + kz * sz + ky * sy;
            for kx in 0..st[0].n {
                let w = wzy * st[0].w[kx];
                let c = row + kx;
                s[0] += w * u0[c];
                s[1] += w * u1[c];
                s[2] += w * u2[c];
            }
        }
    }
    s
}

#[inline(always)]
fn stencils(dom: &Domain, k: Kernel, x: [f64; 3], off: [usize; 3], ng: [usize; 3]) -> [Stencil1; 3] {
    std::array::from_fn(|d| {
        if dom.active[d] {
            let mut s = k.stencil(x[d], dom.lo[d], dom.dx[d]);
            // Global to local (ghost-inclusive) cell index.
            s.first += ng[d] as i64 - off[d] as i64;
            s
        } else {
            FLAT
        }
    })
}

/// Gas density, velocity and sound speed interpolated at a particle (`field`: the face
/// field of an ionized gas, see [`KickPar::field`]).
#[inline]
pub fn gas_at(b: &Block, gas: &Fluid, field: Option<usize>, st: &[Stencil1; 3], want_cs: bool) -> (f64, [f64; 3], f64) {
    let g = &b.geom;
    let len = g.len;
    let (mut rho, mut u, mut cs) = (0.0, [0.0; 3], 0.0);
    for kz in 0..st[2].n {
        for ky in 0..st[1].n {
            let wzy = st[2].w[kz] * st[1].w[ky];
            for kx in 0..st[0].n {
                let w = wzy * st[0].w[kx];
                let c = g.idx(
                    (st[0].first + kx as i64) as usize,
                    (st[1].first + ky as i64) as usize,
                    (st[2].first + kz as i64) as usize,
                );
                let r = b.u[(gas.var0 + RHO) * len + c];
                let ir = 1.0 / r;
                let m = [0, 1, 2].map(|q| b.u[(gas.var0 + MX + q) * len + c]);
                for q in 0..3 {
                    u[q] += w * m[q] * ir;
                }
                if want_cs {
                    rho += w * r;
                    cs += w * sound_speed(b, gas, field, c, r, m);
                }
            }
        }
    }
    (rho, u, cs)
}

/// The sound speed of the gas `gas` in cell `c` of `b` (density `r`, momenta `m`).
#[inline]
pub fn sound_speed(b: &Block, gas: &Fluid, field: Option<usize>, c: usize, r: f64, m: [f64; 3]) -> f64 {
    match gas.kind {
        FluidKind::Adiabatic | FluidKind::Ionized => {
            let e = b.u[(gas.var0 + EN) * b.geom.len + c] - b.magnetic_energy(field, c);
            (gas.gamma * gas.pressure(r, m, e) * (1.0 / r)).max(0.0).sqrt()
        }
        _ => gas.cs_iso,
    }
}

/// The gas velocity of every cell of `b` (ghosts included), per component, into `vel`.
pub fn gas_velocity(b: &Block, gas: &Fluid, vel: &mut [Vec<f64>; 3]) {
    let len = b.geom.len;
    let rho = &b.u[(gas.var0 + RHO) * len..(gas.var0 + RHO + 1) * len];
    for q in 0..3 {
        let m = &b.u[(gas.var0 + MX + q) * len..(gas.var0 + MX + q + 1) * len];
        vel[q].resize(len, 0.0);
        for ((u, &mq), &r) in vel[q].iter_mut().zip(m).zip(rho) {
            *u = mq / r;
        }
    }
}

/// The CIC stencil along one active dimension, as [`Kernel::stencil`] and [`stencils`]
/// compute it: the local index of the first cell (`shift` = ghosts − block offset) and the two
/// weights.
#[inline(always)]
fn cic1(x: f64, lo: f64, dx: f64, shift: i64) -> (i64, f64, f64) {
    let s = (x - lo) / dx - 0.5;
    let i0 = s.floor();
    let f = s - i0;
    (i0 as i64 + shift, 1.0 - f, f)
}

/// Updates the running speed maximum and finiteness of [`max_speeds`] with a velocity.
#[inline(always)]
fn note_speed(r: &mut f64, v: f64) {
    let a = v.abs();
    *r = if a > *r { a } else { *r };
}

/// Particles per chunk of [`kick_cic`]: their stencils are computed first (a loop without
/// gathers, which vectorises), then the gathers and kicks.
const CHUNK: usize = 128;

/// The constant-stopping-time kick of a block with CIC in 2D (x, y active; `D3` false) or 3D:
/// the same operations, in the same order, as the general path ([`stencils`],
/// [`interpolate3`], [`KickFactors::apply`]), with the weights of the flat z dimension of 2D
/// (1) left out, which does not change a bit. Stores the terminal velocities in `term` and
/// returns the speeds (as [`max_speeds`]).
#[allow(clippy::too_many_arguments)]
fn kick_cic<const D3: bool>(
    dom: &Domain,
    g: &crate::mesh::BlockGeom,
    x: &[Vec<f64>; 3],
    v: &mut [Vec<f64>; 3],
    term: &mut [Vec<f64>; 3],
    cells: &[Cell4],
    fac: KickFactors,
    at: [f64; 3],
) -> ([f64; 3], bool) {
    let n = x[0].len();
    let (sy, sz) = (g.nt[0], g.nt[0] * g.nt[1]);
    let shift = [0, 1, 2].map(|d| g.ng[d] as i64 - g.off[d] as i64);
    let (lo, dx) = (dom.lo, dom.dx);
    let cells = &cells[..g.len];
    let (x0, x1, x2) = (&x[0][..n], &x[1][..n], &x[2][..n]);
    let [v0, v1, v2] = v;
    let (v0, v1, v2) = (&mut v0[..n], &mut v1[..n], &mut v2[..n]);
    let [t0, t1, t2] = term;
    let (t0, t1, t2) = (&mut t0[..n], &mut t1[..n], &mut t2[..n]);
    let reach = if D3 { sz + sy + 2 } else { sy + 2 };
    let mut base = [0usize; CHUNK];
    let mut w = [[0.0f64; CHUNK]; 8];
    let mut r = [0.0f64; 3];
    let mut ok = true;
    let mut i0 = 0;
    while i0 < n {
        let m = CHUNK.min(n - i0);
        // Stencils of the chunk.
        {
            let (cx, cy, cz) = (&x0[i0..i0 + m], &x1[i0..i0 + m], &x2[i0..i0 + m]);
            let bs = &mut base[..m];
            let [w0, w1, w2, w3, w4, w5, w6, w7] = &mut w;
            let (w0, w1, w2, w3) = (&mut w0[..m], &mut w1[..m], &mut w2[..m], &mut w3[..m]);
            let (w4, w5, w6, w7) = (&mut w4[..m], &mut w5[..m], &mut w6[..m], &mut w7[..m]);
            for j in 0..m {
                let (fx, wx0, wx1) = cic1(cx[j], lo[0], dx[0], shift[0]);
                let (fy, wy0, wy1) = cic1(cy[j], lo[1], dx[1], shift[1]);
                if D3 {
                    let (fz, wz0, wz1) = cic1(cz[j], lo[2], dx[2], shift[2]);
                    bs[j] = fx as usize + sy * fy as usize + sz * fz as usize;
                    let wzy = [wz0 * wy0, wz0 * wy1, wz1 * wy0, wz1 * wy1];
                    (w0[j], w1[j], w2[j], w3[j]) = (wzy[0] * wx0, wzy[0] * wx1, wzy[1] * wx0, wzy[1] * wx1);
                    (w4[j], w5[j], w6[j], w7[j]) = (wzy[2] * wx0, wzy[2] * wx1, wzy[3] * wx0, wzy[3] * wx1);
                } else {
                    bs[j] = fx as usize + sy * fy as usize;
                    (w0[j], w1[j], w2[j], w3[j]) = (wy0 * wx0, wy0 * wx1, wy1 * wx0, wy1 * wx1);
                }
            }
        }
        // Gathers and kicks.
        for j in 0..m {
            let i = i0 + j;
            let c = &cells[base[j]..base[j] + reach];
            let mut s = [0.0; 4];
            madd4(&mut s, w[0][j], &c[0]);
            madd4(&mut s, w[1][j], &c[1]);
            madd4(&mut s, w[2][j], &c[sy]);
            madd4(&mut s, w[3][j], &c[sy + 1]);
            if D3 {
                madd4(&mut s, w[4][j], &c[sz]);
                madd4(&mut s, w[5][j], &c[sz + 1]);
                madd4(&mut s, w[6][j], &c[sz + sy]);
                madd4(&mut s, w[7][j], &c[sz + sy + 1]);
            }
            let tm = [s[0] + at[0], s[1] + at[1], s[2] + at[2]];
            let vn = [
                fac.apply(v0[i], tm[0]),
                fac.apply(v1[i], tm[1]),
                fac.apply(v2[i], tm[2]),
            ];
            (t0[i], t1[i], t2[i]) = (tm[0], tm[1], tm[2]);
            (v0[i], v1[i], v2[i]) = (vn[0], vn[1], vn[2]);
            for q in 0..3 {
                note_speed(&mut r[q], vn[q]);
            }
            // (z of a 2D run, never moved, is not read: one array less to stream.)
            ok &= x0[i].is_finite()
                && x1[i].is_finite()
                && (!D3 || x2[i].is_finite())
                && vn[0].is_finite()
                && vn[1].is_finite()
                && vn[2].is_finite();
        }
        i0 += m;
    }
    if !D3 {
        r[2] = 0.0;
    }
    (r, ok)
}

/// The gas velocity of one cell, (u_x, u_y, u_z, 0): the CIC kicks combine the three
/// components of a cell in one vector operation.
#[derive(Debug, Clone, Copy, Default)]
#[repr(align(32))]
pub struct Cell4(pub [f64; 4]);

/// Scratch of the kicks: the gas velocity of every cell of a block (ghosts included).
#[derive(Debug, Clone, Default)]
pub struct KickScratch {
    /// Per component (the general kernels).
    pub vel: [Vec<f64>; 3],
    /// Interleaved (the CIC kernels).
    pub cells: Vec<Cell4>,
}

/// [`gas_velocity`] interleaved, one [`Cell4`] per cell: the same divisions.
pub fn gas_velocity4(b: &Block, gas: &Fluid, cells: &mut Vec<Cell4>) {
    let len = b.geom.len;
    let var = |q: usize| &b.u[(gas.var0 + q) * len..(gas.var0 + q + 1) * len];
    let (rho, m0, m1, m2) = (var(RHO), var(MX), var(MX + 1), var(MX + 2));
    cells.clear();
    cells.extend((0..len).map(|c| {
        let r = rho[c];
        Cell4([m0[c] / r, m1[c] / r, m2[c] / r, 0.0])
    }));
}

/// `s + w c`, lane by lane (the three velocity components and a pad).
#[inline(always)]
fn madd4(s: &mut [f64; 4], w: f64, c: &Cell4) {
    for l in 0..4 {
        s[l] += w * c.0[l];
    }
}

/// Kicks every particle of `p` (in block `b`) by `h`: drag toward the interpolated gas
/// velocity with the exact exponential update, plus the external acceleration. `vel` is
/// scratch for the gas velocity field.
///
/// The gas at the particles (terminal velocities, stopping times) and the speeds after the
/// kick are kept in the block's [`super::KickCache`], for the opening kick of the next step
/// ([`kick_drift_block`]) and the step limit ([`max_speeds`]).
pub fn kick_block(dom: &Domain, b: &Block, p: &mut Particles, par: &KickPar, h: f64, vel: &mut KickScratch) {
    if let Some(frame) = &par.frame {
        super::rotating::kick_block_rotating(dom, b, p, par, frame, h);
        return;
    }
    let (off, ng) = (b.geom.off, b.geom.ng);
    let n = p.len();
    let speeds = match (&par.gas, par.law) {
        (Some(gas), DragLaw::Constant) => {
            // The velocity field once per block, and the kick factors once for all.
            let g = &b.geom;
            let ts = par.t_stop;
            let fac = KickFactors::new(h, ts);
            let at = par.accel.map(|a| a * ts);
            let Particles { x, v, cache, .. } = p;
            for u in cache.u.iter_mut() {
                u.resize(n, 0.0);
            }
            match (par.kernel, dom.active) {
                (Kernel::Cic, [true, true, false]) => {
                    gas_velocity4(b, gas, &mut vel.cells);
                    Some(kick_cic::<false>(dom, g, x, v, &mut cache.u, &vel.cells, fac, at))
                }
                (Kernel::Cic, [true, true, true]) => {
                    gas_velocity4(b, gas, &mut vel.cells);
                    Some(kick_cic::<true>(dom, g, x, v, &mut cache.u, &vel.cells, fac, at))
                }
                _ => {
                    let vel = &mut vel.vel;
                    gas_velocity(b, gas, vel);
                    for i in 0..n {
                        let st = stencils(dom, par.kernel, [x[0][i], x[1][i], x[2][i]], off, ng);
                        let u3 = interpolate3(g, &st, vel);
                        for q in 0..3 {
                            let t = u3[q] + at[q];
                            cache.u[q][i] = t;
                            v[q][i] = fac.apply(v[q][i], t);
                        }
                    }
                    None
                }
            }
        }
        (Some(gas), DragLaw::Epstein) => {
            let Particles {
                x,
                v,
                cache,
                grain_mass,
                ..
            } = p;
            for u in cache.u.iter_mut() {
                u.resize(n, 0.0);
            }
            cache.ts.resize(n, 0.0);
            for i in 0..n {
                let st = stencils(dom, par.kernel, [x[0][i], x[1][i], x[2][i]], off, ng);
                let (rho, u, cs) = gas_at(b, gas, par.field, &st, true);
                let ts = par.epstein_time(grain_mass[i], rho, cs);
                cache.ts[i] = ts;
                for q in 0..3 {
                    cache.u[q][i] = u[q];
                    v[q][i] = kick(v[q][i], u[q], par.accel[q], ts, h);
                }
            }
            None
        }
        _ => {
            for q in 0..3 {
                for v in p.v[q].iter_mut() {
                    *v = kick(*v, 0.0, par.accel[q], f64::INFINITY, h);
                }
            }
            None
        }
    };
    p.cache.speeds = speeds.unwrap_or_else(|| speeds_pass(dom, p));
    p.cache.valid = true;
}

/// Bounds of the positions that certainly stay in a block along one active dimension.
#[derive(Clone, Copy)]
struct Keep {
    lo: f64,
    hi: f64,
    dx: f64,
    /// First cell of the block and one past its last (global indices).
    c0: f64,
    c1: f64,
}

impl Keep {
    /// Whether [`place`] leaves a particle at `x` where it is (inside the domain, no boundary
    /// applies) and finds it in this block's cells: the same division as there, and
    /// floor(t) in [c0, c1) exactly when t is.
    #[inline(always)]
    fn holds(&self, x: f64) -> bool {
        let t = (x - self.lo) / self.dx;
        x >= self.lo && x < self.hi && t >= self.c0 && t < self.c1
    }
}

/// One velocity component of all particles kicked with `kick(v, i)` and, along an active
/// dimension, drifted by `dt`, with the stay flag cleared for those that may have left: in
/// place ([`InPlace`]) or from the arrays of the step's start into others ([`Into`]).
trait DimPass {
    fn run<K: Fn(f64, usize) -> f64>(self, kick: K);
}

/// [`DimPass`] on the arrays themselves.
struct InPlace<'a> {
    v: &'a mut [f64],
    xk: Option<(&'a mut [f64], Keep)>,
    stay: &'a mut [u8],
    dt: f64,
}

impl DimPass for InPlace<'_> {
    #[inline(always)]
    fn run<K: Fn(f64, usize) -> f64>(self, kick: K) {
        let (v, dt) = (self.v, self.dt);
        let n = v.len();
        match self.xk {
            Some((x, keep)) => {
                let (x, stay) = (&mut x[..n], &mut self.stay[..n]);
                for i in 0..n {
                    let vi = kick(v[i], i);
                    v[i] = vi;
                    let xi = x[i] + vi * dt;
                    x[i] = xi;
                    stay[i] &= keep.holds(xi) as u8;
                }
            }
            None => {
                for (i, vi) in v.iter_mut().enumerate() {
                    *vi = kick(*vi, i);
                }
            }
        }
    }
}

/// [`DimPass`] from the velocities (`v0`) and positions (`x0`) of the step's start, which
/// stay as they were, into `v` and `x` (of the same length).
struct Into<'a> {
    v0: &'a [f64],
    v: &'a mut [f64],
    xk: Option<(&'a [f64], &'a mut [f64], Keep)>,
    stay: &'a mut [u8],
    dt: f64,
}

impl DimPass for Into<'_> {
    #[inline(always)]
    fn run<K: Fn(f64, usize) -> f64>(self, kick: K) {
        let (v0, v, dt) = (self.v0, self.v, self.dt);
        let n = v0.len();
        let v = &mut v[..n];
        match self.xk {
            Some((x0, x, keep)) => {
                let (x0, x, stay) = (&x0[..n], &mut x[..n], &mut self.stay[..n]);
                for i in 0..n {
                    let vi = kick(v0[i], i);
                    v[i] = vi;
                    let xi = x0[i] + vi * dt;
                    x[i] = xi;
                    stay[i] &= keep.holds(xi) as u8;
                }
            }
            None => {
                for i in 0..n {
                    v[i] = kick(v0[i], i);
                }
            }
        }
    }
}

/// The opening kick of component `q` with `pass`: the gas at the particles from `cache` when
/// `cached` (see [`kick_drift_block`]).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn opening_kick<D: DimPass>(
    pass: D,
    n: usize,
    q: usize,
    par: &KickPar,
    drag: bool,
    cached: bool,
    cache: &KickCache,
    h: f64,
) {
    if !drag {
        let ah = par.accel[q] * h;
        pass.run(|v, _| v + ah);
    } else if !cached {
        pass.run(|v, _| v);
    } else if par.law == DragLaw::Constant {
        let fac = KickFactors::new(h, par.t_stop);
        let t = &cache.u[q][..n];
        if fac.is_short() {
            pass.run(|v, i| fac.apply_short(v, t[i]));
        } else {
            pass.run(|v, i| fac.apply_long(v, t[i]));
        }
    } else {
        let (u, ts) = (&cache.u[q][..n], &cache.ts[..n]);
        let a = par.accel[q];
        pass.run(|v, i| kick(v, u[i], a, ts[i], h));
    }
}

/// The bounds of the positions that stay in block `g` along dimension `q`.
fn keep_of(dom: &Domain, g: &crate::mesh::BlockGeom, q: usize) -> Keep {
    Keep {
        lo: dom.lo[q],
        hi: dom.hi[q],
        dx: dom.dx[q],
        c0: g.off[q] as f64,
        c1: (g.off[q] + g.n[q]) as f64,
    }
}

/// The opening kick of a step by `h` fused with the drift by `dt`: the same kick as
/// [`kick_block`] and the same drift as [`drift`], in one walk over the particles. When the
/// block's [`super::KickCache`] is valid (the closing kick of the previous step filled it and
/// nothing changed since), the gas is taken from it instead of interpolated again: the same
/// numbers, so the same result to the last bit. The drift also marks the particles that
/// certainly stay in the block ([`Particles::stays`]), which migration then skips.
pub fn kick_drift_block(
    dom: &Domain,
    b: &Block,
    p: &mut Particles,
    par: &KickPar,
    h: f64,
    dt: f64,
    vel: &mut KickScratch,
) {
    let drag = par.gas.is_some() && par.law != DragLaw::None;
    let cached = drag && p.cache.valid;
    if drag && !cached {
        kick_block(dom, b, p, par, h, vel);
    }
    p.cache.valid = false;
    p.stay_flags();
    let n = p.len();
    let Particles { x, v, cache, stay, .. } = p;
    for q in 0..3 {
        let xk = dom.active[q].then(|| (&mut x[q][..], keep_of(dom, &b.geom, q)));
        let pass = InPlace {
            v: &mut v[q][..],
            xk,
            stay: &mut stay[..],
            dt,
        };
        opening_kick(pass, n, q, par, drag, cached, cache, h);
    }
}

/// [`kick_drift_block`] out of place: the positions along active dimensions and the
/// velocities of `old` (a copy of them, in the order of `p`, and its [`super::KickCache`])
/// kicked and drifted into `p`, with `old` left as it was; the other arrays of `p` are kept.
/// A step that must be restorable keeps the particles of its start this way without copying
/// them: what the step changes is written once, into other buffers, and the rest is restored
/// from the log of the list's changes ([`Particles::undo_log`]). The same numbers as
/// [`kick_drift_block`], to the last bit.
#[allow(clippy::too_many_arguments)]
pub fn kick_drift_block_from(
    dom: &Domain,
    b: &Block,
    old: &Particles,
    p: &mut Particles,
    par: &KickPar,
    h: f64,
    dt: f64,
    vel: &mut KickScratch,
) {
    let n = p.len();
    let drag = par.gas.is_some() && par.law != DragLaw::None;
    if drag && !old.cache.valid {
        // The gas must be interpolated first, which kicks in place: on a copy.
        p.copy_motion_from(old, dom.active);
        kick_drift_block(dom, b, p, par, h, dt, vel);
        return;
    }
    p.invalidate();
    p.stay_flags();
    let Particles { x, v, stay, .. } = p;
    for q in 0..3 {
        v[q].resize(n, 0.0);
        let xk = dom.active[q].then(|| {
            x[q].resize(n, 0.0);
            (&old.x[q][..n], &mut x[q][..], keep_of(dom, &b.geom, q))
        });
        let pass = Into {
            v0: &old.v[q][..n],
            v: &mut v[q][..],
            xk,
            stay: &mut stay[..],
            dt,
        };
        opening_kick(pass, n, q, par, drag, drag, &old.cache, h);
    }
}

/// Moves every particle of `p` by `dt` along the active dimensions.
pub fn drift(dom: &Domain, p: &mut Particles, dt: f64) {
    drift_sheared(dom, p, dt, 0.0);
}

/// [`drift`] in a shearing box whose velocities are relative to the shear flow −`shear` x ŷ
/// (`shear` = qΩ): y moves by (v_y − qΩ x̄) dt with x̄ the mean radius over the drift (exact,
/// x changing linearly), when y is active.
pub fn drift_sheared(dom: &Domain, p: &mut Particles, dt: f64, shear: f64) {
    p.invalidate();
    if shear != 0.0 && dom.active[1] {
        let vx = if dom.active[0] { &p.v[0][..] } else { &[] };
        let (xs, ys) = p.x.split_at_mut(1);
        for (i, (y, v)) in ys[0].iter_mut().zip(&p.v[1]).enumerate() {
            let xm = xs[0][i] + 0.5 * vx.get(i).copied().unwrap_or(0.0) * dt;
            *y += (v - shear * xm) * dt;
        }
    }
    for d in 0..3 {
        if dom.active[d] && !(shear != 0.0 && d == 1) {
            for (x, v) in p.x[d].iter_mut().zip(&p.v[d]) {
                *x += v * dt;
            }
        }
    }
}

/// Marks the particles of `p` that its block `g`'s cells certainly hold where they are
/// now ([`Particles::stays`]), so that migration skips them: the test of the fused kick and
/// drift, after a drift of its own.
pub fn mark_stays(dom: &Domain, g: &crate::mesh::BlockGeom, p: &mut Particles) {
    p.stay_flags();
    let Particles { x, stay, .. } = p;
    for q in (0..3).filter(|&q| dom.active[q]) {
        let keep = keep_of(dom, g, q);
        for (s, &x) in stay.iter_mut().zip(&x[q]) {
            *s &= keep.holds(x) as u8;
        }
    }
}

/// Where a particle goes after its drift.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Place {
    /// It belongs to this block.
    Block(usize),
    /// It left through an outflow face.
    Lost,
}

/// Applies the domain boundaries to a particle (periodic: wrap; reflecting: mirror position
/// and velocity; outflow: lost) and returns the block that owns it. `shear_dy` is the y shift
/// of shear-periodic x faces ([`Domain::shear_periodic`]): a particle that leaves through the
/// high x face comes in at the low one shifted by +`shear_dy` in y, and the other way round.
pub fn place(dom: &Domain, dec: &Decomposition, x: &mut [f64; 3], v: &mut [f64; 3], shear_dy: f64) -> Place {
    let mut bidx = [0usize; 3];
    if dom.shear_periodic && (x[0] < dom.lo[0] || x[0] >= dom.hi[0]) {
        let ly = dom.hi[1] - dom.lo[1];
        let y = x[1] + if x[0] >= dom.hi[0] { shear_dy } else { -shear_dy };
        x[1] = dom.lo[1] + (y - dom.lo[1]).rem_euclid(ly);
        if x[1] >= dom.hi[1] {
            x[1] = dom.lo[1];
        }
    }
    for d in 0..3 {
        if !dom.active[d] {
            continue;
        }
        let (lo, hi) = (dom.lo[d], dom.hi[d]);
        if x[d] < lo || x[d] >= hi {
            let side = if x[d] < lo { 0 } else { 1 };
            match dom.bc[d][side] {
                Boundary::Outflow => return Place::Lost,
                Boundary::Periodic => {
                    let l = hi - lo;
                    if side == 0 {
                        x[d] += l;
                        if x[d] >= hi {
                            x[d] = lo;
                        }
                    } else {
                        x[d] -= l;
                        if x[d] < lo {
                            x[d] = lo;
                        }
                    }
                }
                Boundary::Reflecting => {
                    x[d] = if side == 0 { 2.0 * lo - x[d] } else { 2.0 * hi - x[d] };
                    v[d] = -v[d];
                    // A particle exactly on the high face belongs to the last cell.
                    if x[d] >= hi {
                        x[d] = hi - (hi - lo) * f64::EPSILON;
                    }
                    if x[d] < lo {
                        x[d] = lo;
                    }
                }
            }
        }
        let c = (((x[d] - lo) / dom.dx[d]).floor() as i64).clamp(0, dom.n[d] as i64 - 1) as usize;
        bidx[d] = c / dec.bsize[d];
    }
    Place::Block(bidx[0] + dec.nb[0] * (bidx[1] + dec.nb[1] * bidx[2]))
}

/// The block that owns a particle at `x` inside the domain.
pub fn owner_block(dom: &Domain, dec: &Decomposition, x: [f64; 3]) -> usize {
    let mut bidx = [0usize; 3];
    for d in 0..3 {
        if dom.active[d] {
            let c = (((x[d] - dom.lo[d]) / dom.dx[d]).floor() as i64).clamp(0, dom.n[d] as i64 - 1) as usize;
            bidx[d] = c / dec.bsize[d];
        }
    }
    bidx[0] + dec.nb[0] * (bidx[1] + dec.nb[1] * bidx[2])
}

/// Largest |v_d| per dimension over the particles of `p` (0 along inactive dimensions), and
/// whether all positions and velocities are finite: recorded by the last kick if nothing has
/// changed since, else from a walk over the particles.
pub fn max_speeds(dom: &Domain, p: &Particles) -> ([f64; 3], bool) {
    if p.cache.valid {
        return p.cache.speeds;
    }
    speeds_pass(dom, p)
}

/// [`max_speeds`] from a walk over the particles.
fn speeds_pass(dom: &Domain, p: &Particles) -> ([f64; 3], bool) {
    let mut vmax = [0.0f64; 3];
    let mut ok = true;
    for d in 0..3 {
        let mut r = 0.0f64;
        for (x, v) in p.x[d].iter().zip(&p.v[d]) {
            ok &= x.is_finite() && v.is_finite();
            note_speed(&mut r, *v);
        }
        if dom.active[d] {
            vmax[d] = r;
        }
    }
    (vmax, ok)
}

/// The particle step limit: the largest step in which no particle moves more than `frac`
/// of a cell along any active dimension, for particles whose speeds at the start of the
/// step are at most `vmax` (per dimension) under the constant acceleration `accel`.
///
/// A step moves a particle by dt times its velocity after the first half kick, at most
/// |v| + |a| dt/2 (the drag only pulls toward the gas velocity, which the gas CFL limits).
/// Along a dimension with a = 0 the limit is frac dx / |v|; with a != 0 it is the root of
/// |a| dt^2/2 + |v| dt = frac dx, dt = 2 frac dx / (|v| + sqrt(v^2 + 2 |a| frac dx)), finite
/// also for particles at rest. Infinite when nothing limits the step.
pub fn step_limit(dom: &Domain, vmax: [f64; 3], accel: [f64; 3], frac: f64) -> f64 {
    // Rate of the dimensions without acceleration (as frac / max |v|/dx).
    let mut r = 0.0f64;
    let mut dt = f64::INFINITY;
    for d in 0..3 {
        if !dom.active[d] {
            continue;
        }
        let a = accel[d].abs();
        if a == 0.0 {
            r = r.max(vmax[d] * (1.0 / dom.dx[d]));
        } else {
            let s = frac * dom.dx[d];
            let v = vmax[d];
            dt = dt.min(2.0 * s / (v + (v * v + 2.0 * a * s).sqrt()));
        }
    }
    if r > 0.0 {
        dt = dt.min(frac / r);
    }
    dt
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_domain_1d(n: usize) -> Domain {
        Domain {
            ndim: 1,
            n: [n, 1, 1],
            lo: [0.0; 3],
            hi: [1.0; 3],
            dx: [1.0 / n as f64, 1.0, 1.0],
            active: [true, false, false],
            bc: [[Boundary::Periodic; 2]; 3],
            shear_periodic: false,
        }
    }

    #[test]
    fn step_limit_bounds_the_move() {
        let dom = unit_domain_1d(16);
        let dx = dom.dx[0];
        assert_eq!(step_limit(&dom, [0.0; 3], [0.0; 3], 0.5), f64::INFINITY);
        assert_eq!(
            step_limit(&dom, [2.0, 0.0, 0.0], [0.0, 7.0, 0.0], 0.5),
            0.5 / (2.0 / dx)
        );
        for v in [0.0, 0.1, 1.0, 30.0] {
            for a in [-100.0, -1.0, 1e-3, 5.0] {
                let dt = step_limit(&dom, [v, 0.0, 0.0], [a, 0.0, 0.0], 0.5);
                let mv = (v + 0.5 * a.abs() * dt) * dt;
                assert!(
                    dt.is_finite() && (mv / (0.5 * dx) - 1.0).abs() < 1e-12,
                    "v {v} a {a}: {mv}"
                );
            }
        }
    }
}
