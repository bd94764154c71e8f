//! The RTVD step of a set of lines: split fluxes of the initial state, the first-order half
//! step, the limited second-order face fluxes, the conservative update, and the positivity
//! guard (first-order fluxes, or flux-corrected transport for the pressureless fluid).

use super::limiter::{Lim, MinmodL, MoncenL, SuperbeeL, VanLeerL};
use super::{LineFlux, Lines};
use crate::config::Limiter;

/// The range (min, max) of one velocity component over cells i - 1, i, i + 1 before the
/// step, widened by 1e-12 of its largest magnitude: a bound of the discrete maximum
/// principle of a pressureless fluid. The first-order upwind update (c = |v|,
/// dt |v| / dx <= 1) is a mass-weighted mean of those velocities, so it lies within it.
#[inline(always)]
fn range3(a: f64, b: f64, c: f64) -> (f64, f64) {
    let (lo, hi) = (a.min(b).min(c), a.max(b).max(c));
    // Widened by the round-off of m_k / rho, so that a uniform velocity is not a bound of
    // zero width that rounding alone breaks.
    let tol = 1e-12 * lo.abs().max(hi.abs());
    (lo - tol, hi + tol)
}

/// Whether every velocity component of the state `t` (with `t[0] > 0`) lies in `range`,
/// compared as v_min rho <= m_k <= v_max rho (no division).
#[inline(always)]
pub(super) fn within<const N: usize>(t: &[f64; N], range: &[(f64, f64); 3]) -> bool {
    let mut ok = true;
    for k in 1..N.min(4) {
        let (lo, hi) = range[k - 1];
        ok &= (t[k] >= lo * t[0]) & (t[k] <= hi * t[0]);
    }
    ok
}

/// The Zalesak (1979) flux-correction factor of one cell: the largest R in [0, 1] such that
/// the first-order update `u1` plus R times every antidiffusive contribution that works
/// against a bound (`ar`, `al`: second- minus first-order flux at the right and left face)
/// keeps the velocity in `range` and the density above a tenth of its first-order value.
/// Each bound is a linear function q(u) <= 0 of the state (m_k - v_max rho, v_min rho -
/// m_k, -rho); the first-order update meets it with margin -q(u1).
#[inline(always)]
pub(super) fn zalesak_factor<const N: usize>(
    u1: &[f64; N],
    ar: &[f64; N],
    al: &[f64; N],
    range: &[(f64, f64); 3],
    dtdx: f64,
) -> f64 {
    let mut r: f64 = 1.0;
    let mut bound = |q: &dyn Fn(&[f64; N]) -> f64, margin: f64| {
        // The change of q from the corrections is dtdx (q(al) - q(ar)) for full factors.
        let adverse = dtdx * ((-q(ar)).max(0.0) + q(al).max(0.0));
        if adverse > margin {
            r = r.min(margin.max(0.0) / adverse);
        }
    };
    bound(&|u| -u[0], 0.9 * u1[0]);
    for k in 1..N.min(4) {
        let (lo, hi) = range[k - 1];
        bound(&|u| u[k] - hi * u[0], hi * u1[0] - u1[k]);
        bound(&|u| lo * u[0] - u[k], u1[k] - lo * u1[0]);
    }
    r
}

/// Scratch arrays of the kernel, sized once for the largest set of lines and reused.
#[derive(Debug, Default, Clone)]
pub struct Workspace {
    /// Split fluxes of the initial state (kept for the first-order fluxes of the guard).
    fr1: Vec<f64>,
    fl1: Vec<f64>,
    /// Split fluxes of the half-step state.
    fr: Vec<f64>,
    fl: Vec<f64>,
    flux: Vec<f64>,
    /// The cell-centred magnetic field of the lines (magnetic fluxes only).
    ab: Vec<f64>,
    /// Per packed cell: 1 where the second-order update is not admissible.
    bad: Vec<u8>,
    /// Per packed cell: its flux-correction factor (fluids with a velocity bound).
    rlim: Vec<f64>,
    /// Per packed cell: the velocity components before the step (fluids with a velocity
    /// bound).
    vel: Vec<f64>,
    /// The packing of the last call: cells per variable and first line read.
    packed: (usize, usize),
}

impl Workspace {
    /// The flux of sweep variable `v` through the upper face of line `l` (counted as in
    /// [`Lines`]) that the last call's update used, for one-lane lines.
    pub fn face_flux(&self, v: usize, l: usize) -> f64 {
        let (m, first) = self.packed;
        self.flux[v * m + l - first]
    }

    fn ensure(&mut self, n: usize) {
        if self.fr.len() < n {
            for a in [&mut self.fr1, &mut self.fl1, &mut self.fr, &mut self.fl, &mut self.flux] {
                a.resize(n, 0.0);
            }
        }
    }
}

/// The split fluxes `fr`, `fl` of the state `u` (variable v from `off[v]`, `m` packed
/// cells in lines `st` apart). A function of its own so that the compiler knows the arrays
/// apart and vectorises it.
#[allow(clippy::too_many_arguments)]
#[inline(never)]
fn split_fluxes<const N: usize, E: LineFlux<N>>(
    eos: &E,
    u: &[f64],
    off: &[usize; N],
    last: usize,
    ab: &[f64],
    fr: &mut [f64],
    fl: &mut [f64],
    w: usize,
    st: usize,
) {
    let m = fr.len() / N;
    assert!(fl.len() == N * m && (!E::MAGNETIC || ab.len() >= 3 * m));
    assert!(off.iter().all(|&o| o + last <= u.len()) && (m / w - 1) * st + w <= last);
    each_cell(w, st, 0, m, |p, g| {
        // SAFETY: p < m, g < last and off[v] + last <= u.len() (asserted above).
        unsafe {
            let x: [f64; N] = std::array::from_fn(|v| *u.get_unchecked(off[v] + g));
            split_cell(eos, &x, ab, fr, fl, m, p);
        }
    });
}

/// The split fluxes of the state `x` of packed cell `p` into `fr`, `fl` (`m` per variable).
///
/// # Safety
/// `p < m`, `fr` and `fl` hold `N m` entries and, for a magnetic flux, `ab` `3 m`.
#[inline(always)]
unsafe fn split_cell<const N: usize, E: LineFlux<N>>(
    eos: &E,
    x: &[f64; N],
    ab: &[f64],
    fr: &mut [f64],
    fl: &mut [f64],
    m: usize,
    p: usize,
) {
    // SAFETY: as the caller promises.
    unsafe {
        let bb: [f64; 3] = if E::MAGNETIC {
            std::array::from_fn(|q| *ab.get_unchecked(q * m + p))
        } else {
            [0.0; 3]
        };
        let (f, c) = eos.flux(x, &bb);
        for v in 0..N {
            let cu = c * x[v];
            *fr.get_unchecked_mut(v * m + p) = 0.5 * (cu + f[v]);
            *fl.get_unchecked_mut(v * m + p) = 0.5 * (cu - f[v]);
        }
    }
}

/// The first-order upwind half step of packed cells `s .. m - s` (`s = w`) from the state
/// `u` (variable v from `off[v]`, lines `st` apart) and the split fluxes `fr1`, `fl1` of
/// that state, and the split fluxes `fr`, `fl` of the half-step state, which is not stored.
/// A function of its own so that the compiler knows the arrays apart and vectorises it.
#[allow(clippy::too_many_arguments)]
#[inline(never)]
fn half_step_fluxes<const N: usize, E: LineFlux<N>>(
    eos: &E,
    u: &[f64],
    off: &[usize; N],
    last: usize,
    ab: &[f64],
    fr1: &[f64],
    fl1: &[f64],
    fr: &mut [f64],
    fl: &mut [f64],
    w: usize,
    st: usize,
    hdt: f64,
) {
    let s = w;
    let m = fr1.len() / N;
    assert!(fl1.len() == N * m && fr.len() == N * m && fl.len() == N * m && m >= 2 * s);
    assert!(off.iter().all(|&o| o + last <= u.len()) && (!E::MAGNETIC || ab.len() >= 3 * m));
    // The cell loop is written out (not a closure handed to `each_cell`): the compiler did
    // not inline the closure of the magnetic flux, and then made a call per cell.
    macro_rules! cell {
        ($p:expr, $g:expr) => {{
            let (p, g) = ($p, $g);
            // SAFETY: s <= p < m - s, so p - s and p + s < m; g < last and off[v] + last <=
            // u.len(); the field holds 3 m entries (all asserted above).
            unsafe {
                let x: [f64; N] = std::array::from_fn(|v| {
                    let r = |q: usize| *fr1.get_unchecked(v * m + q);
                    let l = |q: usize| *fl1.get_unchecked(v * m + q);
                    let (fp, fm) = (r(p) - l(p + s), r(p - s) - l(p));
                    *u.get_unchecked(off[v] + g) - hdt * (fp - fm)
                });
                split_cell(eos, &x, ab, fr, fl, m, p);
            }
        }};
    }
    if st == w {
        for p in s..m - s {
            cell!(p, p);
        }
    } else {
        for li in 1..m / w - 1 {
            for q in 0..w {
                cell!(li * w + q, li * st + q);
            }
        }
    }
}

/// Second-order face fluxes at faces i+1/2 for packed cells `lo .. hi`: the upwinded F_R and
/// F_L, each corrected by half its limited difference.
#[inline(always)]
fn second_order_flux<L: Lim>(fr: &[f64], fl: &[f64], flux: &mut [f64], s: usize, lo: usize, hi: usize) {
    assert!(lo >= s && hi + 2 * s <= fr.len() && fr.len() == fl.len() && flux.len() >= hi);
    for i in lo..hi {
        // SAFETY: i - s >= 0 and i + 2s < len by the assertion.
        unsafe {
            let r0 = *fr.get_unchecked(i);
            let rm = *fr.get_unchecked(i - s);
            let rp = *fr.get_unchecked(i + s);
            let l0 = *fl.get_unchecked(i);
            let lp = *fl.get_unchecked(i + s);
            let lpp = *fl.get_unchecked(i + 2 * s);
            let fright = r0 + 0.5 * L::lim(rp - r0, r0 - rm);
            let fleft = lp + 0.5 * L::lim(l0 - lp, lp - lpp);
            *flux.get_unchecked_mut(i) = fright - fleft;
        }
    }
}

/// Advances lines `lines.l0 .. lines.l1` of the block array `u` by one RTVD step of `dt`
/// (`dtdx = dt / dx`), in place. `vars` are the block variables in sweep order (density,
/// normal momentum, transverse momenta, energy), `vstride` the distance between variables.
/// The three lines beyond each end are read, not written. `aux` is, for fluids that feel
/// the magnetic field, the cell-centred field (same layout and `vstride` as `u`) and the
/// indices of its normal and transverse components.
#[allow(clippy::too_many_arguments)]
pub fn rtvd_lines<const N: usize, E: LineFlux<N>>(
    eos: &E,
    limiter: Limiter,
    u: &mut [f64],
    vstride: usize,
    vars: &[usize; N],
    lines: &Lines,
    dtdx: f64,
    ws: &mut Workspace,
    aux: Option<(&[f64], [usize; 3])>,
) {
    match limiter {
        Limiter::VanLeer => rtvd_lines_lim::<N, E, VanLeerL>(eos, u, vstride, vars, lines, dtdx, ws, aux),
        Limiter::Minmod => rtvd_lines_lim::<N, E, MinmodL>(eos, u, vstride, vars, lines, dtdx, ws, aux),
        Limiter::Moncen => rtvd_lines_lim::<N, E, MoncenL>(eos, u, vstride, vars, lines, dtdx, ws, aux),
        Limiter::Superbee => rtvd_lines_lim::<N, E, SuperbeeL>(eos, u, vstride, vars, lines, dtdx, ws, aux),
    }
}

/// Calls `f(p, g)` for packed cells `lo .. hi` (multiples of `w`: whole lines), `g` being
/// the cell's offset in the block array from the first line read. Lines that lie back to
/// back (`stride == w`) are walked as one contiguous run. No division in the loop (the
/// HLLC sweeps walk their lines with it too).
#[inline(always)]
pub(crate) fn each_cell(w: usize, stride: usize, lo: usize, hi: usize, mut f: impl FnMut(usize, usize)) {
    if stride == w {
        for p in lo..hi {
            f(p, p);
        }
    } else {
        for li in lo / w..hi / w {
            let (pb, gb) = (li * w, li * stride);
            for q in 0..w {
                f(pb + q, gb + q);
            }
        }
    }
}

/// Calls `f(p, g, n)` for the runs of packed cells `lo .. hi` (multiples of `w`: whole
/// lines) that lie contiguous both packed and in the block array: `n` cells from packed
/// cell `p` and block offset `g` (from the first line read). Lines that lie back to back
/// (`stride == w`) are one run. A closure that takes slices of length `n` at `p` and `g`
/// loops without bounds checks, and vectorises.
#[inline(always)]
fn each_run(w: usize, stride: usize, lo: usize, hi: usize, mut f: impl FnMut(usize, usize, usize)) {
    if stride == w {
        f(lo, lo, hi - lo);
    } else {
        for li in lo / w..hi / w {
            f(li * w, li * stride, w);
        }
    }
}

/// The conservative update of packed cells `lo .. hi` of every variable from the face
/// fluxes `flux` (`flux[v m + p]` through the right face of cell p, `m` per variable), in
/// place in `u` (variable v from `off[v]`, `last` elements read, lines `st` apart). Each run
/// loops over slices, without bounds checks, and vectorises.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn update_lines<const N: usize>(
    u: &mut [f64],
    off: &[usize; N],
    last: usize,
    flux: &[f64],
    w: usize,
    st: usize,
    lo: usize,
    hi: usize,
    dtdx: f64,
) {
    let (s, m) = (w, flux.len() / N);
    for v in 0..N {
        let fx = &flux[v * m..(v + 1) * m];
        let uv = &mut u[off[v]..off[v] + last];
        each_run(w, st, lo, hi, |p, g, n| {
            let (d, f, fm) = (&mut uv[g..g + n], &fx[p..p + n], &fx[p - s..p - s + n]);
            for i in 0..n {
                d[i] -= dtdx * (f[i] - fm[i]);
            }
        });
    }
}

#[allow(clippy::too_many_arguments)]
fn rtvd_lines_lim<const N: usize, E: LineFlux<N>, L: Lim>(
    eos: &E,
    u: &mut [f64],
    vstride: usize,
    vars: &[usize; N],
    lines: &Lines,
    dtdx: f64,
    ws: &mut Workspace,
    aux: Option<(&[f64], [usize; 3])>,
) {
    // Lines read beyond each end: 3 for the scheme; a fluid with a positivity guard needs
    // the admissibility of the first line beyond each end too (it decides the flux of the
    // end faces), which reads one line more.
    let ext = if E::POSITIVITY { 4 } else { 3 };
    assert!(lines.l0 >= ext && lines.l1 > lines.l0);
    let w = lines.lanes;
    let s = w;
    let first = lines.l0 - ext;
    let nl = lines.l1 - lines.l0 + 2 * ext;
    let m = nl * w;
    let st = lines.stride;
    // Offsets of the first cell read, per variable; every cell touched below lies in u.
    let off: [usize; N] = std::array::from_fn(|v| vars[v] * vstride + lines.base + first * st);
    let last = (nl - 1) * st + w;
    assert!(off.iter().all(|&o| o + last <= u.len()) && st >= w);
    ws.ensure(N * m);
    ws.packed = (m, first);
    if E::POSITIVITY {
        ws.bad.resize(ws.bad.len().max(m), 0);
    }
    if E::VELOCITY_BOUND {
        ws.rlim.resize(ws.rlim.len().max(m), 0.0);
        ws.vel.resize(ws.vel.len().max(3 * m), 0.0);
    }
    let Workspace {
        fr1,
        fl1,
        fr,
        fl,
        flux,
        ab,
        bad,
        rlim,
        vel,
        ..
    } = ws;
    let (fr1, fl1) = (&mut fr1[..N * m], &mut fl1[..N * m]);
    let (fr, fl, flux) = (&mut fr[..N * m], &mut fl[..N * m], &mut flux[..N * m]);
    // The magnetic field, packed like the lines (it does not change during the step).
    if E::MAGNETIC {
        let (a, avars) = aux.expect("a magnetic flux needs the cell-centred field");
        ab.resize(3 * m, 0.0);
        for q in 0..3 {
            let o = avars[q] * vstride + lines.base + first * st;
            assert!(o + last <= a.len());
            let dst = &mut ab[q * m..(q + 1) * m];
            each_run(w, st, 0, m, |p, g, n| {
                dst[p..p + n].copy_from_slice(&a[o + g..o + g + n])
            });
        }
    }
    let ab = &ab[..];

    // Stage 1: split fluxes of the initial state, read in place.
    split_fluxes::<N, E>(eos, u, &off, last, ab, fr1, fl1, w, st);
    let (fr1, fl1) = (&fr1[..], &fl1[..]);
    // The first-order upwind flux of the initial state through the right face of packed
    // cell p (the guard takes it for faces next to a cell whose update is not admissible).
    let flux1 = |v: usize, p: usize| fr1[v * m + p] - fl1[v * m + p + s];
    // Stage 2: the first-order upwind half step of packed cells s .. m - s, and at once the
    // split fluxes of that half-step state (the state itself is not stored).
    half_step_fluxes::<N, E>(eos, u, &off, last, ab, fr1, fl1, fr, fl, w, st, 0.5 * dtdx);
    // The full step from the initial state with the fluxes of the half-step state, limited
    // to second order, is written in place for lines ext .. nl - ext.
    // Without the positivity guard these are the fluxes of the update; with it (first-order
    // flux correction), the second-order fluxes of every face from the one below line 3 to
    // the one above line nl - 4, ...
    for v in 0..N {
        let (r, lf) = (&fr[v * m..(v + 1) * m], &fl[v * m..(v + 1) * m]);
        second_order_flux::<L>(r, lf, &mut flux[v * m..(v + 1) * m], s, 2 * s, m - 3 * s);
    }
    if !E::POSITIVITY {
        update_lines(u, &off, last, flux, w, st, 3 * s, m - 3 * s, dtdx);
        return;
    }
    // ... the admissibility of the second-order update of lines 3 .. nl - 3 (the advanced
    // lines and one beyond each end, so that both sides of a block face decide alike),
    // counted in one pass over the cells without storing the tentative states (the same
    // expression as the update below, so the same bits) ...
    let mut nbad = 0u32;
    let tentative = |p: usize, g: usize| -> [f64; N] {
        std::array::from_fn(|v| {
            // SAFETY: p, p - s < m and off[v] + g < off[v] + last <= u.len() (checked above).
            unsafe {
                let fx = flux.get_unchecked(v * m + p) - flux.get_unchecked(v * m + p - s);
                u.get_unchecked(off[v] + g) - dtdx * fx
            }
        })
    };
    // A pressureless fluid's velocities are also bounded by those the update mixes: the
    // velocities of lines 2 .. nl - 2 before the step, one division each.
    let nk = (N - 1).min(3);
    if E::VELOCITY_BOUND {
        let vel = &mut vel[..nk * m];
        each_cell(w, st, 2 * s, m - 2 * s, |p, g| {
            for k in 0..nk {
                vel[k * m + p] = u[off[k + 1] + g] / u[off[0] + g];
            }
        });
    }
    let vel = &vel[..];
    let vrange = |p: usize| -> [(f64, f64); 3] {
        std::array::from_fn(|j| {
            let o = j.min(nk - 1) * m;
            // SAFETY: p - s .. p + s lie in lines 2 .. nl - 2, filled above (nk * m entries).
            unsafe {
                range3(
                    *vel.get_unchecked(o + p - s),
                    *vel.get_unchecked(o + p),
                    *vel.get_unchecked(o + p + s),
                )
            }
        })
    };
    let ok = |p: usize, g: usize| -> bool {
        let t = tentative(p, g);
        let mut ok = eos.admissible(&t);
        if E::VELOCITY_BOUND {
            ok = ok && within(&t, &vrange(p));
        }
        ok
    };
    if E::VELOCITY_BOUND {
        // Velocity bounds are often broken somewhere in a set of lines: mark at once.
        let bad = &mut bad[..m];
        bad[..3 * s].fill(0);
        bad[m - 3 * s..].fill(0);
        each_cell(w, st, 3 * s, m - 3 * s, |p, g| {
            let b = !ok(p, g);
            bad[p] = b as u8;
            nbad += b as u32;
        });
    } else {
        each_cell(w, st, 3 * s, m - 3 * s, |p, g| {
            nbad += !ok(p, g) as u32;
        });
    }
    if nbad == 0 {
        update_lines(u, &off, last, flux, w, st, 4 * s, m - 4 * s, dtdx);
        return;
    }
    let bad = &mut bad[..m];
    if !E::VELOCITY_BOUND {
        bad.fill(0);
        each_cell(w, st, 3 * s, m - 3 * s, |p, g| {
            bad[p] = !ok(p, g) as u8;
        });
    }
    // ... and a face next to a cell whose update is not admissible takes the first-order
    // flux of the initial state, which keeps density and pressure positive (for a freezing
    // speed of at least |v| + c_s and dt c / dx <= 1 each split flux u c +- F is an
    // admissible state times c, and the first-order update is a positive sum of them).
    // A pressureless fluid keeps as much of the second-order correction on such a face as
    // the bounds of both its cells allow (flux-corrected transport with the factors of
    // [`zalesak_factor`]); a cell whose update broke its bounds then meets them, since
    // both its faces take at most its own factor.
    if E::VELOCITY_BOUND {
        let rl = &mut rlim[..m];
        each_cell(w, st, 3 * s, m - 3 * s, |p, g| {
            // Only the cells beside a face that is corrected need their factor.
            if bad[p - s] | bad[p] | bad[p + s] == 0 {
                return;
            }
            let fx = |f: &[f64], q: usize| -> [f64; N] { std::array::from_fn(|v| f[v * m + q]) };
            let f1r: [f64; N] = std::array::from_fn(|v| flux1(v, p));
            let f1l: [f64; N] = std::array::from_fn(|v| flux1(v, p - s));
            let (f2r, f2l) = (fx(flux, p), fx(flux, p - s));
            let u1: [f64; N] = std::array::from_fn(|v| u[off[v] + g] - dtdx * (f1r[v] - f1l[v]));
            let ar: [f64; N] = std::array::from_fn(|v| f2r[v] - f1r[v]);
            let al: [f64; N] = std::array::from_fn(|v| f2l[v] - f1l[v]);
            rl[p] = zalesak_factor(&u1, &ar, &al, &vrange(p), dtdx);
        });
        for p in 3 * s..m - 4 * s {
            if bad[p] | bad[p + s] != 0 {
                let th = rl[p].min(rl[p + s]);
                for v in 0..N {
                    let f1 = flux1(v, p);
                    flux[v * m + p] = f1 + th * (flux[v * m + p] - f1);
                }
            }
        }
    } else {
        for p in 3 * s..m - 4 * s {
            if bad[p] | bad[p + s] != 0 {
                for v in 0..N {
                    flux[v * m + p] = flux1(v, p);
                }
            }
        }
    }
    update_lines(u, &off, last, flux, w, st, 4 * s, m - 4 * s, dtdx);
}
