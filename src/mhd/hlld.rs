//! The HLLD interface flux (Miyoshi & Kusano 2005, J. Comput. Phys. 208, 315) of the ionized
//! fluid and its field, for the unsplit step of `[mhd] flux = "hlld"` ([`crate::mhd::unsplit`]).
//!
//! The RTVD kernel's relaxation has one freezing speed (the fast speed) for every wave, a
//! Rusanov-class dissipation that smears the rotational discontinuities and slow shocks over
//! 8-12 cells. HLLD resolves the five-wave fan (fast, Alfvén/rotational, contact) of the
//! Riemann problem at each face, so that an isolated contact or rotational discontinuity is
//! held exactly at first order.

/// Primitive state along a sweep: density, normal velocity, the two transverse velocities,
/// thermal pressure, normal field, the two transverse field components.
pub(crate) type Prim = [f64; 8];

/// The fluid's conserved variables (density, normal and transverse momenta, total energy
/// with the magnetic energy of the field `w[5..8]`) of the primitive state `w`.
#[inline(always)]
pub(crate) fn conserved(w: &Prim, gamma: f64) -> [f64; 5] {
    let [rho, u, v, z, p, bn, b1, b2] = *w;
    let e = p / (gamma - 1.0) + 0.5 * rho * (u * u + v * v + z * z) + 0.5 * (bn * bn + b1 * b1 + b2 * b2);
    [rho, rho * u, rho * v, rho * z, e]
}

/// The primitive state of the fluid's conserved variables `q` in the field `b` (the inverse
/// of [`conserved`]).
#[inline(always)]
pub(crate) fn primitive(q: &[f64; 5], b: [f64; 3], gamma: f64) -> Prim {
    let [rho, mn, m1, m2, e] = *q;
    let [bn, b1, b2] = b;
    let ir = 1.0 / rho;
    let (vn, v1, v2) = (mn * ir, m1 * ir, m2 * ir);
    let pb = 0.5 * (bn * bn + b1 * b1 + b2 * b2);
    let pr = (gamma - 1.0) * (e - 0.5 * (mn * vn + m1 * v1 + m2 * v2) - pb);
    [rho, vn, v1, v2, pr, bn, b1, b2]
}

/// The fluid's flux along the sweep of the primitive state `w` (with its conserved `c`).
#[inline(always)]
fn flux_of(w: &Prim, c: &[f64; 5]) -> [f64; 5] {
    let [rho, u, v, z, p, bn, b1, b2] = *w;
    let pt = p + 0.5 * (bn * bn + b1 * b1 + b2 * b2);
    let vb = u * bn + v * b1 + z * b2;
    [
        rho * u,
        c[1] * u + pt - bn * bn,
        c[2] * u - bn * b1,
        c[3] * u - bn * b2,
        (c[4] + pt) * u - bn * vb,
    ]
}

/// The fast magnetosonic speed along the sweep.
#[inline(always)]
fn fast_speed(w: &Prim, gamma: f64) -> f64 {
    let [rho, _, _, _, p, bn, b1, b2] = *w;
    let a2 = (gamma * p / rho).max(0.0);
    let b2s = (bn * bn + b1 * b1 + b2 * b2) / rho;
    let s = a2 + b2s;
    (0.5 * (s + (s * s - 4.0 * a2 * bn * bn / rho).max(0.0).sqrt())).sqrt()
}

/// Conserved variables of the fluid and the two transverse field components.
type Cons = [f64; 7];

#[inline(always)]
fn sel(c: bool, a: f64, b: f64) -> f64 {
    if c {
        a
    } else {
        b
    }
}

/// The HLLD flux between the states `l` and `r` (their normal field replaced by `bn`) of
/// the fluid variables and of the two transverse field components: density, normal and
/// transverse momenta, total energy, then B_t1 and B_t2, whose fluxes
/// B_t v_n - B_n v_t are the electric fields on the face that the unsplit step's
/// constrained transport ([`crate::mhd::unsplit`]) takes to the cell edges.
///
/// Every state of the fan is computed and the face's one selected, without branches, so
/// that a loop over faces vectorises; the states not selected may hold infinities or NaNs
/// of degenerate fans, which the selection drops.
#[inline(always)]
pub fn hlld_flux_mhd(l: &Prim, r: &Prim, bn: f64, gamma: f64) -> Cons {
    let (mut l, mut r) = (*l, *r);
    l[5] = bn;
    r[5] = bn;
    let with_field = |c: [f64; 5], w: &Prim| -> Cons { [c[0], c[1], c[2], c[3], c[4], w[6], w[7]] };
    let flux_field = |f: [f64; 5], w: &Prim| -> Cons {
        [
            f[0],
            f[1],
            f[2],
            f[3],
            f[4],
            w[6] * w[1] - bn * w[2],
            w[7] * w[1] - bn * w[3],
        ]
    };
    let (cl5, cr5) = (conserved(&l, gamma), conserved(&r, gamma));
    let (fl, fr) = (flux_field(flux_of(&l, &cl5), &l), flux_field(flux_of(&r, &cr5), &r));
    let (cl, cr) = (with_field(cl5, &l), with_field(cr5, &r));
    let cmax = fast_speed(&l, gamma).max(fast_speed(&r, gamma));
    let sl = l[1].min(r[1]) - cmax;
    let sr = l[1].max(r[1]) + cmax;
    let bx2 = bn * bn;
    let pt = |w: &Prim| w[4] + 0.5 * (bx2 + w[6] * w[6] + w[7] * w[7]);
    let (ptl, ptr) = (pt(&l), pt(&r));
    let (sdl, sdr) = (sl - l[1], sr - r[1]);
    let den = sdr * r[0] - sdl * l[0];
    let sm = (sdr * r[0] * r[1] - sdl * l[0] * l[1] - ptr + ptl) / den;
    let pts = (sdr * r[0] * ptl - sdl * l[0] * ptr + l[0] * r[0] * sdr * sdl * (r[1] - l[1])) / den;
    // The state between the fast wave of speed `s` and the Alfvén wave on one side:
    // (rho, v1, v2, b1, b2, e, v.B).
    let star = |w: &Prim, c: &Cons, s: f64, sd: f64| -> [f64; 7] {
        let rs = w[0] * sd / (s - sm);
        let d = w[0] * sd * (s - sm) - bx2;
        // A degenerate fan (the fast and Alfvén waves together): the transverse state
        // does not change across the fast wave.
        let degenerate = d.abs() < 1e-8 * pts;
        let a = bn * (sm - w[1]) / d;
        let f = (w[0] * sd * sd - bx2) / d;
        let vs = sel(degenerate, w[2], w[2] - w[6] * a);
        let zs = sel(degenerate, w[3], w[3] - w[7] * a);
        let b1s = sel(degenerate, w[6], w[6] * f);
        let b2s = sel(degenerate, w[7], w[7] * f);
        let vb = w[1] * bn + w[2] * w[6] + w[3] * w[7];
        let vbs = sm * bn + vs * b1s + zs * b2s;
        let es = (sd * c[4] - pt(w) * w[1] + pts * sm + bn * (vb - vbs)) / (s - sm);
        [rs, vs, zs, b1s, b2s, es, vbs]
    };
    let (stl, str_) = (star(&l, &cl, sl, sdl), star(&r, &cr, sr, sdr));
    let cons = |st: &[f64; 7], v: f64, z: f64, e: f64, b1: f64, b2: f64| -> Cons {
        [st[0], st[0] * sm, st[0] * v, st[0] * z, e, b1, b2]
    };
    let ul_s = cons(&stl, stl[1], stl[2], stl[5], stl[3], stl[4]);
    let ur_s = cons(&str_, str_[1], str_[2], str_[5], str_[3], str_[4]);
    // Written out (not `array::from_fn`), so that it is inlined into the loops over faces.
    let add = |f: &Cons, s: f64, a: &Cons, b: &Cons| -> Cons {
        let g = |k: usize| f[k] + s * (a[k] - b[k]);
        [g(0), g(1), g(2), g(3), g(4), g(5), g(6)]
    };
    let fl_s = add(&fl, sl, &ul_s, &cl);
    let fr_s = add(&fr, sr, &ur_s, &cr);
    let (sql, sqr) = (stl[0].sqrt(), str_[0].sqrt());
    let (sls, srs) = (sm - bn.abs() / sql, sm + bn.abs() / sqr);
    let sg = sel(bn >= 0.0, 1.0, -1.0);
    let is = 1.0 / (sql + sqr);
    let vss = (sql * stl[1] + sqr * str_[1] + (str_[3] - stl[3]) * sg) * is;
    let zss = (sql * stl[2] + sqr * str_[2] + (str_[4] - stl[4]) * sg) * is;
    let b1ss = (sql * str_[3] + sqr * stl[3] + sql * sqr * (str_[1] - stl[1]) * sg) * is;
    let b2ss = (sql * str_[4] + sqr * stl[4] + sql * sqr * (str_[2] - stl[2]) * sg) * is;
    let vbss = sm * bn + vss * b1ss + zss * b2ss;
    let left = sm >= 0.0;
    let fl_ss = add(
        &fl_s,
        sls,
        &cons(&stl, vss, zss, stl[5] - sql * (stl[6] - vbss) * sg, b1ss, b2ss),
        &ul_s,
    );
    let fr_ss = add(
        &fr_s,
        srs,
        &cons(&str_, vss, zss, str_[5] + sqr * (str_[6] - vbss) * sg, b1ss, b2ss),
        &ur_s,
    );
    // Without rotational waves the two starred states meet at the contact.
    let no_rot = 0.5 * bx2 < 1e-12 * pts;
    let (fan_l, fan_r, star_l, star_r) = (sl >= 0.0, sr <= 0.0, sls >= 0.0, srs <= 0.0);
    let pick = |k: usize| {
        let inner = sel(no_rot, sel(left, fl_s[k], fr_s[k]), sel(left, fl_ss[k], fr_ss[k]));
        sel(
            fan_l,
            fl[k],
            sel(fan_r, fr[k], sel(star_l, fl_s[k], sel(star_r, fr_s[k], inner))),
        )
    };
    [pick(0), pick(1), pick(2), pick(3), pick(4), pick(5), pick(6)]
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: f64 = 5.0 / 3.0;

    fn physical(w: &Prim) -> [f64; 5] {
        flux_of(w, &conserved(w, G))
    }

    #[test]
    fn equal_states_give_the_physical_flux() {
        let w = [1.3, 0.4, -0.2, 0.1, 0.9, 0.7, 0.5, -0.3];
        let f = hlld_flux_mhd(&w, &w, w[5], G);
        let e = physical(&w);
        for k in 0..5 {
            assert!((f[k] - e[k]).abs() < 1e-13, "{k}: {} vs {}", f[k], e[k]);
        }
    }

    #[test]
    fn stationary_contact_and_rotational_discontinuity_are_held_exactly() {
        // A contact (density jump, same velocity, pressure and field) at rest: the mass flux
        // is zero and the momentum flux is the same on both sides.
        let l = [1.0, 0.0, 0.0, 0.0, 1.0, 0.5, 0.8, 0.2];
        let r = [0.2, 0.0, 0.0, 0.0, 1.0, 0.5, 0.8, 0.2];
        let f = hlld_flux_mhd(&l, &r, 0.5, G);
        let (fl, fr) = (physical(&l), physical(&r));
        for k in 0..5 {
            assert!(
                (f[k] - fl[k]).abs() < 1e-14 && (f[k] - fr[k]).abs() < 1e-14,
                "contact {k}"
            );
        }
        // A rotational discontinuity at rest: v_n = B_n / sqrt(rho) (the Alfvén speed
        // against the flow), rho, p and |B_t| the same on both sides, B_t rotated and
        // v_t = B_t / sqrt(rho) (the de Hoffmann–Teller frame).
        let (rho, bn) = (1.0f64, 0.6f64);
        let sr = rho.sqrt();
        let (bt, th) = (0.9f64, 1.1f64);
        let (b1, b2) = (bt * th.cos(), bt * th.sin());
        let l = [rho, bn / sr, bt / sr, 0.0, 0.7, bn, bt, 0.0];
        let r = [rho, bn / sr, b1 / sr, b2 / sr, 0.7, bn, b1, b2];
        let (fl, fr) = (physical(&l), physical(&r));
        for k in 0..5 {
            assert!(
                (fl[k] - fr[k]).abs() < 1e-14,
                "not a stationary wave: {k} {} {}",
                fl[k],
                fr[k]
            );
        }
        let f = hlld_flux_mhd(&l, &r, bn, G);
        for k in 0..5 {
            assert!((f[k] - fl[k]).abs() < 1e-12, "rotational {k}: {} vs {}", f[k], fl[k]);
        }
    }
}
