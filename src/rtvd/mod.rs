//! The one-dimensional Relaxing TVD kernel (Jin & Xin 1995 relaxation; Pen, Arras & Wong
//! 2003; Trac & Pen 2003), as used by Piernik.
//!
//! For a conservation law u_t + F(u)_x = 0 and a per-cell freezing speed c >= |dF/du|, the
//! flux is split into a right-moving part F_R = (c u + F)/2 and a left-moving part
//! F_L = (c u - F)/2 (F = F_R - F_L). Each is upwinded: F_R from the cell on the left of a
//! face, F_L from the cell on the right. One step is
//!
//! 1. a first-order half step: u^{n+1/2} = u^n - dt/(2 dx) (F_{i+1/2} - F_{i-1/2}) with
//!    F_{i+1/2} = F_R,i - F_L,i+1;
//! 2. a full step from u^n with fluxes of u^{n+1/2}, corrected to second order by a flux
//!    limiter: F_R at face i+1/2 is F_R,i + lim(ΔF_R,i+1/2, ΔF_R,i-1/2)/2, and F_L at the
//!    face is F_L,i+1 - lim(ΔF_L,i+1/2, ΔF_L,i+3/2)/2 (with ΔF_L taken toward its upwind side).
//!
//! No division by c appears, so c = 0 (dust at rest) is allowed.
//!
//! The kernel works on a *pencil bundle*: `W` independent lines of length `L`, stored
//! variable-major and then line-index-major, `buf[v * (L W) + l W + w]`. Neighbours along a
//! line are `W` apart, so the inner loops run over contiguous memory for any sweep direction
//! (W = 1 for x sweeps, W = a tile of x cells for y and z sweeps) and vectorise.

use serde::Deserialize;

/// Flux limiter of the second-order correction. `lim(a, b)` is the limited difference (the
/// face value is the cell value plus half of it); all are zero when a and b differ in sign.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Limiter {
    /// van Leer: 2ab/(a+b) (the default).
    #[default]
    #[serde(rename = "vanleer")]
    VanLeer,
    /// minmod: the smaller of the two.
    Minmod,
    /// Monotonised central: min(2|a|, 2|b|, |a+b|/2).
    Moncen,
    /// superbee: max(min(2|a|,|b|), min(|a|,2|b|)).
    Superbee,
}

impl Limiter {
    /// Name as written in the problem file.
    pub fn name(self) -> &'static str {
        match self {
            Limiter::VanLeer => "vanleer",
            Limiter::Minmod => "minmod",
            Limiter::Moncen => "moncen",
            Limiter::Superbee => "superbee",
        }
    }
}

#[inline(always)]
fn vanleer(a: f64, b: f64) -> f64 {
    let p = a * b;
    let r = 2.0 * p / (a + b);
    if p > 0.0 {
        r
    } else {
        0.0
    }
}

#[inline(always)]
fn minmod(a: f64, b: f64) -> f64 {
    let m = a.abs().min(b.abs()).copysign(a);
    if a * b > 0.0 {
        m
    } else {
        0.0
    }
}

#[inline(always)]
fn moncen(a: f64, b: f64) -> f64 {
    let m = (2.0 * a.abs()).min(2.0 * b.abs()).min(0.5 * (a + b).abs()).copysign(a);
    if a * b > 0.0 {
        m
    } else {
        0.0
    }
}

#[inline(always)]
fn superbee(a: f64, b: f64) -> f64 {
    let (aa, ab) = (a.abs(), b.abs());
    let m = (2.0 * aa).min(ab).max(aa.min(2.0 * ab)).copysign(a);
    if a * b > 0.0 {
        m
    } else {
        0.0
    }
}

/// The flux of one fluid kind along the sweep direction, and its freezing speed.
///
/// `u` is in sweep order: density, normal momentum, the two transverse momenta, then (for
/// an adiabatic gas) total energy.
pub trait LineFlux<const N: usize> {
    /// Returns (F(u), c) for one cell.
    fn flux(&self, u: &[f64; N]) -> ([f64; N], f64);
}

/// Adiabatic ideal gas.
#[derive(Debug, Clone, Copy)]
pub struct Adiabatic {
    /// Adiabatic index.
    pub gamma: f64,
    /// Freezing-speed smoothing (units of c_s).
    pub smooth: f64,
}

/// Isothermal gas.
#[derive(Debug, Clone, Copy)]
pub struct Isothermal {
    /// Sound speed.
    pub cs: f64,
    /// Freezing-speed smoothing (units of c_s).
    pub smooth: f64,
}

/// Pressureless dust.
#[derive(Debug, Clone, Copy)]
pub struct Dust;

/// Freezing speed c = c_s + sqrt(v^2 + (s c_s)^2): at least |v| + c_s, smooth in v.
#[inline(always)]
pub fn freezing(v: f64, cs: f64, smooth: f64) -> f64 {
    let a = smooth * cs;
    cs + (v * v + a * a).sqrt()
}

impl LineFlux<5> for Adiabatic {
    #[inline(always)]
    fn flux(&self, u: &[f64; 5]) -> ([f64; 5], f64) {
        let [rho, mn, m1, m2, e] = *u;
        let v = mn / rho;
        let ek = 0.5 * (mn * mn + m1 * m1 + m2 * m2) / rho;
        let p = (self.gamma - 1.0) * (e - ek);
        let cs = (self.gamma * p / rho).max(0.0).sqrt();
        let c = freezing(v, cs, self.smooth);
        ([mn, mn * v + p, m1 * v, m2 * v, (e + p) * v], c)
    }
}

impl LineFlux<4> for Isothermal {
    #[inline(always)]
    fn flux(&self, u: &[f64; 4]) -> ([f64; 4], f64) {
        let [rho, mn, m1, m2] = *u;
        let v = mn / rho;
        let p = self.cs * self.cs * rho;
        let c = freezing(v, self.cs, self.smooth);
        ([mn, mn * v + p, m1 * v, m2 * v], c)
    }
}

impl LineFlux<4> for Dust {
    #[inline(always)]
    fn flux(&self, u: &[f64; 4]) -> ([f64; 4], f64) {
        let [rho, mn, m1, m2] = *u;
        let v = mn / rho;
        ([mn, mn * v, m1 * v, m2 * v], v.abs())
    }
}

/// Scratch arrays of the kernel, sized once for the largest bundle and reused.
#[derive(Debug, Default, Clone)]
pub struct Workspace {
    uh: Vec<f64>,
    fr: Vec<f64>,
    fl: Vec<f64>,
    flux: Vec<f64>,
}

impl Workspace {
    fn ensure(&mut self, n: usize) {
        if self.uh.len() < n {
            self.uh.resize(n, 0.0);
            self.fr.resize(n, 0.0);
            self.fl.resize(n, 0.0);
            self.flux.resize(n, 0.0);
        }
    }
}

/// Split fluxes F_R, F_L of every cell in `lo..hi` of a bundle (`m` entries per variable).
#[inline(always)]
fn split_fluxes<const N: usize, E: LineFlux<N>>(
    eos: &E,
    u: &[f64],
    fr: &mut [f64],
    fl: &mut [f64],
    m: usize,
    lo: usize,
    hi: usize,
) {
    assert!(u.len() >= N * m && fr.len() >= N * m && fl.len() >= N * m && hi <= m);
    for i in lo..hi {
        // SAFETY: i < hi <= m and every slice holds at least N*m entries (asserted above).
        unsafe {
            let x: [f64; N] = std::array::from_fn(|v| *u.get_unchecked(v * m + i));
            let (f, c) = eos.flux(&x);
            for v in 0..N {
                let cu = c * x[v];
                *fr.get_unchecked_mut(v * m + i) = 0.5 * (cu + f[v]);
                *fl.get_unchecked_mut(v * m + i) = 0.5 * (cu - f[v]);
            }
        }
    }
}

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

/// Advances a bundle of `w` lines of length `l` (variables in sweep order, layout as in the
/// module doc) by one RTVD step of `dt`, with `dtdx = dt / dx`. Only cells at least 3 from
/// either end of each line are valid afterwards; the caller keeps [`crate::mesh::NG`] >= 3
/// ghost cells at each end.
pub fn rtvd_step<const N: usize, E: LineFlux<N>>(
    eos: &E,
    limiter: Limiter,
    u: &mut [f64],
    l: usize,
    w: usize,
    dtdx: f64,
    ws: &mut Workspace,
) {
    match limiter {
        Limiter::VanLeer => rtvd_step_lim::<N, E, VanLeerL>(eos, u, l, w, dtdx, ws),
        Limiter::Minmod => rtvd_step_lim::<N, E, MinmodL>(eos, u, l, w, dtdx, ws),
        Limiter::Moncen => rtvd_step_lim::<N, E, MoncenL>(eos, u, l, w, dtdx, ws),
        Limiter::Superbee => rtvd_step_lim::<N, E, SuperbeeL>(eos, u, l, w, dtdx, ws),
    }
}

/// A limiter as a type, so that each kernel is compiled with its limiter inlined.
trait Lim {
    fn lim(a: f64, b: f64) -> f64;
}
struct VanLeerL;
struct MinmodL;
struct MoncenL;
struct SuperbeeL;
impl Lim for VanLeerL {
    #[inline(always)]
    fn lim(a: f64, b: f64) -> f64 {
        vanleer(a, b)
    }
}
impl Lim for MinmodL {
    #[inline(always)]
    fn lim(a: f64, b: f64) -> f64 {
        minmod(a, b)
    }
}
impl Lim for MoncenL {
    #[inline(always)]
    fn lim(a: f64, b: f64) -> f64 {
        moncen(a, b)
    }
}
impl Lim for SuperbeeL {
    #[inline(always)]
    fn lim(a: f64, b: f64) -> f64 {
        superbee(a, b)
    }
}

fn rtvd_step_lim<const N: usize, E: LineFlux<N>, L: Lim>(
    eos: &E,
    u: &mut [f64],
    l: usize,
    w: usize,
    dtdx: f64,
    ws: &mut Workspace,
) {
    let m = l * w;
    let s = w;
    assert!(l >= 7 && u.len() >= N * m);
    ws.ensure(N * m);
    let Workspace { uh, fr, fl, flux } = ws;
    let (uh, fr, fl, flux) = (&mut uh[..N * m], &mut fr[..N * m], &mut fl[..N * m], &mut flux[..N * m]);

    // Stage 1: first-order upwind half step, u -> uh on cells 1 .. l-1.
    split_fluxes::<N, E>(eos, u, fr, fl, m, 0, m);
    let hdt = 0.5 * dtdx;
    for v in 0..N {
        let (r, lf) = (&fr[v * m..(v + 1) * m], &fl[v * m..(v + 1) * m]);
        let fx = &mut flux[v * m..(v + 1) * m];
        for i in 0..m - s {
            fx[i] = r[i] - lf[i + s];
        }
        let (u0, u1) = (&u[v * m..(v + 1) * m], &mut uh[v * m..(v + 1) * m]);
        for i in s..m - s {
            u1[i] = u0[i] - hdt * (fx[i] - fx[i - s]);
        }
    }
    // Stage 2: fluxes of the half-step state, limited to second order; full step from u.
    split_fluxes::<N, E>(eos, uh, fr, fl, m, s, m - s);
    for v in 0..N {
        let (r, lf) = (&fr[v * m..(v + 1) * m], &fl[v * m..(v + 1) * m]);
        let fx = &mut flux[v * m..(v + 1) * m];
        second_order_flux::<L>(r, lf, fx, s, 2 * s, m - 3 * s);
        let u0 = &mut u[v * m..(v + 1) * m];
        for i in 3 * s..m - 3 * s {
            u0[i] -= dtdx * (fx[i] - fx[i - s]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limiters_are_symmetric_tvd() {
        for lim in [vanleer, minmod, moncen, superbee] {
            assert_eq!(lim(1.0, -1.0), 0.0);
            assert_eq!(lim(0.0, 1.0), 0.0);
            assert!((lim(1.0, 1.0) - 1.0).abs() < 1e-15);
            assert_eq!(lim(0.3, 0.7), lim(0.7, 0.3));
            assert!(lim(0.3, 0.7) <= 2.0 * 0.3 + 1e-15);
        }
        assert!((vanleer(1.0, 3.0) - 1.5).abs() < 1e-15);
        assert_eq!(minmod(1.0, 3.0), 1.0);
        assert_eq!(moncen(1.0, 3.0), 2.0);
        assert_eq!(superbee(1.0, 3.0), 2.0);
    }

    /// Linear advection of a smooth profile with dust at uniform velocity: exact shift after
    /// one period, second order.
    #[test]
    fn uniform_advection_converges_second_order() {
        let mut errs = vec![];
        for &n in &[64usize, 128, 256] {
            let l = n + 8;
            let dx = 1.0 / n as f64;
            let mut rho: Vec<f64> = (0..n)
                .map(|i| 1.0 + 0.1 * (2.0 * std::f64::consts::PI * (i as f64 + 0.5) * dx).sin())
                .collect();
            let rho0 = rho.clone();
            let dt = 0.5 * dx;
            let steps = (1.0 / dt).round() as usize;
            let mut ws = Workspace::default();
            let mut u = vec![0.0; 4 * l];
            for _ in 0..steps {
                for i in 0..l {
                    let g = (i + n - 4) % n;
                    u[i] = rho[g];
                    u[l + i] = rho[g];
                    u[2 * l + i] = 0.0;
                    u[3 * l + i] = 0.0;
                }
                rtvd_step::<4, Dust>(&Dust, Limiter::VanLeer, &mut u, l, 1, dt / dx, &mut ws);
                rho.copy_from_slice(&u[4..n + 4]);
            }
            let e: f64 = rho.iter().zip(&rho0).map(|(a, b)| (a - b).abs()).sum::<f64>() / n as f64;
            errs.push(e);
        }
        let o1 = (errs[0] / errs[1]).log2();
        let o2 = (errs[1] / errs[2]).log2();
        assert!(o1 > 1.8 && o2 > 1.8, "orders {o1} {o2}, errors {errs:?}");
    }
}
