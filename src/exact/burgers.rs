//! The inviscid Burgers equation with sine initial data (Lax–Oleinik / Hopf–Lax) and the
//! pressureless dust whose velocity obeys it.

use super::*;

/// Shock formation time `t_s = 1/(2 pi |A|)` for `u0 = A sin(2 pi x)`
/// (infinite for `A = 0`).  For `A > 0` the shock forms at, and stays at,
/// `x = 1/2 (mod 1)`; for `A < 0` at `x = 0 (mod 1)`.
pub fn burgers_sine_shock_time(a: f64) -> f64 {
    if a == 0.0 {
        f64::INFINITY
    } else {
        1.0 / (2.0 * PI * a.abs())
    }
}

/// Full Lax–Oleinik solution at one point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BurgersPoint {
    /// Lagrangian (foot-of-characteristic) coordinate `xi*`, in the same
    /// periodic copy as `x` (`|x - xi*| <= |A| t`).
    pub xi: f64,
    /// Velocity `u = (x - xi*)/t = u0(xi*)`.
    pub u: f64,
    /// Hopf–Lax potential `w(x,t) = min_xi G(xi)`; `u = dw/dx`, `w` is
    /// periodic and Lipschitz (continuous across shocks).
    pub w: f64,
    /// Jacobian `dx/dxi = 1 + t u0'(xi*)` of the Lagrangian map (the dust
    /// density is `rho0 / dxdxi`).
    pub dxdxi: f64,
    /// `true` if `x` sits on a shock (non-unique minimiser); then `xi`, `u`
    /// are the averages of the two one-sided values.
    pub on_shock: bool,
}

/// Safeguarded Newton/bisection (`rtsafe`) for an increasing function on
/// `[a, b]` with `f(a) <= 0 <= f(b)`; `fdf` returns `(f, f')`.
fn root_increasing<F: Fn(f64) -> (f64, f64)>(fdf: F, mut a: f64, mut b: f64, fa: f64, fb: f64, guess: f64) -> f64 {
    if fa >= 0.0 {
        return a;
    }
    if fb <= 0.0 {
        return b;
    }
    let mut x = if guess > a && guess < b { guess } else { 0.5 * (a + b) };
    let mut dx_old = b - a;
    let mut dx = dx_old;
    let (mut fx, mut dfx) = fdf(x);
    for _ in 0..300 {
        if fx == 0.0 {
            return x;
        }
        if fx < 0.0 {
            a = x;
        } else {
            b = x;
        }
        let tol = 2.0 * EPS * (x.abs() + 1e-9);
        if b - a <= tol {
            return x;
        }
        let newton_ok = dfx > 0.0 && {
            let xn = x - fx / dfx;
            xn > a && xn < b && (2.0 * fx).abs() <= (dx_old * dfx).abs()
        };
        dx_old = dx;
        let x_new = if newton_ok {
            dx = fx / dfx;
            x - dx
        } else {
            dx = 0.5 * (b - a);
            a + dx
        };
        if (x_new - x).abs() <= tol {
            return x_new;
        }
        x = x_new;
        let r = fdf(x);
        fx = r.0;
        dfx = r.1;
    }
    x
}

/// Running global minimum of `G` over candidate local minimisers; candidates
/// whose `G` ties the best within rounding (`gtol`) are averaged (shock).
struct BestMinimiser {
    g: f64,
    sum_xi: f64,
    sum_u: f64,
    sum_j: f64,
    count: usize,
}

impl Default for BestMinimiser {
    fn default() -> Self {
        Self {
            g: f64::INFINITY,
            sum_xi: 0.0,
            sum_u: 0.0,
            sum_j: 0.0,
            count: 0,
        }
    }
}

impl BestMinimiser {
    fn offer(&mut self, p: BurgersPoint, gtol: f64) {
        if p.w < self.g - gtol {
            *self = Self {
                g: p.w,
                sum_xi: p.xi,
                sum_u: p.u,
                sum_j: p.dxdxi,
                count: 1,
            };
        } else if (p.w - self.g).abs() <= gtol {
            if (p.xi - self.sum_xi / self.count as f64).abs() <= 1e-12 {
                return; // same root found twice (at a shared breakpoint)
            }
            self.g = self.g.min(p.w);
            self.sum_xi += p.xi;
            self.sum_u += p.u;
            self.sum_j += p.dxdxi;
            self.count += 1;
        }
    }
}

/// Lax–Oleinik minimisation for a reduced point `r` in `[0, 1/2]`, `t > 0`,
/// `a != 0`.  Returns the minimiser in the copy near `r`.
fn burgers_sine_reduced(a: f64, r: f64, t: f64) -> BurgersPoint {
    let k2 = 2.0 * PI;
    let at = a * t;
    let kappa = k2 * at.abs(); // = t / t_s
    let fdf = |xi: f64| {
        let (s, c) = (k2 * xi).sin_cos();
        (xi + at * s - r, 1.0 + k2 * at * c)
    };
    let g_of = |xi: f64| -a * (k2 * xi).cos() / k2 + (r - xi) * (r - xi) / (2.0 * t);
    let point = |xi: f64, on_shock: bool| {
        let (s, c) = (k2 * xi).sin_cos();
        BurgersPoint {
            xi,
            u: a * s,
            w: g_of(xi),
            dxdxi: 1.0 + k2 * at * c,
            on_shock,
        }
    };

    if kappa <= 1.0 {
        // Before (or at) shock formation the characteristic map is monotone:
        // unique root of x = xi + t u0(xi) in [x - |A|t, x + |A|t].
        let w = at.abs();
        let lo = r - w;
        let hi = r + w;
        let guess = r - at * (k2 * r).sin();
        let xi = root_increasing(fdf, lo, hi, fdf(lo).0, fdf(hi).0, guess);
        return point(xi, false);
    }

    // After shock formation: the minimiser satisfies |x - xi| <= |A| t and,
    // from G(xi*) <= G(x), (x - xi)^2/(2t) <= max U0 - min U0 = |A|/pi.
    let half = at.abs().min((2.0 * at.abs() / PI).sqrt()) * (1.0 + 1e-10) + 1e-13;
    let lo = r - half;
    let hi = r + half;
    // Critical points of the characteristic map: cos(2 pi xi) = -1/(2 pi A t),
    // i.e. xi = k +- alpha.  Between them the map is monotone.
    let alpha = (-1.0 / (k2 * at)).acos() / k2;

    let gscale = a.abs() / k2 + half * half / (2.0 * t);
    let gtol = 16.0 * EPS * gscale;
    let mut best = BestMinimiser::default();
    // Root of the characteristic equation on an increasing piece = local
    // minimum of G; decreasing pieces hold local maxima and are skipped.
    let consider = |best: &mut BestMinimiser, pa: f64, fa: f64, pb: f64, fb: f64| {
        if !(fb > fa && fa <= 0.0 && fb >= 0.0) {
            return;
        }
        let guess = pa - fa * (pb - pa) / (fb - fa);
        let xi = root_increasing(fdf, pa, pb, fa, fb, guess);
        best.offer(point(xi, false), gtol);
    };
    // Breakpoints lo < k +- alpha < hi, with F values.
    let mut bp: Vec<(f64, f64)> = Vec::with_capacity(16);
    bp.push((lo, fdf(lo).0));
    let kstart = lo.floor() as i64 - 1;
    let kend = hi.floor() as i64 + 1;
    for k in kstart..=kend {
        for b in [k as f64 - alpha, k as f64 + alpha] {
            if b > bp[bp.len() - 1].0 && b < hi {
                bp.push((b, fdf(b).0));
            }
        }
    }
    bp.push((hi, fdf(hi).0));
    // Visit the pieces outward from the one containing r; G >= -|A|/(2 pi) +
    // dist(r, piece)^2/(2t) on a piece, so a direction is abandoned once this
    // lower bound exceeds the best value found (pure pruning, result unchanged).
    let npieces = bp.len() - 1;
    let ic = (0..npieces).find(|&i| bp[i + 1].0 >= r).unwrap_or(npieces - 1);
    let gmin = -a.abs() / k2;
    let lower_bound = |i: usize| {
        let d = (bp[i].0 - r).max(r - bp[i + 1].0).max(0.0);
        gmin + d * d / (2.0 * t)
    };
    let visit = |best: &mut BestMinimiser, i: usize| consider(best, bp[i].0, bp[i].1, bp[i + 1].0, bp[i + 1].1);
    visit(&mut best, ic);
    let (mut il, mut ir) = (ic as isize - 1, ic + 1);
    let mut left_open = il >= 0;
    let mut right_open = ir < npieces;
    while left_open || right_open {
        let go_left = if left_open && right_open {
            lower_bound(il as usize) <= lower_bound(ir)
        } else {
            left_open
        };
        if go_left {
            let i = il as usize;
            if lower_bound(i) > best.g + gtol {
                left_open = false;
                continue;
            }
            visit(&mut best, i);
            il -= 1;
            left_open = il >= 0;
        } else {
            if lower_bound(ir) > best.g + gtol {
                right_open = false;
                continue;
            }
            visit(&mut best, ir);
            ir += 1;
            right_open = ir < npieces;
        }
    }
    assert!(
        best.count > 0,
        "burgers_sine: no minimiser found (a = {a}, r = {r}, t = {t}) -- this is a bug"
    );
    let n = best.count as f64;
    BurgersPoint {
        xi: best.sum_xi / n,
        u: best.sum_u / n,
        w: best.g,
        dxdxi: best.sum_j / n,
        on_shock: best.count > 1,
    }
}

/// Exact entropy solution of `u_t + (u^2/2)_x = 0`, `u0 = A sin(2 pi x)`,
/// periodic on `[0,1)`, at `(x, t)` for any real `x` and `t >= 0`.
///
/// Uses periodicity and the symmetry `u(1 - x) = -u(x)` (oddness of `u0`
/// about 0 and 1/2) to reduce to `x` in `[0, 1/2]` — this makes the returned
/// solution exactly odd about `x = 1/2`.  At `x = 0` and `x = 1/2 (mod 1)`
/// `u = 0` exactly: these are either expansion centres (unique minimiser
/// `xi* = x`) or the shock (two symmetric minimisers, whose average is
/// returned).  Elsewhere the global minimiser of `G` is found to machine
/// precision (see module docs); if two minimisers tie (only within rounding
/// of a shock) their average is returned.
pub fn burgers_sine_point(a: f64, x: f64, t: f64) -> BurgersPoint {
    assert!(
        a.is_finite() && x.is_finite() && t.is_finite(),
        "burgers_sine: non-finite input (a={a}, x={x}, t={t})"
    );
    assert!(t >= 0.0, "burgers_sine: need t >= 0, got {t}");
    let k2 = 2.0 * PI;
    if a == 0.0 || t == 0.0 {
        let (s, c) = (k2 * x).sin_cos();
        return BurgersPoint {
            xi: x,
            u: a * s,
            w: -a * c / k2,
            dxdxi: 1.0,
            on_shock: false,
        };
    }
    let mut k = x.floor();
    let mut r = x - k;
    if r >= 1.0 {
        r -= 1.0;
        k += 1.0;
    }
    let (s, reflect) = if r > 0.5 { (1.0 - r, true) } else { (r, false) };
    let mut p = burgers_sine_reduced(a, s, t);
    if s == 0.0 || s == 0.5 {
        // symmetry points: u = 0 and xi* = x (unique minimiser or the average
        // of two symmetric ones)
        p.xi = s;
        p.u = 0.0;
    }
    if reflect {
        BurgersPoint {
            xi: k + (1.0 - p.xi),
            u: -p.u,
            ..p
        }
    } else {
        BurgersPoint { xi: k + p.xi, ..p }
    }
}

/// Velocity `u(x,t)` of the exact (entropy) Burgers solution with
/// `u0 = A sin(2 pi x)`; see [`burgers_sine_point`].
pub fn burgers_sine_velocity(a: f64, x: f64, t: f64) -> f64 {
    burgers_sine_point(a, x, t).u
}

/// Lagrangian coordinate `xi*(x,t)` (minimiser of the Lax–Oleinik
/// functional, foot of the characteristic through `(x,t)`), in the same
/// periodic copy as `x`.  On a shock: the average of the two minimisers
/// (= `x` by symmetry).
pub fn burgers_sine_lagrangian(a: f64, x: f64, t: f64) -> f64 {
    burgers_sine_point(a, x, t).xi
}

/// Hopf–Lax potential `w(x,t) = min_xi [U0(xi) + (x - xi)^2/(2t)]`,
/// `U0 = -A cos(2 pi xi)/(2 pi)`; `u = dw/dx`.
pub fn burgers_sine_potential(a: f64, x: f64, t: f64) -> f64 {
    burgers_sine_point(a, x, t).w
}

/// Exact cell average of `u` over `[xa, xb]`: `(w(xb) - w(xa))/(xb - xa)`,
/// valid also for cells containing the shock (no quadrature error; rounding
/// error about `1e-16 |A| / (xb - xa)`).
pub fn burgers_sine_cell_average(a: f64, t: f64, xa: f64, xb: f64) -> f64 {
    if xb == xa {
        return burgers_sine_velocity(a, xa, t);
    }
    (burgers_sine_potential(a, xb, t) - burgers_sine_potential(a, xa, t)) / (xb - xa)
}

fn assert_dust_time(a: f64, t: f64) {
    let ts = burgers_sine_shock_time(a);
    assert!(
        t < ts,
        "dust_sine: density of pressureless dust is only defined before shell crossing, \
         t = {t} >= t_s = 1/(2 pi |A|) = {ts} (A = {a})"
    );
}

/// Density of a pressureless dust with initially uniform density `rho0` and
/// velocity `u0 = A sin(2 pi x)` (velocity obeys Burgers): by mass
/// conservation along characteristics, `rho(x,t) = rho0 / (1 + t u0'(xi*))`,
/// `u0'(xi) = 2 pi A cos(2 pi xi)`.  Valid for `0 <= t < t_s`; panics for
/// `t >= t_s` (shell crossing / delta-function concentration).
pub fn dust_sine_density(rho0: f64, a: f64, x: f64, t: f64) -> f64 {
    assert_dust_time(a, t);
    rho0 / burgers_sine_point(a, x, t).dxdxi
}

/// Exact cell average of the dust density over `[xa, xb]`:
/// mass between two characteristics is conserved, so
/// `int_xa^xb rho dx = rho0 (xi*(xb) - xi*(xa))`.  Valid for `t < t_s`.
pub fn dust_sine_cell_average(rho0: f64, a: f64, t: f64, xa: f64, xb: f64) -> f64 {
    assert_dust_time(a, t);
    if xb == xa {
        return dust_sine_density(rho0, a, xa, t);
    }
    rho0 * (burgers_sine_lagrangian(a, xb, t) - burgers_sine_lagrangian(a, xa, t)) / (xb - xa)
}

/// Fourier (Fubini) series of the pre-shock solution,
/// `u = sum_n b_n sin(2 pi n x)`, `b_n = 2 A (-1)^(n+1) J_n(n s)/(n s)`,
/// `s = t/t_s`, with `b_n` computed independently of the characteristic
/// solver from the integral
/// `b_n = (A/(pi n)) int_0^{2pi} cos(theta) cos(n theta + n s sin theta) dtheta`
/// (periodic trapezoid rule, spectrally accurate).  Used by [`self_check`].
pub(super) fn fubini_coefficients(a: f64, t: f64, nmax: usize, m: usize) -> Vec<f64> {
    let s = t / burgers_sine_shock_time(a) * a.signum();
    (1..=nmax)
        .map(|n| {
            let nf = n as f64;
            let mut sum = 0.0;
            for j in 0..m {
                let th = 2.0 * PI * j as f64 / m as f64;
                sum += th.cos() * (nf * th + nf * s * th.sin()).cos();
            }
            a / (PI * nf) * sum * (2.0 * PI / m as f64)
        })
        .collect()
}
