//! One MUSCL–Hancock step of a set of lines (van Leer 1979; Toro 2009, sec. 14.4): the
//! primitive state reconstructed piecewise linearly with the scheme's limiter, both face
//! states of each cell advanced by half a step with the primitive equations, the HLLC flux
//! of the two states at each face, the conservative update, and a positivity guard.

use super::riemann::{hllc_adiabatic, hllc_isothermal};
use crate::rtvd::{each_cell, Lim, Limiter, Lines, MinmodL, MoncenL, SuperbeeL, VanLeerL};

/// A gas fluid as the MUSCL–Hancock kernel sees it: `N` variables in sweep order
/// (density, normal and transverse momenta, and total energy for the adiabatic gas; the
/// primitive state holds velocities and the pressure in their place).
pub trait Gas<const N: usize>: Copy {
    /// The primitive state of the conserved state `u`.
    fn primitive(&self, u: &[f64; N]) -> [f64; N];
    /// The rate of change along the sweep of the primitive state `w` with the differences
    /// `dw` across the cell: A(w) dw of w_t + A(w) w_x = 0.
    fn advection(&self, w: &[f64; N], dw: &[f64; N]) -> [f64; N];
    /// The interface flux between the primitive states `l` and `r`.
    fn flux(&self, l: &[f64; N], r: &[f64; N]) -> [f64; N];
    /// Whether the primitive state `w` is admissible (positive density and pressure).
    fn admissible_primitive(&self, w: &[f64; N]) -> bool;
    /// Whether the conserved state `u` is admissible, with the pressure computed as the
    /// health check computes it.
    fn admissible(&self, u: &[f64; N]) -> bool;
}

/// The adiabatic ideal gas with the HLLC flux.
#[derive(Debug, Clone, Copy)]
pub struct AdiabaticGas {
    /// Adiabatic index.
    pub gamma: f64,
}

/// The isothermal gas with the isothermal HLLC flux.
#[derive(Debug, Clone, Copy)]
pub struct IsothermalGas {
    /// Sound speed.
    pub cs: f64,
}

impl Gas<5> for AdiabaticGas {
    #[inline(always)]
    fn primitive(&self, u: &[f64; 5]) -> [f64; 5] {
        let [rho, mn, m1, m2, e] = *u;
        let ir = 1.0 / rho;
        let (vn, v1, v2) = (mn * ir, m1 * ir, m2 * ir);
        let p = (self.gamma - 1.0) * (e - 0.5 * (mn * vn + m1 * v1 + m2 * v2));
        [rho, vn, v1, v2, p]
    }
    #[inline(always)]
    fn advection(&self, w: &[f64; 5], d: &[f64; 5]) -> [f64; 5] {
        let [rho, u, _, _, p] = *w;
        [
            u * d[0] + rho * d[1],
            u * d[1] + d[4] / rho,
            u * d[2],
            u * d[3],
            self.gamma * p * d[1] + u * d[4],
        ]
    }
    #[inline(always)]
    fn flux(&self, l: &[f64; 5], r: &[f64; 5]) -> [f64; 5] {
        hllc_adiabatic(l, r, self.gamma)
    }
    #[inline(always)]
    fn admissible_primitive(&self, w: &[f64; 5]) -> bool {
        (w[0] > 0.0) & (w[4] > 0.0)
    }
    #[inline(always)]
    fn admissible(&self, u: &[f64; 5]) -> bool {
        let [rho, mn, m1, m2, e] = *u;
        (rho > 0.0) & (2.0 * rho * e > mn * mn + m1 * m1 + m2 * m2)
    }
}

impl Gas<4> for IsothermalGas {
    #[inline(always)]
    fn primitive(&self, u: &[f64; 4]) -> [f64; 4] {
        let ir = 1.0 / u[0];
        [u[0], u[1] * ir, u[2] * ir, u[3] * ir]
    }
    #[inline(always)]
    fn advection(&self, w: &[f64; 4], d: &[f64; 4]) -> [f64; 4] {
        let [rho, u, _, _] = *w;
        [
            u * d[0] + rho * d[1],
            u * d[1] + self.cs * self.cs * d[0] / rho,
            u * d[2],
            u * d[3],
        ]
    }
    #[inline(always)]
    fn flux(&self, l: &[f64; 4], r: &[f64; 4]) -> [f64; 4] {
        hllc_isothermal(l, r, self.cs)
    }
    #[inline(always)]
    fn admissible_primitive(&self, w: &[f64; 4]) -> bool {
        w[0] > 0.0
    }
    #[inline(always)]
    fn admissible(&self, u: &[f64; 4]) -> bool {
        u[0] > 0.0
    }
}

/// Scratch of the kernel, sized once for the largest set of lines and reused.
#[derive(Debug, Default, Clone)]
pub struct GodunovWork {
    /// Primitive state of the packed cells (variable-major).
    w: Vec<f64>,
    /// Half-step states at the lower (`wm`) and upper (`wp`) face of each packed cell.
    wm: Vec<f64>,
    wp: Vec<f64>,
    /// Flux through the upper face of each packed cell.
    flux: Vec<f64>,
    /// Per packed cell: whether its update with the second-order fluxes is not admissible.
    bad: Vec<bool>,
    /// The packing of the last call: cells per variable and first line read.
    packed: (usize, usize),
}

impl GodunovWork {
    /// The flux of sweep variable `v` through the upper face of line `l` (counted as in
    /// [`Lines`]) that the last call's update used, for one-lane lines.
    pub fn face_flux(&self, v: usize, l: usize) -> f64 {
        let (m, first) = self.packed;
        self.flux[v * m + l - first]
    }
}

/// Advances lines `lines.l0 .. lines.l1` of the block array `u` (the fluid's variables
/// `vars` in sweep order, `vstride` apart) by one MUSCL–Hancock step of `dt`
/// (`dtdx = dt / dx`) with the gas's flux, in place. The three lines beyond each end are
/// read, not written.
///
/// The positivity guard: a cell whose update with the second-order fluxes would not be
/// admissible is updated with the first-order fluxes (the flux of the two cells' own
/// states) on both its faces, and so is its neighbour across each of them (the flux of a
/// face is one number). Whether a cell is guarded depends only on the cells around it, so
/// the first line beyond each end is checked as well: the flux of an end face is then the
/// one the neighbouring block or tile computes for it.
#[allow(clippy::too_many_arguments)]
pub fn godunov_lines<const N: usize, G: Gas<N>>(
    gas: &G,
    limiter: Limiter,
    u: &mut [f64],
    vstride: usize,
    vars: &[usize; N],
    lines: &Lines,
    dtdx: f64,
    ws: &mut GodunovWork,
) {
    match limiter {
        Limiter::VanLeer => lines_lim::<N, G, VanLeerL>(gas, u, vstride, vars, lines, dtdx, ws),
        Limiter::Minmod => lines_lim::<N, G, MinmodL>(gas, u, vstride, vars, lines, dtdx, ws),
        Limiter::Moncen => lines_lim::<N, G, MoncenL>(gas, u, vstride, vars, lines, dtdx, ws),
        Limiter::Superbee => lines_lim::<N, G, SuperbeeL>(gas, u, vstride, vars, lines, dtdx, ws),
    }
}

/// The `N` values of packed cell `p` of `a` (`m` per variable).
///
/// # Safety
/// `p < m` and `a` holds `N m` values.
#[inline(always)]
unsafe fn get<const N: usize>(a: &[f64], m: usize, p: usize) -> [f64; N] {
    // SAFETY: as the caller promises.
    std::array::from_fn(|k| unsafe { *a.get_unchecked(k * m + p) })
}

/// Stores `x` as packed cell `p` of `a` (`m` per variable).
///
/// # Safety
/// `p < m` and `a` holds `N m` values.
#[inline(always)]
unsafe fn put<const N: usize>(a: &mut [f64], m: usize, p: usize, x: &[f64; N]) {
    for (k, &v) in x.iter().enumerate() {
        // SAFETY: as the caller promises.
        unsafe { *a.get_unchecked_mut(k * m + p) = v };
    }
}

#[inline(always)]
fn pick<const N: usize>(c: bool, a: &[f64; N], b: &[f64; N]) -> [f64; N] {
    std::array::from_fn(|k| if c { a[k] } else { b[k] })
}

/// The half-step states at the lower (`wm`) and upper (`wp`) face of packed cells
/// `s .. m - s` from the primitive states `wv` (`m` per variable, neighbours `s` apart).
#[inline(never)]
fn half_steps<const N: usize, G: Gas<N>, L: Lim>(
    gas: &G,
    wv: &[f64],
    wm: &mut [f64],
    wp: &mut [f64],
    m: usize,
    s: usize,
    hdt: f64,
) {
    assert!(wv.len() >= N * m && wm.len() >= N * m && wp.len() >= N * m && m > 2 * s);
    for p in s..m - s {
        // SAFETY: s <= p - s and p + s < m (the arrays hold N m values, asserted above).
        let (a, b, c): ([f64; N], [f64; N], [f64; N]) =
            unsafe { (get(wv, m, p - s), get(wv, m, p), get(wv, m, p + s)) };
        let dw: [f64; N] = std::array::from_fn(|k| L::lim(b[k] - a[k], c[k] - b[k]));
        let adv = gas.advection(&b, &dw);
        let lo: [f64; N] = std::array::from_fn(|k| b[k] - 0.5 * dw[k] - hdt * adv[k]);
        let hi: [f64; N] = std::array::from_fn(|k| b[k] + 0.5 * dw[k] - hdt * adv[k]);
        let ok = gas.admissible_primitive(&lo) & gas.admissible_primitive(&hi);
        // SAFETY: p < m.
        unsafe {
            put(wm, m, p, &pick(ok, &lo, &b));
            put(wp, m, p, &pick(ok, &hi, &b));
        }
    }
}

/// The flux through the upper face of packed cells `s .. m - 2 s`: of the upper half-step
/// state of the cell (`wp`) and the lower one of its neighbour (`wm`).
#[inline(never)]
fn face_fluxes<const N: usize, G: Gas<N>>(gas: &G, wp: &[f64], wm: &[f64], flux: &mut [f64], m: usize, s: usize) {
    assert!(wp.len() >= N * m && wm.len() >= N * m && flux.len() >= N * m && m > 2 * s);
    for p in s..m - 2 * s {
        // SAFETY: p + s < m (the arrays hold N m values, asserted above).
        unsafe {
            let f = gas.flux(&get(wp, m, p), &get(wm, m, p + s));
            put(flux, m, p, &f);
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn lines_lim<const N: usize, G: Gas<N>, L: Lim>(
    gas: &G,
    u: &mut [f64],
    vstride: usize,
    vars: &[usize; N],
    lines: &Lines,
    dtdx: f64,
    ws: &mut GodunovWork,
) {
    const EXT: usize = 3;
    assert!(lines.l0 >= EXT && lines.l1 > lines.l0);
    let (w, st) = (lines.lanes, lines.stride);
    let s = w;
    let first = lines.l0 - EXT;
    let nl = lines.l1 - lines.l0 + 2 * EXT;
    let m = nl * w;
    let last = (nl - 1) * st + w;
    let off: [usize; N] = std::array::from_fn(|v| vars[v] * vstride + lines.base + first * st);
    assert!(off.iter().all(|&o| o + last <= u.len()) && st >= w);
    for a in [&mut ws.w, &mut ws.wm, &mut ws.wp, &mut ws.flux] {
        if a.len() < N * m {
            a.resize(N * m, 0.0);
        }
    }
    if ws.bad.len() < m {
        ws.bad.resize(m, false);
    }
    ws.packed = (m, first);
    let GodunovWork {
        w: wv,
        wm,
        wp,
        flux,
        bad,
        ..
    } = ws;
    let (wv, wm, wp, flux, bad) = (
        &mut wv[..N * m],
        &mut wm[..N * m],
        &mut wp[..N * m],
        &mut flux[..N * m],
        &mut bad[..m],
    );
    // Packed lines: 0 .. nl. Updated: 3 .. nl - 3; checked by the guard: 2 .. nl - 2
    // (their fluxes: the upper faces of lines 1 .. nl - 2); half-step states: lines
    // 1 .. nl - 1; primitive states: every line. Every packed index below lies in 0 .. m
    // and every block offset g in 0 .. last (lines 0 .. nl, lanes 0 .. w), which the
    // assertions above and the slices' lengths make safe.
    each_cell(w, st, 0, m, |p, g| {
        // SAFETY: p < m, g < last, off[v] + last <= u.len().
        unsafe {
            let q: [f64; N] = std::array::from_fn(|v| *u.get_unchecked(off[v] + g));
            put(wv, m, p, &gas.primitive(&q));
        }
    });
    half_steps::<N, G, L>(gas, wv, wm, wp, m, s, 0.5 * dtdx);
    face_fluxes::<N, G>(gas, wp, wm, flux, m, s);
    let mut any = false;
    each_cell(w, st, 2 * s, m - 2 * s, |p, g| {
        // SAFETY: s <= p < m, g < last.
        unsafe {
            let (f, fm): ([f64; N], [f64; N]) = (get(flux, m, p), get(flux, m, p - s));
            let t: [f64; N] = std::array::from_fn(|k| *u.get_unchecked(off[k] + g) - dtdx * (f[k] - fm[k]));
            let b = !gas.admissible(&t);
            *bad.get_unchecked_mut(p) = b;
            any |= b;
        }
    });
    if any {
        for p in 2 * s..m - 3 * s {
            if bad[p] | bad[p + s] {
                // SAFETY: p + s < m.
                unsafe {
                    let f = gas.flux(&get(wv, m, p), &get(wv, m, p + s));
                    put(flux, m, p, &f);
                }
            }
        }
    }
    for k in 0..N {
        let (fx, uv) = (&flux[k * m..(k + 1) * m], &mut u[off[k]..off[k] + last]);
        each_cell(w, st, 3 * s, m - 3 * s, |p, g| {
            // SAFETY: s <= p < m, g < last.
            unsafe { *uv.get_unchecked_mut(g) -= dtdx * (fx.get_unchecked(p) - fx.get_unchecked(p - s)) };
        });
    }
}
