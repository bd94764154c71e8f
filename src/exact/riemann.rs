//! The exact Riemann solver of the 1-D Euler equations of an ideal gas (Toro 2009, ch. 4):
//! star states, sampling, cell averages.

use super::*;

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
