//! The Sedov–Taylor point explosion: the self-similar solution by integration of Sedov's
//! ordinary differential equations, and its self check.

use super::*;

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
