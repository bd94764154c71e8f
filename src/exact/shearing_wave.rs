//! The linear shearing wave of an isothermal gas in the shearing box (Johnson & Gammie 2005,
//! ApJ 626, 978): a perturbation exp(i(k_x(t) x + k_y y + k_z z)) of the uniform state at
//! rest in the shear flow, whose radial wavenumber the shear turns, k_x(t) = k_x0 + qΩ k_y t.
//! In velocities relative to the shear flow its amplitudes obey
//!
//!   dδ/dt = −i k·u,   du_x/dt = 2Ω u_y − i k_x c² δ,
//!   du_y/dt = −(2−q)Ω u_x − i k_y c² δ,   du_z/dt = −i k_z c² δ
//!
//! (δ = δρ/ρ). A vortical wave (δ = 0, k·u = 0) leading at the start swings to trailing,
//! grows transiently and sheds sound waves at the swing: the solution has no closed form,
//! so it is integrated here by the classical fourth-order Runge-Kutta method with steps far
//! below its time scales, converged to round-off for the tests' purposes.

/// A complex number (re, im).
pub type Cx = [f64; 2];

/// The shearing box and the wave's wavenumbers at t = 0.
#[derive(Debug, Clone, Copy)]
pub struct ShearingWave {
    pub omega: f64,
    pub q: f64,
    /// Isothermal sound speed.
    pub cs: f64,
    /// (k_x0, k_y, k_z).
    pub k0: [f64; 3],
}

impl ShearingWave {
    /// The wavevector at time `t`.
    pub fn k(&self, t: f64) -> [f64; 3] {
        [
            self.k0[0] + self.q * self.omega * self.k0[1] * t,
            self.k0[1],
            self.k0[2],
        ]
    }

    fn rhs(&self, t: f64, s: &[Cx; 4]) -> [Cx; 4] {
        let k = self.k(t);
        let c2 = self.cs * self.cs;
        // −i a for a = (re, im): (im, −re).
        let mi = |a: f64, z: Cx| [a * z[1], -a * z[0]];
        let kdotu = [
            k[0] * s[1][0] + k[1] * s[2][0] + k[2] * s[3][0],
            k[0] * s[1][1] + k[1] * s[2][1] + k[2] * s[3][1],
        ];
        let (dx, dy, dz) = (mi(k[0] * c2, s[0]), mi(k[1] * c2, s[0]), mi(k[2] * c2, s[0]));
        let (o, e) = (self.omega, (2.0 - self.q) * self.omega);
        [
            mi(1.0, kdotu),
            [2.0 * o * s[2][0] + dx[0], 2.0 * o * s[2][1] + dx[1]],
            [-e * s[1][0] + dy[0], -e * s[1][1] + dy[1]],
            dz,
        ]
    }

    /// The amplitudes (δ, u_x, u_y, u_z) at each time of `times` (ascending, from 0) of the
    /// wave that starts at `s0`.
    pub fn evolve(&self, s0: [Cx; 4], times: &[f64]) -> Vec<[Cx; 4]> {
        let kmax = self.k(times.last().copied().unwrap_or(0.0));
        let rate = self.omega + self.cs * kmax.iter().map(|x| x * x).sum::<f64>().sqrt();
        let hmax = 5e-3 / rate;
        let (mut t, mut s) = (0.0, s0);
        let mut out = Vec::with_capacity(times.len());
        let axpy = |s: &[Cx; 4], a: f64, d: &[Cx; 4]| -> [Cx; 4] {
            std::array::from_fn(|v| [s[v][0] + a * d[v][0], s[v][1] + a * d[v][1]])
        };
        for &te in times {
            let steps = ((te - t) / hmax).ceil().max(0.0) as usize;
            let h = if steps > 0 { (te - t) / steps as f64 } else { 0.0 };
            for _ in 0..steps {
                let k1 = self.rhs(t, &s);
                let k2 = self.rhs(t + 0.5 * h, &axpy(&s, 0.5 * h, &k1));
                let k3 = self.rhs(t + 0.5 * h, &axpy(&s, 0.5 * h, &k2));
                let k4 = self.rhs(t + h, &axpy(&s, h, &k3));
                s = std::array::from_fn(|v| {
                    std::array::from_fn(|c| s[v][c] + h / 6.0 * (k1[v][c] + 2.0 * k2[v][c] + 2.0 * k3[v][c] + k4[v][c]))
                });
                t += h;
            }
            t = te;
            out.push(s);
        }
        out
    }

    /// The vortical wave of velocity amplitude `a` at t = 0: δ = 0, u ⟂ k in the x–y plane,
    /// u = a (k_y, −k_x0, 0)/|k_xy| (real: the fields go as cos of the phase).
    pub fn vortical(&self, a: f64) -> [Cx; 4] {
        let [kx, ky, _] = self.k0;
        let k = (kx * kx + ky * ky).sqrt();
        [[0.0, 0.0], [a * ky / k, 0.0], [-a * kx / k, 0.0], [0.0, 0.0]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn incompressible_limit_keeps_the_vorticity_and_grows_as_k0_squared_over_k_squared() {
        // For c_s k >> Ω the wave is incompressible: u_x(t) = u_x(0) k(0)²/k(t)² in 2D
        // (the conserved vorticity of the shearing sheet, Johnson & Gammie 2005), up to the
        // sound wave that the start with δ = 0 excites, of relative amplitude Ω/(c_s k),
        // and with δ of order Ω u/(c_s² k).
        let w = ShearingWave {
            omega: 1.0,
            q: 1.5,
            cs: 100.0,
            k0: [-4.0 * std::f64::consts::PI, 2.0 * std::f64::consts::PI, 0.0],
        };
        let times = [0.5, 1.0, 4.0 / 3.0, 2.0, 3.0];
        let s = w.evolve(w.vortical(1e-4), &times);
        let k2 = |t: f64| w.k(t)[0].powi(2) + w.k(t)[1].powi(2);
        let ux0 = w.vortical(1e-4)[1][0];
        let tol = 5.0 * w.omega / (w.cs * k2(0.0).sqrt());
        for (i, &t) in times.iter().enumerate() {
            let want = ux0 * k2(0.0) / k2(t);
            assert!(
                (s[i][1][0] - want).abs() < tol * want.abs(),
                "t = {t}: {} vs {want}",
                s[i][1][0]
            );
            assert!(
                s[i][0][0].hypot(s[i][0][1]) < 1e-3 * 1e-4,
                "density stays incompressible"
            );
        }
    }

    #[test]
    fn without_shear_a_sound_wave_oscillates_at_c_k() {
        // q = 0, Ω → 0: a sound wave along x, δ(t) = δ0 cos(c k t).
        let w = ShearingWave {
            omega: 1e-12,
            q: 0.0,
            cs: 1.0,
            k0: [3.0, 0.0, 0.0],
        };
        let s = w.evolve([[1e-3, 0.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]], &[0.7, 2.0]);
        for (i, t) in [0.7f64, 2.0].into_iter().enumerate() {
            assert!((s[i][0][0] - 1e-3 * (3.0 * t).cos()).abs() < 1e-13, "{:?}", s[i][0]);
        }
    }
}
