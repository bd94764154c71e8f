//! The shearing box: a local patch of a disk in the frame that rotates at Ω at a reference
//! radius (Hill's approximation; x radial, y azimuthal, z vertical). This folder owns the
//! frame's forces on gas and particles, in the form that Youdin & Johansen (2007, ApJ 662,
//! 613) and Bai & Stone (2010, ApJS 190, 297) use, written for velocities relative to the
//! Keplerian shear flow −qΩx ŷ (which is what is evolved and written):
//!
//!   du_x/dt = 2Ω u_y + 2ηv_KΩ − ∂_xP/ρ,   du_y/dt = −(2−q)Ω u_x,   du_z/dt = −Ω² z − ∂_zP/ρ
//!
//! for the gas (the global radial pressure gradient as the constant force 2ηv_KΩ, so that
//! gas alone orbits at −ηv_K), the same without the pressure terms for particles and dust
//! fluids, with the drag between them. The Coriolis and tidal terms make the linear map
//! A = [[0, 2Ω], [−(2−q)Ω, 0]] of (x, y), whose exponential is the epicycle at
//! κ = Ω √(2(2−q)).
//!
//! `mod.rs` has the frame and the exact propagators of linear relaxation in it; `orbital.rs`
//! the advection by the shear flow and the flux correction of shear-periodic faces;
//! `source.rs` the frame's forces on the fluids of a block; `kicks.rs` the particle kicks
//! with rotation and drag, alone and with back-reaction. Kernels: no MPI, no files.

pub mod hydrostatic;
pub mod kicks;
pub mod orbital;
pub mod source;

use crate::config::ShearingBoxCfg;

/// The rotating, shearing frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Angular velocity Ω.
    pub omega: f64,
    /// Shear parameter q.
    pub q: f64,
    /// η v_K (velocity).
    pub eta_vk: f64,
    /// Whether g_z = −Ω² z acts.
    pub vertical_gravity: bool,
}

impl Frame {
    /// The frame of `[shearing_box]`.
    pub fn from_config(c: &ShearingBoxCfg) -> Frame {
        Frame {
            omega: c.omega,
            q: c.q,
            eta_vk: c.eta_vk,
            vertical_gravity: c.vertical_gravity,
        }
    }

    /// The epicyclic frequency κ = Ω √(2(2−q)).
    pub fn kappa(&self) -> f64 {
        self.omega * (2.0 * (2.0 - self.q)).sqrt()
    }

    /// The radial force per unit mass on the gas from the global pressure gradient, 2ηv_KΩ.
    pub fn pressure_force(&self) -> f64 {
        2.0 * self.eta_vk * self.omega
    }

    /// The star's vertical gravity at height `z` (0 without `vertical_gravity`).
    #[inline]
    pub fn gravity_z(&self, z: f64) -> f64 {
        if self.vertical_gravity {
            -self.omega * self.omega * z
        } else {
            0.0
        }
    }

    /// A (x, y) vector `v`: (2Ω v_y, −(2−q)Ω v_x).
    #[inline]
    pub fn apply_a(&self, v: [f64; 2]) -> [f64; 2] {
        [2.0 * self.omega * v[1], -(2.0 - self.q) * self.omega * v[0]]
    }

    /// The exact solution of dX/dt = (A − λ) X + c over `h` for a vector X of (x, y),
    /// λ ≥ 0 and c constant: (X(h), ∫₀ʰ X dt). With X* = −(A − λ)⁻¹ c the fixed point,
    /// X(h) = X* + e^(−λh) R(h) (X0 − X*), R the epicycle; e^(−λh) R − I is formed without
    /// cancellation, so a short step loses no digits, and any λh (stiff drag) is stable.
    #[inline]
    pub fn relax2(&self, x0: [f64; 2], c: [f64; 2], lambda: f64, h: f64) -> ([f64; 2], [f64; 2]) {
        self.epicycle(h).relax(lambda).apply(x0, c)
    }

    /// The epicycle over `h`, for the propagators of [`Frame::relax2`] at any rate.
    #[inline]
    pub fn epicycle(&self, h: f64) -> Epicycle {
        let kap = self.kappa();
        let (sn, cs) = (kap * h).sin_cos();
        let half = (0.5 * kap * h).sin();
        Epicycle {
            om: self.omega,
            s: 2.0 - self.q,
            kap,
            sn,
            cs,
            half2: 2.0 * half * half,
            h,
        }
    }
}

/// The epicycle R(h) of a frame over a time `h` (its sine and cosine formed once): builds
/// the propagators [`Relax2`] of relaxation at a rate λ in it.
#[derive(Debug, Clone, Copy)]
pub struct Epicycle {
    om: f64,
    s: f64,
    kap: f64,
    sn: f64,
    cs: f64,
    /// 2 sin²(κh/2) = 1 − cos κh without cancellation.
    half2: f64,
    h: f64,
}

impl Epicycle {
    /// The propagator of dX/dt = (A − λ) X + c over the epicycle's time.
    #[inline]
    pub fn relax(&self, lambda: f64) -> Relax2 {
        self.relax_em1(lambda, (-lambda * self.h).exp_m1())
    }

    /// [`Epicycle::relax`] given `em1` = exp(−λh) − 1 (shared with a [`Relax1`] at the same
    /// rate: [`Relax1::new_em1`]).
    #[inline]
    pub fn relax_em1(&self, lambda: f64, em1: f64) -> Relax2 {
        let (om, s, kap, h) = (self.om, self.s, self.kap, self.h);
        let det = lambda * lambda + kap * kap;
        // (A − λ)⁻¹.
        let minv = [[-lambda / det, -2.0 * om / det], [s * om / det, -lambda / det]];
        let e = 1.0 + em1;
        let diag = em1 * self.cs - self.half2;
        let em = [
            [diag, e * 2.0 * om / kap * self.sn],
            [-e * s * om / kap * self.sn, diag],
        ];
        Relax2 { minv, em, h }
    }
}

/// The exact propagator of dX/dt = (A − λ) X + c over a time h for any constant c
/// ([`Frame::relax2`]): (A − λ)⁻¹ and e^((A − λ)h) − I.
#[derive(Debug, Clone, Copy)]
pub struct Relax2 {
    minv: [[f64; 2]; 2],
    em: [[f64; 2]; 2],
    h: f64,
}

#[inline(always)]
fn mul2(m: &[[f64; 2]; 2], v: [f64; 2]) -> [f64; 2] {
    [m[0][0] * v[0] + m[0][1] * v[1], m[1][0] * v[0] + m[1][1] * v[1]]
}

impl Relax2 {
    /// (X(h), ∫₀ʰ X dt) from X(0) = `x0` under the constant `c`.
    #[inline]
    pub fn apply(&self, x0: [f64; 2], c: [f64; 2]) -> ([f64; 2], [f64; 2]) {
        let xs = mul2(&self.minv, c).map(|v| -v);
        let dx = [x0[0] - xs[0], x0[1] - xs[1]];
        let step = mul2(&self.em, dx);
        let x1 = [x0[0] + step[0], x0[1] + step[1]];
        let sm = mul2(&self.minv, step);
        let int = [xs[0] * self.h + sm[0], xs[1] * self.h + sm[1]];
        (x1, int)
    }
}

/// The exact solution of dX/dt = −λ X + c over `h` (λ ≥ 0, c constant): (X(h), ∫₀ʰ X dt),
/// without cancellation for small λh and stable for any λh.
#[inline]
pub fn relax1(x0: f64, c: f64, lambda: f64, h: f64) -> (f64, f64) {
    Relax1::new(lambda, h).apply(x0, c)
}

/// The propagator of [`relax1`] at one rate and time.
#[derive(Debug, Clone, Copy)]
pub struct Relax1 {
    lambda: f64,
    phi: f64,
    psi: f64,
}

impl Relax1 {
    /// The propagator at rate `lambda` over `h`.
    #[inline]
    pub fn new(lambda: f64, h: f64) -> Relax1 {
        let y = lambda * h;
        Relax1::new_em1(lambda, h, if y < 0.01 { 0.0 } else { (-y).exp_m1() })
    }

    /// [`Relax1::new`] given `em1` = exp(−λh) − 1 (read only where λh ≥ 0.01).
    #[inline]
    pub fn new_em1(lambda: f64, h: f64, em1: f64) -> Relax1 {
        let y = lambda * h;
        // phi = (1 − e^(−y))/λ and psi = (h − phi)/λ, by their series where y is small (six
        // terms: the first left out is below 2.2e-16 of the sum for y < 0.01).
        let (phi, psi) = if y < 0.01 {
            let (mut p, mut q, mut t) = (0.0, 0.0, 1.0);
            for k in 0..7 {
                // t = (−y)^k / (k + 1)!
                p += t;
                q += t / (k + 2) as f64;
                t *= -y / (k + 2) as f64;
            }
            (h * p, h * h * q)
        } else {
            let phi = -em1 / lambda;
            (phi, (h - phi) / lambda)
        };
        Relax1 { lambda, phi, psi }
    }

    /// (X(h), ∫₀ʰ X dt) from X(0) = `x0` under the constant `c`.
    #[inline]
    pub fn apply(&self, x0: f64, c: f64) -> (f64, f64) {
        (x0 + (c - self.lambda * x0) * self.phi, x0 * self.phi + c * self.psi)
    }
}

#[cfg(test)]
mod tests;
