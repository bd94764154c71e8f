#![allow(dead_code)]
//! Exact (reference) solutions of the hydro tests: used by the integration tests and the
//! speed-against-error study (`piernik-study`).
//!
//! Plain Rust, `std` only.  Two families of solutions are provided:
//!
//! 1. **Exact Riemann solver for the 1-D Euler equations** of an ideal gas
//!    with constant adiabatic index `gamma` (E. F. Toro, *Riemann Solvers and
//!    Numerical Methods for Fluid Dynamics*, 3rd ed., Springer 2009, ch. 4).
//!    The star-region pressure is the root of the pressure function
//!    `f(p) = f_L(p) + f_R(p) + (u_R - u_L)` (Toro eq. 4.5), found by a
//!    Newton iteration (Toro §4.3.2) started from Toro's adaptive guess
//!    (PVRS / two-rarefaction / two-shock, §9.5.1) and converged to machine
//!    precision.  All wave patterns (shock or rarefaction on either side,
//!    contact in between) are handled, and the self-similar solution is
//!    sampled following Toro §4.5.  Vacuum *generation* is not supported: if
//!    the pressure positivity condition (Toro eq. 4.40)
//!    `2/(gamma-1) (c_L + c_R) > u_R - u_L` fails, the solver panics.
//!
//!    API: [`RiemannState`], [`riemann_star`], [`riemann_sample`],
//!    [`riemann_cell_average`] (midpoint sub-sampling, as specified),
//!    [`riemann_cell_average_exact`] (piecewise-exact integration), and the
//!    cached solver object [`ExactRiemann`] (solve once, sample many times —
//!    use it when evaluating on large grids).
//!
//! 2. **Inviscid Burgers equation** `u_t + (u^2/2)_x = 0` on the periodic
//!    domain `[0,1)` with `u0(x) = A sin(2 pi x)`, valid for all `t >= 0`
//!    including after shock formation at `t_s = 1/(2 pi |A|)`, via the
//!    Lax–Oleinik (Hopf–Lax) formula
//!
//!    ```text
//!    u(x,t) = (x - xi*)/t,   xi* = argmin_xi G(xi),
//!    G(xi)  = U0(xi) + (x - xi)^2/(2t),   U0(xi) = -A cos(2 pi xi)/(2 pi).
//!    ```
//!
//!    (P. D. Lax, CPAM 10 (1957) 537; O. A. Oleinik, Usp. Mat. Nauk 12 (1957);
//!    E. Hopf, CPAM 3 (1950) 201; see also L. C. Evans, *PDE*, §3.4.)
//!    Because `u0` has zero mean, `U0` is periodic and the formula holds with
//!    `xi` ranging over the real line.  The minimiser is found *exactly* (to
//!    machine precision) by enumerating all stationary points of `G`, i.e.
//!    the roots of the characteristic equation `x = xi + t u0(xi)`, on every
//!    interval where the characteristic map is monotone increasing (these are
//!    the local minima of `G`, since `G'' = (1 + t u0'(xi))/t`), with a
//!    safeguarded Newton/bisection root finder, and comparing `G` between
//!    them.  Also provided: the Hopf–Lax potential `w = min G` (with
//!    `u = w_x`, giving *exact* cell averages of `u` even across the shock),
//!    and the density of a pressureless dust whose velocity obeys Burgers:
//!    `rho = rho0 / (1 + t u0'(xi*))` (valid before the shock).
//!
//!    API: [`burgers_sine_velocity`], [`burgers_sine_lagrangian`],
//!    [`burgers_sine_potential`], [`burgers_sine_point`],
//!    [`burgers_sine_cell_average`], [`burgers_sine_shock_time`],
//!    [`dust_sine_density`], [`dust_sine_cell_average`].
//!
//! [`self_check`] runs the key assertions (Toro's star states, Sod wave
//! speeds, exact conservation of the sampled Riemann solution, Burgers
//! invariants and the Fubini–Bessel series, dust mass conservation) in a few
//! milliseconds; the main test suite can call it to validate the reference
//! before using it.

use std::f64::consts::PI;

const EPS: f64 = f64::EPSILON;

// ===========================================================================
// Part 1: exact Riemann solver for the 1-D Euler equations
// ===========================================================================

/// Primitive state of a 1-D ideal gas: density, velocity, pressure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RiemannState {
    pub rho: f64,
    pub u: f64,
    pub p: f64,
}

impl RiemannState {
    pub const fn new(rho: f64, u: f64, p: f64) -> Self {
        Self { rho, u, p }
    }

    /// Adiabatic sound speed `c = sqrt(gamma p / rho)`.
    pub fn sound_speed(&self, gamma: f64) -> f64 {
        (gamma * self.p / self.rho).sqrt()
    }

    /// Total energy density `E = p/(gamma-1) + rho u^2/2`.
    pub fn total_energy(&self, gamma: f64) -> f64 {
        self.p / (gamma - 1.0) + 0.5 * self.rho * self.u * self.u
    }

    /// Conserved variables `[rho, rho u, E]`.
    pub fn conserved(&self, gamma: f64) -> [f64; 3] {
        [self.rho, self.rho * self.u, self.total_energy(gamma)]
    }

    /// Physical flux `[rho u, rho u^2 + p, u (E + p)]`.
    pub fn flux(&self, gamma: f64) -> [f64; 3] {
        let e = self.total_energy(gamma);
        [
            self.rho * self.u,
            self.rho * self.u * self.u + self.p,
            self.u * (e + self.p),
        ]
    }

    /// Primitive state from conserved variables `[rho, rho u, E]`.
    pub fn from_conserved(q: [f64; 3], gamma: f64) -> Self {
        let rho = q[0];
        let u = q[1] / rho;
        let p = (gamma - 1.0) * (q[2] - 0.5 * q[1] * u);
        Self { rho, u, p }
    }
}

/// Star-region solution of the Riemann problem (Toro §4.2):
/// pressure `p`, velocity `u` (both continuous across the contact) and the
/// densities left (`rho_l`) and right (`rho_r`) of the contact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RiemannStar {
    pub p: f64,
    pub u: f64,
    pub rho_l: f64,
    pub rho_r: f64,
    /// Number of Newton iterations used for `p`.
    pub iterations: usize,
}

/// Type of a non-linear (acoustic) wave.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WaveKind {
    Shock,
    Rarefaction,
}

/// Gamma-dependent constants, named as in Toro's Fortran code (§4.9).
#[derive(Clone, Copy, Debug)]
struct GammaConsts {
    g1: f64, // (g-1)/(2g)
    g2: f64, // (g+1)/(2g)
    g3: f64, // 2g/(g-1)
    g4: f64, // 2/(g-1)
    g5: f64, // 2/(g+1)
    g6: f64, // (g-1)/(g+1)
    g7: f64, // (g-1)/2
}

impl GammaConsts {
    fn new(g: f64) -> Self {
        Self {
            g1: (g - 1.0) / (2.0 * g),
            g2: (g + 1.0) / (2.0 * g),
            g3: 2.0 * g / (g - 1.0),
            g4: 2.0 / (g - 1.0),
            g5: 2.0 / (g + 1.0),
            g6: (g - 1.0) / (g + 1.0),
            g7: (g - 1.0) / 2.0,
        }
    }
}

/// Pressure function `f_K(p)` and its derivative (Toro eqs. 4.6, 4.7, 4.37):
///
/// * rarefaction (`p <= p_K`): `f_K = 2 c_K/(g-1) [ (p/p_K)^((g-1)/(2g)) - 1 ]`
/// * shock (`p > p_K`): `f_K = (p - p_K) sqrt(A_K / (p + B_K))`,
///   `A_K = 2/((g+1) rho_K)`, `B_K = (g-1)/(g+1) p_K`.
fn pressure_function(p: f64, s: &RiemannState, c: f64, g: &GammaConsts) -> (f64, f64) {
    if p <= s.p {
        let prat = p / s.p;
        let lnr = prat.ln();
        // exp_m1 keeps full relative accuracy for weak rarefactions.
        let f = g.g4 * c * (g.g1 * lnr).exp_m1();
        let df = (-g.g2 * lnr).exp() / (s.rho * c);
        (f, df)
    } else {
        let ak = g.g5 / s.rho;
        let bk = g.g6 * s.p;
        let qrt = (ak / (bk + p)).sqrt();
        let f = (p - s.p) * qrt;
        let df = (1.0 - 0.5 * (p - s.p) / (bk + p)) * qrt;
        (f, df)
    }
}

/// Toro's adaptive initial guess for `p*` (§9.5.1, subroutine GUESSP).
fn guess_pressure(l: &RiemannState, r: &RiemannState, cl: f64, cr: f64, g: &GammaConsts) -> f64 {
    let quser = 2.0;
    let cup = 0.25 * (l.rho + r.rho) * (cl + cr);
    let ppv = (0.5 * (l.p + r.p) + 0.5 * (l.u - r.u) * cup).max(0.0);
    let pmin = l.p.min(r.p);
    let pmax = l.p.max(r.p);
    let qmax = pmax / pmin;
    let pm = if qmax <= quser && pmin <= ppv && ppv <= pmax {
        ppv // primitive-variable (PVRS) guess
    } else if ppv < pmin {
        // two-rarefaction (TRRS) guess -- exact for two rarefactions
        let pq = (l.p / r.p).powf(g.g1);
        let um = (pq * l.u / cl + r.u / cr + g.g4 * (pq - 1.0)) / (pq / cl + 1.0 / cr);
        let ptl = 1.0 + g.g7 * (l.u - um) / cl;
        let ptr = 1.0 + g.g7 * (um - r.u) / cr;
        0.5 * (l.p * ptl.powf(g.g3) + r.p * ptr.powf(g.g3))
    } else {
        // two-shock (TSRS) guess
        let gel = ((g.g5 / l.rho) / (g.g6 * l.p + ppv)).sqrt();
        let ger = ((g.g5 / r.rho) / (g.g6 * r.p + ppv)).sqrt();
        (gel * l.p + ger * r.p - (r.u - l.u)) / (gel + ger)
    };
    if pm.is_finite() && pm > 0.0 {
        pm
    } else {
        0.5 * pmin
    }
}

fn check_state(s: &RiemannState, side: &str) {
    assert!(
        s.rho.is_finite() && s.u.is_finite() && s.p.is_finite() && s.rho > 0.0 && s.p > 0.0,
        "exact Riemann solver: invalid {side} state {s:?} (need finite rho > 0, p > 0)"
    );
}

/// Solve for the star state of the Riemann problem `left | right`.
///
/// Newton iteration on the pressure function (Toro §4.3); because
/// `f(p)` is monotone increasing and concave, Newton converges monotonically
/// after the first step; a non-positive iterate is replaced by `0.1 p_old`.
/// Iterations stop when the relative change drops below `1e-14` (the
/// returned value is then accurate to rounding, by quadratic convergence) or
/// when `|f(p)|` is below its own rounding error.
/// Star velocity: `u* = (u_L + u_R)/2 + (f_R(p*) - f_L(p*))/2` (Toro eq. 4.9);
/// star densities from the shock (eq. 4.50/4.57) or isentropic (eq. 4.53/4.60)
/// relations.
///
/// Panics if the states are unphysical, `gamma <= 1`, or the pressure
/// positivity condition (Toro eq. 4.40) fails (vacuum would be generated).
pub fn riemann_star(left: RiemannState, right: RiemannState, gamma: f64) -> RiemannStar {
    check_state(&left, "left");
    check_state(&right, "right");
    assert!(
        gamma.is_finite() && gamma > 1.0,
        "exact Riemann solver: need gamma > 1, got {gamma}"
    );
    let g = GammaConsts::new(gamma);
    let cl = left.sound_speed(gamma);
    let cr = right.sound_speed(gamma);
    let du = right.u - left.u;
    let du_crit = g.g4 * (cl + cr);
    if du_crit <= du {
        panic!(
            "exact Riemann solver: pressure positivity condition violated \
             (2/(gamma-1)(cL+cR) = {du_crit} <= uR-uL = {du}): the initial data \
             generate vacuum, which is not supported (left = {left:?}, right = {right:?}, gamma = {gamma})"
        );
    }
    let mut p = guess_pressure(&left, &right, cl, cr, &g);
    let mut converged = false;
    let mut iterations = 0;
    for it in 1..=200 {
        iterations = it;
        let (fl, dfl) = pressure_function(p, &left, cl, &g);
        let (fr, dfr) = pressure_function(p, &right, cr, &g);
        let f = fl + fr + du;
        let df = dfl + dfr;
        // f is already zero to within its own rounding error (this is the
        // limiting criterion for ill-conditioned, near-vacuum problems)
        if f.abs() <= 8.0 * EPS * (fl.abs() + fr.abs() + du.abs()) {
            converged = true;
            break;
        }
        let mut pn = p - f / df;
        if !(pn > 0.0 && pn.is_finite()) {
            pn = 0.1 * p;
        }
        let change = 2.0 * (pn - p).abs() / (pn + p);
        p = pn;
        if f == 0.0 || change < 1e-14 {
            converged = true;
            break;
        }
    }
    assert!(
        converged,
        "exact Riemann solver: Newton iteration for p* did not converge \
         (left = {left:?}, right = {right:?}, gamma = {gamma}, last p = {p})"
    );
    let (fl, _) = pressure_function(p, &left, cl, &g);
    let (fr, _) = pressure_function(p, &right, cr, &g);
    let u = 0.5 * (left.u + right.u) + 0.5 * (fr - fl);
    let star_density = |s: &RiemannState| {
        let pr = p / s.p;
        if p > s.p {
            s.rho * (pr + g.g6) / (pr * g.g6 + 1.0)
        } else {
            s.rho * pr.powf(1.0 / gamma)
        }
    };
    RiemannStar {
        p,
        u,
        rho_l: star_density(&left),
        rho_r: star_density(&right),
        iterations,
    }
}

/// Exact solution of one Riemann problem, with the star state and all wave
/// speeds pre-computed, so it can be sampled cheaply many times.
///
/// Wave speeds (Toro §4.4–4.5): a left shock moves at
/// `S_L = u_L - c_L sqrt((g+1)/(2g) p*/p_L + (g-1)/(2g))`; a left rarefaction
/// has head `u_L - c_L` and tail `u* - c_L (p*/p_L)^((g-1)/(2g))`; the right
/// wave is the mirror image; the contact moves at `u*`.  For a shock,
/// `*_head == *_tail ==` shock speed.
#[derive(Clone, Copy, Debug)]
pub struct ExactRiemann {
    pub left: RiemannState,
    pub right: RiemannState,
    pub gamma: f64,
    pub star: RiemannStar,
    pub left_wave: WaveKind,
    pub right_wave: WaveKind,
    /// Left wave: leading edge (head) and trailing edge (tail) speeds.
    pub left_head: f64,
    pub left_tail: f64,
    /// Right wave: trailing edge (tail, next to the contact) and head speeds.
    pub right_tail: f64,
    pub right_head: f64,
    cl: f64,
    cr: f64,
    g: GammaConsts,
}

/// 8-point Gauss–Legendre rule on [-1, 1] (nodes, weights).
const GL8: [(f64, f64); 8] = [
    (-0.960_289_856_497_536_2, 0.101_228_536_290_376_26),
    (-0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (-0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (-0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (0.960_289_856_497_536_2, 0.101_228_536_290_376_26),
];

impl ExactRiemann {
    /// Solve the Riemann problem (see [`riemann_star`] for panics).
    pub fn new(left: RiemannState, right: RiemannState, gamma: f64) -> Self {
        let star = riemann_star(left, right, gamma);
        let g = GammaConsts::new(gamma);
        let cl = left.sound_speed(gamma);
        let cr = right.sound_speed(gamma);
        let (left_wave, left_head, left_tail) = if star.p > left.p {
            let s = left.u - cl * (g.g2 * star.p / left.p + g.g1).sqrt();
            (WaveKind::Shock, s, s)
        } else {
            let cml = cl * (star.p / left.p).powf(g.g1);
            (WaveKind::Rarefaction, left.u - cl, star.u - cml)
        };
        let (right_wave, right_tail, right_head) = if star.p > right.p {
            let s = right.u + cr * (g.g2 * star.p / right.p + g.g1).sqrt();
            (WaveKind::Shock, s, s)
        } else {
            let cmr = cr * (star.p / right.p).powf(g.g1);
            (WaveKind::Rarefaction, star.u + cmr, right.u + cr)
        };
        Self {
            left,
            right,
            gamma,
            star,
            left_wave,
            right_wave,
            left_head,
            left_tail,
            right_tail,
            right_head,
            cl,
            cr,
            g,
        }
    }

    /// Solution at similarity coordinate `xi = (x - x0)/t` (Toro §4.5,
    /// subroutine SAMPLE).  Inside a rarefaction fan (Toro eqs. 4.56, 4.63):
    /// left fan `c = 2/(g+1) (c_L + (g-1)/2 (u_L - xi))`,
    /// `u = 2/(g+1) (c_L + (g-1)/2 u_L + xi)`, `rho = rho_L (c/c_L)^(2/(g-1))`,
    /// `p = p_L (c/c_L)^(2g/(g-1))`; right fan analogous.
    /// `xi = +-inf` return the right/left initial state.
    pub fn sample(&self, xi: f64) -> RiemannState {
        let g = &self.g;
        let st = &self.star;
        if xi <= st.u {
            // left of the contact
            if xi <= self.left_head {
                self.left
            } else if xi >= self.left_tail {
                RiemannState {
                    rho: st.rho_l,
                    u: st.u,
                    p: st.p,
                }
            } else {
                // inside the left rarefaction fan
                let l = &self.left;
                let c = g.g5 * (self.cl + g.g7 * (l.u - xi));
                let u = g.g5 * (self.cl + g.g7 * l.u + xi);
                let cr = c / self.cl;
                RiemannState {
                    rho: l.rho * cr.powf(g.g4),
                    u,
                    p: l.p * cr.powf(g.g3),
                }
            }
        } else if xi >= self.right_head {
            self.right
        } else if xi <= self.right_tail {
            RiemannState {
                rho: st.rho_r,
                u: st.u,
                p: st.p,
            }
        } else {
            // inside the right rarefaction fan
            let r = &self.right;
            let c = g.g5 * (self.cr - g.g7 * (r.u - xi));
            let u = g.g5 * (-self.cr + g.g7 * r.u + xi);
            let cr = c / self.cr;
            RiemannState {
                rho: r.rho * cr.powf(g.g4),
                u,
                p: r.p * cr.powf(g.g3),
            }
        }
    }

    /// Solution at position `x` and time `t >= 0` for the discontinuity
    /// initially at `x0`.  At `t == 0` the initial data are returned
    /// (and the `t -> 0+` interface state `sample(0)` at `x == x0`).
    pub fn state_at(&self, x0: f64, t: f64, x: f64) -> RiemannState {
        assert!(t >= 0.0, "exact Riemann solver: need t >= 0, got {t}");
        if t > 0.0 {
            self.sample((x - x0) / t)
        } else if x < x0 {
            self.left
        } else if x > x0 {
            self.right
        } else {
            self.sample(0.0)
        }
    }

    /// Midpoint sub-sampled cell average over `[xa, xb]` with `nsub >= 1`
    /// equally spaced sub-points.  The *conserved* variables
    /// `[rho, rho u, E]` are averaged; see [`riemann_cell_average`].
    pub fn cell_average_conserved(&self, x0: f64, t: f64, xa: f64, xb: f64, nsub: usize) -> [f64; 3] {
        let n = nsub.max(1);
        let h = (xb - xa) / n as f64;
        let mut q = [0.0; 3];
        for i in 0..n {
            let x = xa + (i as f64 + 0.5) * h;
            let c = self.state_at(x0, t, x).conserved(self.gamma);
            for k in 0..3 {
                q[k] += c[k];
            }
        }
        q.map(|v| v / n as f64)
    }

    /// Midpoint sub-sampled cell average, returned as the primitive state of
    /// the averaged conserved variables (see [`riemann_cell_average`]).
    pub fn cell_average(&self, x0: f64, t: f64, xa: f64, xb: f64, nsub: usize) -> RiemannState {
        RiemannState::from_conserved(self.cell_average_conserved(x0, t, xa, xb, nsub), self.gamma)
    }

    /// Integral over `xi` in `[a, b]` (inside one rarefaction fan) of the
    /// conserved variables.
    ///
    /// In a fan `u = J -+ n c` (left/right fan, `n = 2/(g-1)`,
    /// `J = u_K +- n c_K` the Riemann invariant), `c` is linear in `xi` with
    /// `dc/dxi = -+ (g-1)/(g+1)`, and `rho = rho_K (c/c_K)^n`,
    /// `E = rho c^2/(g(g-1)) + rho u^2/2`, so every integrand is a sum of
    /// powers `c^(n+j)`, `j = 0, 1, 2`, integrated in closed form.  For narrow
    /// intervals (relative variation of `c` below 10 %), where the closed form
    /// would suffer cancellation, 4 panels of 8-point Gauss–Legendre are used
    /// instead (accurate to rounding there).
    fn fan_integral(&self, left_fan: bool, a: f64, b: f64) -> [f64; 3] {
        let gm = self.gamma;
        let g = &self.g;
        let (sk, ck) = if left_fan {
            (&self.left, self.cl)
        } else {
            (&self.right, self.cr)
        };
        let c_of = |xi: f64| {
            if left_fan {
                g.g5 * (ck + g.g7 * (sk.u - xi))
            } else {
                g.g5 * (ck - g.g7 * (sk.u - xi))
            }
        };
        let (ca, cb) = (c_of(a), c_of(b));
        let (cmin, cmax) = (ca.min(cb), ca.max(cb));
        if cmax - cmin < 0.1 * cmin {
            let npan = 4;
            let h = (b - a) / npan as f64;
            let mut q = [0.0; 3];
            for ip in 0..npan {
                let mid = a + (ip as f64 + 0.5) * h;
                for &(node, w) in GL8.iter() {
                    let c = self.sample(mid + 0.5 * h * node).conserved(gm);
                    for k in 0..3 {
                        q[k] += 0.5 * h * w * c[k];
                    }
                }
            }
            return q;
        }
        let n = g.g4;
        let sigma = if left_fan { -1.0 } else { 1.0 };
        let jinv = sk.u - sigma * n * ck;
        let beta = g.g5 * g.g7; // |dc/dxi|
                                // antiderivative in c of [rho, rho u, E]; K c^(n+j) = rho_K c_K^j (c/c_K)^(n+j)
        let anti = |c: f64| {
            let qr = c / ck;
            let p1 = sk.rho * ck * qr.powf(n + 1.0) / (n + 1.0);
            let p2 = sk.rho * ck * ck * qr.powf(n + 2.0) / (n + 2.0);
            let p3 = sk.rho * ck * ck * ck * qr.powf(n + 3.0) / (n + 3.0);
            [
                p1,
                jinv * p1 + sigma * n * p2,
                p3 / (gm * (gm - 1.0)) + 0.5 * (jinv * jinv * p1 + 2.0 * sigma * jinv * n * p2 + n * n * p3),
            ]
        };
        let (ha, hb) = (anti(ca), anti(cb));
        // d xi / d c = -sigma... : left fan dxi/dc = -1/beta, right fan +1/beta
        let dxi_dc = sigma / beta;
        [0, 1, 2].map(|k| dxi_dc * (hb[k] - ha[k]))
    }

    /// Exact integral over `xi` in `[sa, sb]` (`sa <= sb`) of the conserved
    /// variables of the self-similar solution: constant regions and
    /// rarefaction fans are integrated in closed form (see `fan_integral`).
    pub fn xi_integral_conserved(&self, sa: f64, sb: f64) -> [f64; 3] {
        let gm = self.gamma;
        let st = &self.star;
        let sl = RiemannState {
            rho: st.rho_l,
            u: st.u,
            p: st.p,
        };
        let sr = RiemannState {
            rho: st.rho_r,
            u: st.u,
            p: st.p,
        };
        // (start, end, Some(constant state) or None for a fan)
        let regions: [(f64, f64, Option<RiemannState>); 6] = [
            (f64::NEG_INFINITY, self.left_head, Some(self.left)),
            (self.left_head, self.left_tail, None),
            (self.left_tail, st.u, Some(sl)),
            (st.u, self.right_tail, Some(sr)),
            (self.right_tail, self.right_head, None),
            (self.right_head, f64::INFINITY, Some(self.right)),
        ];
        let mut q = [0.0; 3];
        for (s0, s1, state) in regions {
            let a = sa.max(s0);
            let b = sb.min(s1);
            if b <= a {
                continue;
            }
            match state {
                Some(s) => {
                    let c = s.conserved(gm);
                    for k in 0..3 {
                        q[k] += c[k] * (b - a);
                    }
                }
                None => {
                    let left_fan = s1 <= st.u;
                    let f = self.fan_integral(left_fan, a, b);
                    for k in 0..3 {
                        q[k] += f[k];
                    }
                }
            }
        }
        q
    }

    /// Exact integral of `[rho, rho u, E]` over `[xa, xb]` at time `t`.
    pub fn cell_integral_exact(&self, x0: f64, t: f64, xa: f64, xb: f64) -> [f64; 3] {
        assert!(t >= 0.0, "exact Riemann solver: need t >= 0, got {t}");
        let (xa, xb, sign) = if xb >= xa { (xa, xb, 1.0) } else { (xb, xa, -1.0) };
        if t > 0.0 {
            let q = self.xi_integral_conserved((xa - x0) / t, (xb - x0) / t);
            q.map(|v| sign * v * t)
        } else {
            let ll = (xb.min(x0) - xa).max(0.0);
            let lr = (xb - xa.max(x0)).max(0.0);
            let cl = self.left.conserved(self.gamma);
            let cr = self.right.conserved(self.gamma);
            [0, 1, 2].map(|k| sign * (cl[k] * ll + cr[k] * lr))
        }
    }

    /// Exact cell average of the conserved variables over `[xa, xb]`.
    pub fn cell_average_exact_conserved(&self, x0: f64, t: f64, xa: f64, xb: f64) -> [f64; 3] {
        if xb == xa {
            return self.state_at(x0, t, xa).conserved(self.gamma);
        }
        self.cell_integral_exact(x0, t, xa, xb).map(|v| v / (xb - xa))
    }

    /// Exact cell average, as the primitive state of the averaged conserved
    /// variables.
    pub fn cell_average_exact(&self, x0: f64, t: f64, xa: f64, xb: f64) -> RiemannState {
        RiemannState::from_conserved(self.cell_average_exact_conserved(x0, t, xa, xb), self.gamma)
    }
}

/// Exact solution of the Riemann problem at similarity coordinate
/// `xi = (x - x0)/t`.  Solves the star problem on every call; use
/// [`ExactRiemann`] to sample many points of the same problem.
pub fn riemann_sample(left: RiemannState, right: RiemannState, gamma: f64, xi: f64) -> RiemannState {
    ExactRiemann::new(left, right, gamma).sample(xi)
}

/// Cell average of the exact Riemann solution over `[xa, xb]` at time `t`
/// (discontinuity initially at `x0`) using `nsub`-point midpoint sub-sampling.
///
/// **What is averaged:** the conserved variables `rho`, `rho u` and
/// `E = p/(gamma-1) + rho u^2/2` are averaged over the `nsub` midpoints, and
/// the result is returned as the corresponding primitive state:
/// `rho = <rho>`, `u = <rho u>/<rho>`, `p = (gamma-1)(<E> - <rho u>^2/(2<rho>))`.
/// This is what a finite-volume code's cell value approximates.  The
/// density is exactly the average of the sampled densities.  The error of the
/// midpoint rule is `O(1/nsub)` in cells containing a discontinuity; see
/// [`riemann_cell_average_exact`] for a quadrature-error-free alternative.
#[allow(clippy::too_many_arguments)]
pub fn riemann_cell_average(
    left: RiemannState,
    right: RiemannState,
    gamma: f64,
    x0: f64,
    t: f64,
    xa: f64,
    xb: f64,
    nsub: usize,
) -> RiemannState {
    ExactRiemann::new(left, right, gamma).cell_average(x0, t, xa, xb, nsub)
}

/// Exact cell average of the conserved variables over `[xa, xb]` at time `t`
/// (same conventions as [`riemann_cell_average`]), integrating the
/// piecewise-constant regions and the rarefaction fans in closed form
/// (to rounding).
pub fn riemann_cell_average_exact(
    left: RiemannState,
    right: RiemannState,
    gamma: f64,
    x0: f64,
    t: f64,
    xa: f64,
    xb: f64,
) -> RiemannState {
    ExactRiemann::new(left, right, gamma).cell_average_exact(x0, t, xa, xb)
}

// ===========================================================================
// Part 2: inviscid Burgers equation with sine initial data, pressureless dust
// ===========================================================================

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
fn fubini_coefficients(a: f64, t: f64, nmax: usize, m: usize) -> Vec<f64> {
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

// ===========================================================================
// Self check
// ===========================================================================

fn check_close(what: &str, got: f64, want: f64, tol: f64) {
    assert!(
        (got - want).abs() <= tol,
        "exact::self_check: {what}: got {got}, expected {want} (tol {tol})"
    );
}

/// Toro (2009) Table 4.3: the five standard tests, gamma = 1.4:
/// `(left, right, p*, u*, rho*_L, rho*_R)`, values quoted to 5-6 digits.
pub const TORO_TESTS: [(RiemannState, RiemannState, f64, f64, f64, f64); 5] = [
    // Test 1: Sod
    (
        RiemannState::new(1.0, 0.0, 1.0),
        RiemannState::new(0.125, 0.0, 0.1),
        0.30313,
        0.92745,
        0.42632,
        0.26557,
    ),
    // Test 2: "123" problem (Einfeldt 1-2-0-3), two strong rarefactions
    (
        RiemannState::new(1.0, -2.0, 0.4),
        RiemannState::new(1.0, 2.0, 0.4),
        0.00189,
        0.0,
        0.02185,
        0.02185,
    ),
    // Test 3: left half of the Woodward–Colella blast wave
    (
        RiemannState::new(1.0, 0.0, 1000.0),
        RiemannState::new(1.0, 0.0, 0.01),
        460.894,
        19.5975,
        0.57506,
        5.99924,
    ),
    // Test 4: collision of two shocks
    (
        RiemannState::new(5.99924, 19.5975, 460.894),
        RiemannState::new(5.99242, -6.19633, 46.0950),
        1691.64,
        8.68975,
        14.2823,
        31.0426,
    ),
    // Test 5: stationary contact (moving frame of test 3)
    (
        RiemannState::new(1.0, -19.59745, 1000.0),
        RiemannState::new(1.0, -19.59745, 0.01),
        460.894,
        0.0,
        0.57506,
        5.99924,
    ),
];

/// Run the key assertions on both exact solutions (takes a few ms in an
/// optimised build).  Panics with a descriptive message on failure.
///
/// Riemann: star states of Toro's five tests (Table 4.3, to the quoted
/// digits); Sod wave speeds and sampled states; exact conservation of the
/// sampled solution (`int U dx` over a box containing all waves equals the
/// initial integral minus `t [F(U_R) - F(U_L)]`, to ~1e-12 relative).
/// Burgers: characteristic residual before the shock, agreement with the
/// Fubini–Bessel series at `t = t_s/2`, oddness about `x = 1/2`, `|u| <= |A|`,
/// the large-time sawtooth, `u = dw/dx`, and dust mass conservation at
/// `t = 0.9 t_s`.
pub fn self_check() {
    // ---------------- Riemann: Toro Table 4.3 ----------------
    let gamma = 1.4;
    for (i, &(l, r, ps, us, rl, rr)) in TORO_TESTS.iter().enumerate() {
        let st = riemann_star(l, r, gamma);
        let rel = |v: f64| 6e-5 * v.abs().max(1e-2);
        check_close(&format!("Toro test {} p*", i + 1), st.p, ps, rel(ps).max(6e-6));
        check_close(&format!("Toro test {} u*", i + 1), st.u, us, rel(us).max(6e-5));
        check_close(&format!("Toro test {} rho*L", i + 1), st.rho_l, rl, rel(rl).max(6e-6));
        check_close(&format!("Toro test {} rho*R", i + 1), st.rho_r, rr, rel(rr).max(6e-6));
        // exact conservation of the sampled solution over a box holding all waves
        let sol = ExactRiemann::new(l, r, gamma);
        let t = 0.1;
        let big = 2.0 * (sol.left_head.abs().max(sol.right_head.abs())) * t + 1.0;
        let q = sol.cell_integral_exact(0.0, t, -big, big);
        let ql = l.conserved(gamma);
        let qr = r.conserved(gamma);
        let fl = l.flux(gamma);
        let fr = r.flux(gamma);
        for k in 0..3 {
            let want = big * (ql[k] + qr[k]) - t * (fr[k] - fl[k]);
            let scale = big * (ql[k].abs() + qr[k].abs()) + t * (fr[k].abs() + fl[k].abs());
            check_close(
                &format!("Toro test {} conservation of component {k}", i + 1),
                q[k],
                want,
                1e-12 * scale,
            );
        }
    }
    // Sod: wave speeds and sampled regions
    let sod = ExactRiemann::new(
        RiemannState::new(1.0, 0.0, 1.0),
        RiemannState::new(0.125, 0.0, 0.1),
        gamma,
    );
    assert_eq!(sod.left_wave, WaveKind::Rarefaction);
    assert_eq!(sod.right_wave, WaveKind::Shock);
    check_close("Sod rarefaction head", sod.left_head, -(1.4f64).sqrt(), 1e-14);
    check_close("Sod rarefaction tail", sod.left_tail, -0.07027, 1e-5);
    check_close("Sod shock speed", sod.right_head, 1.75216, 1e-5);
    let s = sod.sample(-2.0);
    assert!(s == sod.left, "Sod sample left");
    let s = sod.sample(2.0);
    assert!(s == sod.right, "Sod sample right");
    let s = sod.sample(0.5);
    check_close("Sod star-L density", s.rho, sod.star.rho_l, 0.0);
    let s = sod.sample(1.5);
    check_close("Sod star-R density", s.rho, sod.star.rho_r, 0.0);
    let s = sod.sample(-0.6); // inside the fan: u - c = xi, Riemann invariant, isentropy
    let c = s.sound_speed(gamma);
    check_close("Sod fan u - c = xi", s.u - c, -0.6, 1e-14);
    check_close("Sod fan invariant", s.u + 5.0 * c, 5.0 * (1.4f64).sqrt(), 1e-13);
    check_close("Sod fan isentropy", s.p / s.rho.powf(gamma), 1.0, 1e-13);

    // ---------------- Burgers ----------------
    let a = 1.0;
    let ts = burgers_sine_shock_time(a);
    let k2 = 2.0 * PI;
    let u0 = |x: f64| a * (k2 * x).sin();
    let n = 257;
    // small t: u ~ u0(x - t u0(x)) with O((2 pi A t)^2 A) error
    let t = 0.01 * ts;
    for i in 0..n {
        let x = i as f64 / (n - 1) as f64;
        let u = burgers_sine_velocity(a, x, t);
        check_close("Burgers small-t", u, u0(x - t * u0(x)), 2.0 * 1e-4 * a);
    }
    // pre-shock: characteristic residual and u = (x - xi)/t = u0(xi)
    for &frac in &[0.3, 0.9, 0.999] {
        let t = frac * ts;
        for i in 0..n {
            let x = -0.3 + 1.6 * i as f64 / (n - 1) as f64;
            let p = burgers_sine_point(a, x, t);
            check_close("Burgers characteristic residual", p.xi + t * u0(p.xi), x, 1e-13);
            check_close("Burgers u = u0(xi)", p.u, u0(p.xi), 1e-13);
        }
    }
    // Fubini–Bessel series at t = t_s/2
    let t = 0.5 * ts;
    let b = fubini_coefficients(a, t, 90, 512);
    for i in 0..33 {
        let x = i as f64 / 32.0 + 0.01;
        let series: f64 = b
            .iter()
            .enumerate()
            .map(|(j, bn)| bn * (k2 * (j + 1) as f64 * x).sin())
            .sum();
        check_close(
            "Burgers vs Fubini series",
            burgers_sine_velocity(a, x, t),
            series,
            1e-12,
        );
    }
    // post-shock: oddness about 1/2, bound |u| <= |A|, shock at 1/2, u = w_x
    for &frac in &[1.5, 3.0, 10.0] {
        let t = frac * ts;
        for i in 1..256 {
            let d = i as f64 / 512.0; // dyadic: 0.5 +- d exact, so oddness is exact
            let up = burgers_sine_velocity(a, 0.5 + d, t);
            let um = burgers_sine_velocity(a, 0.5 - d, t);
            assert!(
                up == -um,
                "exact::self_check: Burgers oddness at d = {d}, t = {t}: {up} vs {um}"
            );
            assert!(up.abs() <= a.abs(), "exact::self_check: Burgers |u| > A");
            // periodicity
            check_close(
                "Burgers periodicity",
                burgers_sine_velocity(a, 0.5 + d + 2.0, t),
                up,
                1e-13,
            );
        }
        assert!(burgers_sine_velocity(a, 0.5, t) == 0.0);
        assert!(burgers_sine_velocity(a, 0.5 - 1e-9, t) > 0.0 && burgers_sine_velocity(a, 0.5 + 1e-9, t) < 0.0);
        let h = 1e-5;
        for &x in &[0.1, 0.3, 0.45, 0.7] {
            let dw = (burgers_sine_potential(a, x + h, t) - burgers_sine_potential(a, x - h, t)) / (2.0 * h);
            check_close("Burgers u = dw/dx", dw, burgers_sine_velocity(a, x, t), 1e-7);
        }
    }
    // large time: sawtooth u ~ (x - round(x))/t between the shocks at 1/2 (mod 1)
    // (for A > 0; for A < 0 it is (x - 1/2)/t with shocks at 0 (mod 1)).
    // The deviation is t|u - x'/t| = |xi*| ~ |x'|/(1 + t/t_s): <= 0.04 (8% of
    // the sawtooth amplitude 0.5/t) at t = 10 t_s for |x'| < 0.4.
    for &(frac, tol) in &[(10.0, 0.04), (100.0, 0.0045)] {
        let t = frac * ts;
        for i in 0..=80 {
            let xp = -0.4 + 0.8 * i as f64 / 80.0;
            let u = burgers_sine_velocity(a, xp + 3.0, t);
            assert!(
                (t * u - xp).abs() <= tol,
                "exact::self_check: sawtooth A>0 at x' = {xp}, t = {t}: t u = {}",
                t * u
            );
            let u = burgers_sine_velocity(-a, 0.5 + xp, t);
            assert!(
                (t * u - xp).abs() <= tol,
                "exact::self_check: sawtooth A<0 at x - 1/2 = {xp}, t = {t}: t u = {}",
                t * u
            );
        }
    }
    // dust: mass conservation at t = 0.9 t_s (trapezoid rule, periodic, spectral)
    let rho0 = 1.7;
    let t = 0.9 * ts;
    let m = 20000;
    let mass: f64 = (0..m)
        .map(|i| dust_sine_density(rho0, a, i as f64 / m as f64, t))
        .sum::<f64>()
        / m as f64;
    check_close("dust mass conservation", mass, rho0, 1e-10);
    check_close(
        "dust peak density",
        dust_sine_density(rho0, a, 0.5, t),
        rho0 / (1.0 - 0.9),
        1e-12,
    );
    let cav = dust_sine_cell_average(rho0, a, t, 0.0, 1.0);
    check_close("dust cell average over the period", cav, rho0, 1e-14);
}

// ===========================================================================
// Part 3: the Sedov–Taylor point explosion
// ===========================================================================

/// The self-similar Sedov–Taylor blast wave (Sedov 1959; Taylor 1950) of energy `E` in a
/// uniform gas of density `rho0` and zero pressure, in planar (`j = 1`, E per unit area, both
/// sides), cylindrical (`j = 2`, E per unit length) or spherical (`j = 3`) symmetry.
///
/// With `lambda = r / R(t)`, `R = xi0 (E / rho0)^(1/(j+2)) t^(2/(j+2))`, `delta = 2/(j+2)`
/// and `Rdot = delta R / t`, the solution is `rho = rho0 G(lambda)`, `v = Rdot V(lambda)`,
/// `p = rho0 Rdot^2 P(lambda)`. Continuity, momentum and entropy conservation give the
/// ordinary differential equations (a = (delta - 1)/delta, D = V - lambda, c^2 = gamma P/G)
///
/// ```text
/// V' (D^2 - c^2) = (P/G) (2a + gamma (j-1) V/lambda) - a V D
/// G'/G = -(V' + (j-1) V/lambda) / D
/// P'/P = -2a/D + gamma G'/G
/// ```
///
/// integrated here from the strong-shock state at lambda = 1 (G = (g+1)/(g-1),
/// V = P = 2/(g+1)) inward by fourth-order Runge–Kutta in ln(lambda) (steps of 8e-4) until G falls below 1e-9
/// of its post-shock value (then the centre's limits take over), together with the energy integral
/// `I = int_0^1 (G V^2/2 + P/(g-1)) lambda^(j-1) dlambda`, which fixes
/// `xi0 = (sigma_j delta^2 I)^(-1/(j+2))` (sigma = 2, 2 pi, 4 pi). The profiles between the
/// stored points are interpolated in ln(lambda): G and P geometrically, V linearly. [`sedov_self_check`] verifies the
/// result: xi0 = 1.1517 (gamma = 5/3) and 1.0328 (gamma = 1.4) in 3D (Kamm & Timmes 2007,
/// alpha = 0.4936 and 0.8510), Sedov's algebraic energy integral
/// `(G V^2/2 + P/(g-1)) (V - lambda) + P V = 0` at every point, the energy of the sampled
/// profiles equal to E (to 1e-5), and the centre's limit V -> lambda/gamma.
#[derive(Clone, Debug)]
pub struct SedovTaylor {
    /// Adiabatic index.
    pub gamma: f64,
    /// Geometry: 1 planar, 2 cylindrical, 3 spherical.
    pub j: u32,
    /// R = xi0 (E/rho0)^(1/(j+2)) t^(2/(j+2)).
    pub xi0: f64,
    /// Energy integral I (see above).
    pub energy_integral: f64,
    /// ln(lambda) of the stored points, from 0 (the shock) down.
    ln_lam: Vec<f64>,
    /// (G, V, P) at the stored points.
    gvp: Vec<[f64; 3]>,
}

impl SedovTaylor {
    /// Integrates the profiles for `gamma` (> 1) and geometry `j` (1, 2 or 3).
    pub fn new(gamma: f64, j: u32) -> Self {
        assert!(gamma > 1.0 && (1..=3).contains(&j), "Sedov: need gamma > 1, j in 1..=3");
        let jf = j as f64;
        let delta = 2.0 / (jf + 2.0);
        let a = (delta - 1.0) / delta;
        // d/ds of (G, V, P, I) with s = ln(lambda), I integrated from lambda = 1 inward.
        let rhs = |s: f64, y: [f64; 4]| -> [f64; 4] {
            let lam = s.exp();
            let [g, v, p, _] = y;
            let d = v - lam;
            let c2 = gamma * p / g;
            let dv = ((p / g) * (2.0 * a + gamma * (jf - 1.0) * v / lam) - a * v * d) / (d * d - c2);
            let dlng = -(dv + (jf - 1.0) * v / lam) / d;
            let dlnp = -2.0 * a / d + gamma * dlng;
            let e = 0.5 * g * v * v + p / (gamma - 1.0);
            [g * dlng * lam, dv * lam, p * dlnp * lam, -e * lam.powi(j as i32)]
        };
        let steps = 20000;
        let s_end = (1e-7f64).ln();
        let h = s_end / steps as f64;
        let mut y = [
            (gamma + 1.0) / (gamma - 1.0),
            2.0 / (gamma + 1.0),
            2.0 / (gamma + 1.0),
            0.0,
        ];
        let mut ln_lam = Vec::with_capacity(steps + 1);
        let mut gvp = Vec::with_capacity(steps + 1);
        ln_lam.push(0.0);
        gvp.push([y[0], y[1], y[2]]);
        let add = |y: [f64; 4], k: [f64; 4], f: f64| -> [f64; 4] { std::array::from_fn(|q| y[q] + f * k[q]) };
        for n in 0..steps {
            let s = n as f64 * h;
            let k1 = rhs(s, y);
            let k2 = rhs(s + 0.5 * h, add(y, k1, 0.5 * h));
            let k3 = rhs(s + 0.5 * h, add(y, k2, 0.5 * h));
            let k4 = rhs(s + h, add(y, k3, h));
            y = std::array::from_fn(|q| y[q] + h / 6.0 * (k1[q] + 2.0 * k2[q] + 2.0 * k3[q] + k4[q]));
            ln_lam.push(s + h);
            gvp.push([y[0], y[1], y[2]]);
            // Toward the centre the equations have a growing mode (V/lambda leaves 1/gamma
            // and G turns negative below lambda ~ 1e-5 for j = 2, gamma = 1.4): stop where
            // the density is negligible and continue with the centre's limits.
            if y[0] < 1e-9 * gvp[0][0] {
                break;
            }
        }
        // I was integrated as -int (ds < 0); below the last point the thermal energy of the
        // (uniform-pressure) core adds P lambda^j / (j (g-1)), the kinetic energy ~ G lambda^(j+2).
        let lam_last = ln_lam.last().unwrap().exp();
        let energy_integral = y[3] + y[2] * lam_last.powi(j as i32) / (jf * (gamma - 1.0));
        let sigma = match j {
            1 => 2.0,
            2 => 2.0 * PI,
            _ => 4.0 * PI,
        };
        let xi0 = (sigma * delta * delta * energy_integral).powf(-1.0 / (jf + 2.0));
        SedovTaylor {
            gamma,
            j,
            xi0,
            energy_integral,
            ln_lam,
            gvp,
        }
    }

    /// Shock radius at time `t` for energy `e` and ambient density `rho0`.
    pub fn shock_radius(&self, e: f64, rho0: f64, t: f64) -> f64 {
        let jf = self.j as f64;
        self.xi0 * (e / rho0).powf(1.0 / (jf + 2.0)) * t.powf(2.0 / (jf + 2.0))
    }

    /// (G, V, P) at lambda in (0, 1]; below the last stored point, the centre's limits
    /// G ~ lambda^(j/(gamma-1)), V = lambda / gamma, P uniform.
    pub fn profile(&self, lam: f64) -> [f64; 3] {
        assert!(lam > 0.0 && lam <= 1.0, "Sedov profile: lambda = {lam} outside (0, 1]");
        let s = lam.ln();
        let h = self.ln_lam[1];
        let x = s / h;
        let n = self.ln_lam.len() - 1;
        if x >= n as f64 {
            let [g, _, p] = self.gvp[n];
            let ratio = (s - self.ln_lam[n]).exp();
            return [g * ratio.powf(self.j as f64 / (self.gamma - 1.0)), lam / self.gamma, p];
        }
        let i = (x.floor() as usize).min(n - 1);
        let f = x - i as f64;
        // G and P geometrically (exact for power laws, as toward the centre), V linearly.
        let (a, b) = (self.gvp[i], self.gvp[i + 1]);
        let geo = |x: f64, y: f64| x * (y / x).powf(f);
        [geo(a[0], b[0]), (1.0 - f) * a[1] + f * b[1], geo(a[2], b[2])]
    }

    /// (rho, v, p) at radius `r` and time `t` (> 0) for energy `e` in a cold gas of density
    /// `rho0`; outside the shock, (rho0, 0, 0).
    pub fn state(&self, e: f64, rho0: f64, t: f64, r: f64) -> [f64; 3] {
        let rs = self.shock_radius(e, rho0, t);
        if r >= rs {
            return [rho0, 0.0, 0.0];
        }
        let rdot = 2.0 / (self.j as f64 + 2.0) * rs / t;
        let [g, v, p] = self.profile((r / rs).max(1e-300));
        [rho0 * g, rdot * v, rho0 * rdot * rdot * p]
    }
}

/// Checks of the Sedov–Taylor solution (panics on failure); see [`SedovTaylor`].
pub fn sedov_self_check() {
    for (gamma, j, xi0) in [(5.0 / 3.0, 3, 1.1517), (1.4, 3, 1.0328)] {
        let s = SedovTaylor::new(gamma, j);
        check_close(&format!("Sedov xi0 gamma {gamma} j {j}"), s.xi0, xi0, 1.5e-4);
    }
    for j in 1..=3u32 {
        for gamma in [1.4, 5.0 / 3.0] {
            let s = SedovTaylor::new(gamma, j);
            let jf = j as f64;
            // The shock: strong-shock jump conditions of the shock speed.
            let (e, rho0, t) = (2.5, 1.3, 0.07);
            let rs = s.shock_radius(e, rho0, t);
            let us = 2.0 / (jf + 2.0) * rs / t;
            let [rho, v, p] = s.state(e, rho0, t, rs * (1.0 - 1e-12));
            check_close(
                "Sedov post-shock density",
                rho,
                rho0 * (gamma + 1.0) / (gamma - 1.0),
                1e-9,
            );
            check_close("Sedov post-shock velocity", v, 2.0 * us / (gamma + 1.0), 1e-9);
            check_close(
                "Sedov post-shock pressure",
                p,
                2.0 * rho0 * us * us / (gamma + 1.0),
                1e-9,
            );
            // Sedov's algebraic energy integral at every stored point, relative to the size
            // of its terms at the shock (each term vanishes toward the centre).
            let scale = 4.0 / ((gamma + 1.0) * (gamma + 1.0));
            let worst = s
                .ln_lam
                .iter()
                .zip(&s.gvp)
                .map(|(&sl, &[g, v, p])| {
                    let lam = sl.exp();
                    ((0.5 * g * v * v + p / (gamma - 1.0)) * (v - lam) + p * v).abs() / scale
                })
                .fold(0.0, f64::max);
            println!(
                "Sedov j {j} gamma {gamma}: xi0 {:.6}, energy-integral residual {worst:.2e}",
                s.xi0
            );
            assert!(
                worst <= 1e-6,
                "Sedov energy integral (j {j}, gamma {gamma}): residual {worst:e}"
            );
            // The energy of the sampled profiles (midpoint rule in r on 200000 shells).
            let nr = 200_000;
            let sigma = match j {
                1 => 2.0,
                2 => 2.0 * PI,
                _ => 4.0 * PI,
            };
            let dr = rs / nr as f64;
            let etot: f64 = (0..nr)
                .map(|i| {
                    let r = (i as f64 + 0.5) * dr;
                    let [rho, v, p] = s.state(e, rho0, t, r);
                    (0.5 * rho * v * v + p / (gamma - 1.0)) * sigma * r.powi(j as i32 - 1) * dr
                })
                .sum();
            check_close(&format!("Sedov energy j {j} gamma {gamma}"), etot, e, 1e-5 * e);
            // The centre: V -> lambda / gamma.
            let [_, v, _] = s.profile(1e-4);
            check_close("Sedov central velocity", v / 1e-4, 1.0 / gamma, 1e-3);
        }
    }
}

#[cfg(test)]
mod sedov_tests {
    #[test]
    fn sedov_taylor_solution_checks() {
        super::sedov_self_check();
        let s = super::SedovTaylor::new(5.0 / 3.0, 3);
        println!("xi0 = {:.6}, I = {:.6e}", s.xi0, s.energy_integral);
    }
}
