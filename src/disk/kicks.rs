//! Particle kicks in the rotating frame: the exact solution, over a kick of length `h`, of
//! the linear equations a particle and the gas around it obey when the gas velocity, the
//! dust-to-gas ratio and the stopping time are held over the kick (Coriolis and tidal terms,
//! drag, constant accelerations). A free particle keeps its epicycle to round-off, any
//! h / t_s is stable (stiff drag relaxes to the drift equilibrium in one kick), and the
//! equilibrium drift of Nakagawa, Sekiya & Hayashi (1986) is a fixed point of the kick.
//! This takes the place of the semi-implicit and fully implicit integrators of Bai & Stone
//! (2010), which approximate the same exponential.

use super::{relax1, Epicycle, Frame, Relax1, Relax2};
use crate::numerics::decay_pair;

/// A particle's kick without back-reaction: dv/dt = A v − (v − u)/t_s + a, the gas
/// velocity `u` held (`t_s` infinite: no drag). Returns the velocity after the kick and its
/// integral over the kick (the mean velocity times `h`).
#[inline]
pub fn kick(frame: &Frame, v: [f64; 3], u: [f64; 3], a: [f64; 3], t_s: f64, h: f64) -> ([f64; 3], [f64; 3]) {
    let lam = 1.0 / t_s;
    let drag = |q: usize| if t_s.is_finite() { u[q] * lam } else { 0.0 };
    let (xy, ixy) = frame.relax2([v[0], v[1]], [a[0] + drag(0), a[1] + drag(1)], lam, h);
    let (z, iz) = relax1(v[2], a[2] + drag(2), lam, h);
    ([xy[0], xy[1], z], [ixy[0], ixy[1], iz])
}

/// A particle's kick with back-reaction: the particle at `v`, the dust around it at the
/// mass-weighted mean velocity `vbar` with dust-to-gas ratio `eps`, the gas at `u`; the
/// particle feels the acceleration `a`, the gas `f` (the pressure-gradient force and its
/// gravity), both the frame's Coriolis and tidal terms and the drag between them,
///
///   dv/dt = A v − (v − u)/t_s + a,   du/dt = A u + eps (vbar − u)/t_s + f.
///
/// The centre of mass (u + eps vbar)/(1 + eps) feels A and (eps a + f)/(1 + eps); the
/// relative velocity vbar − u relaxes at (1 + eps)/t_s under a − f; the particle's deviation
/// from the mean at 1/t_s: each an exact linear relaxation. Returns the particle's velocity
/// after the kick and its integral over the kick. With a single population it is the exact
/// solution of the two-fluid equations in the frame; without rotation it is
/// [`crate::particles::backreaction::coupled_kick_dispersed`].
#[inline]
pub fn coupled_kick(
    frame: &Frame,
    v: [f64; 3],
    vbar: [f64; 3],
    u: [f64; 3],
    a: [f64; 3],
    f: [f64; 3],
    t_s: f64,
    eps: f64,
    h: f64,
) -> ([f64; 3], [f64; 3]) {
    CoupledKick::new(frame, t_s, h).kick(v, vbar, u, a, f, eps)
}

/// [`coupled_kick`] with what does not depend on the particle formed once per kick: the
/// epicycle, the centre of mass's propagator and the deviation's; per particle only the
/// relative velocity's rate (1 + eps)/t_s needs its exponential.
#[derive(Debug, Clone, Copy)]
pub struct CoupledKick {
    ep: Epicycle,
    t_s: f64,
    h: f64,
    cm2: Relax2,
    cm1: Relax1,
    d2: Relax2,
    d1: Relax1,
}

impl CoupledKick {
    /// The kick of length `h` with stopping time `t_s` in `frame`.
    pub fn new(frame: &Frame, t_s: f64, h: f64) -> CoupledKick {
        let ep = frame.epicycle(h);
        CoupledKick {
            ep,
            t_s,
            h,
            cm2: ep.relax(0.0),
            cm1: Relax1::new(0.0, h),
            d2: ep.relax(1.0 / t_s),
            d1: Relax1::new(1.0 / t_s, h),
        }
    }

    /// The kick of one particle ([`coupled_kick`]).
    #[inline]
    pub fn kick(
        &self,
        v: [f64; 3],
        vbar: [f64; 3],
        u: [f64; 3],
        a: [f64; 3],
        f: [f64; 3],
        eps: f64,
    ) -> ([f64; 3], [f64; 3]) {
        self.kick_with(v, vbar, u, a, f, eps, |y| (-y).exp_m1())
    }

    /// The kicks of several particles at once: per particle `i` its velocity `v[i]`, the
    /// dust's mean velocity `vbar[i]`, the gas's `u[i]`, the accelerations `a[i]` and `f[i]`
    /// and the dust-to-gas ratio `eps[i]` ([`CoupledKick::kick`]); the velocities after the
    /// kicks into `v1`, their integrals into `iv`. One loop without calls (the exponential
    /// from [`crate::numerics::decay_pair`]), so that it vectorizes.
    pub fn kick_many(
        &self,
        v: &[[f64; 3]],
        vbar: &[[f64; 3]],
        u: &[[f64; 3]],
        a: &[[f64; 3]],
        f: &[[f64; 3]],
        eps: &[f64],
        v1: &mut [[f64; 3]],
        iv: &mut [[f64; 3]],
    ) {
        let n = v.len();
        let (vbar, u, a, f, eps, v1, iv) = (
            &vbar[..n],
            &u[..n],
            &a[..n],
            &f[..n],
            &eps[..n],
            &mut v1[..n],
            &mut iv[..n],
        );
        for i in 0..n {
            (v1[i], iv[i]) = self.kick_with(v[i], vbar[i], u[i], a[i], f[i], eps[i], |y| -decay_pair(y).1);
        }
    }

    /// [`CoupledKick::kick`] with `em1(y)` = exp(−y) − 1.
    #[inline(always)]
    fn kick_with(
        &self,
        v: [f64; 3],
        vbar: [f64; 3],
        u: [f64; 3],
        a: [f64; 3],
        f: [f64; 3],
        eps: f64,
        em1: impl Fn(f64) -> f64,
    ) -> ([f64; 3], [f64; 3]) {
        let k = 1.0 + eps;
        let cm: [f64; 3] = std::array::from_fn(|q| (u[q] + eps * vbar[q]) / k);
        let cm_c: [f64; 3] = std::array::from_fn(|q| (eps * a[q] + f[q]) / k);
        let w: [f64; 3] = std::array::from_fn(|q| vbar[q] - u[q]);
        let w_c: [f64; 3] = std::array::from_fn(|q| a[q] - f[q]);
        let d: [f64; 3] = std::array::from_fn(|q| v[q] - vbar[q]);
        let lw = k / self.t_s;
        let (cm_xy, icm_xy) = self.cm2.apply([cm[0], cm[1]], [cm_c[0], cm_c[1]]);
        let (cm_z, icm_z) = self.cm1.apply(cm[2], cm_c[2]);
        // (One exponential for both propagators of the relative velocity.)
        let em1 = em1(lw * self.h);
        let (w_xy, iw_xy) = self.ep.relax_em1(lw, em1).apply([w[0], w[1]], [w_c[0], w_c[1]]);
        let (w_z, iw_z) = Relax1::new_em1(lw, self.h, em1).apply(w[2], w_c[2]);
        let (d_xy, id_xy) = self.d2.apply([d[0], d[1]], [0.0, 0.0]);
        let (d_z, id_z) = self.d1.apply(d[2], 0.0);
        let v1 = [
            cm_xy[0] + w_xy[0] / k + d_xy[0],
            cm_xy[1] + w_xy[1] / k + d_xy[1],
            cm_z + w_z / k + d_z,
        ];
        let iv = [
            icm_xy[0] + iw_xy[0] / k + id_xy[0],
            icm_xy[1] + iw_xy[1] / k + id_xy[1],
            icm_z + iw_z / k + id_z,
        ];
        (v1, iv)
    }
}

/// The drag's share of a kick, per unit mass: the change of velocity `v1 − v0` less what the
/// acceleration `a` and the frame's terms gave over the kick (`a h + A ∫v dt`, `iv` = ∫v dt),
/// and the work the drag did, the impulse times the mean velocity (second order). The gas
/// gets the opposite of both.
#[inline]
pub fn drag_share(frame: &Frame, v0: [f64; 3], v1: [f64; 3], iv: [f64; 3], a: [f64; 3], h: f64) -> ([f64; 3], f64) {
    let rot = frame.apply_a([iv[0], iv[1]]);
    let j = [
        v1[0] - v0[0] - (a[0] * h + rot[0]),
        v1[1] - v0[1] - (a[1] * h + rot[1]),
        v1[2] - v0[2] - a[2] * h,
    ];
    let work = (j[0] * iv[0] + j[1] * iv[1] + j[2] * iv[2]) / h;
    (j, work)
}
