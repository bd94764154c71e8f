//! The interface fluxes of the gas fluids: HLLC for the adiabatic gas (Toro, Spruce &
//! Speares 1994; Toro 2009, ch. 10) and its isothermal form, from the primitive states on the
//! two sides of a face.
//!
//! Primitive states are in sweep order: density, normal velocity, the two transverse
//! velocities and (adiabatic) the pressure. The signal speeds are Einfeldt's (1988):
//! S_L = min(u_L - c_L, ũ - c̃), S_R = max(u_R + c_R, ũ + c̃) with Roe averages, with which
//! the HLL and HLLC fluxes keep density and pressure positive (Einfeldt et al. 1991; Batten
//! et al. 1997, SIAM J. Sci. Comput. 18, 1553). Both fluxes are written without branches on
//! the wave pattern (selects only), so that a loop over faces vectorises.

/// The flux of the adiabatic gas of the primitive state `w` (its conserved energy `e`).
#[inline(always)]
fn euler_flux(w: &[f64; 5], e: f64) -> [f64; 5] {
    let [rho, u, v, z, p] = *w;
    let mu = rho * u;
    [mu, mu * u + p, mu * v, mu * z, (e + p) * u]
}

/// Total energy density of the primitive state `w` (adiabatic index `gamma`).
#[inline(always)]
pub(super) fn energy(w: &[f64; 5], gamma: f64) -> f64 {
    let [rho, u, v, z, p] = *w;
    p / (gamma - 1.0) + 0.5 * rho * (u * u + v * v + z * z)
}

#[inline(always)]
fn sel(c: bool, a: f64, b: f64) -> f64 {
    if c {
        a
    } else {
        b
    }
}

/// The HLLC flux of the adiabatic gas between the primitive states `l` and `r`.
#[inline(always)]
pub fn hllc_adiabatic(l: &[f64; 5], r: &[f64; 5], gamma: f64) -> [f64; 5] {
    let gm1 = gamma - 1.0;
    let (el, er) = (energy(l, gamma), energy(r, gamma));
    let (cl, cr) = ((gamma * l[4] / l[0]).sqrt(), (gamma * r[4] / r[0]).sqrt());
    // Roe averages of velocity and enthalpy, and the averaged sound speed.
    let (ql, qr) = (l[0].sqrt(), r[0].sqrt());
    let iq = 1.0 / (ql + qr);
    let avg = |a: f64, b: f64| (ql * a + qr * b) * iq;
    let (ut, vt, zt) = (avg(l[1], r[1]), avg(l[2], r[2]), avg(l[3], r[3]));
    let ht = avg((el + l[4]) / l[0], (er + r[4]) / r[0]);
    let ct = (gm1 * (ht - 0.5 * (ut * ut + vt * vt + zt * zt))).max(0.0).sqrt();
    let sl = (l[1] - cl).min(ut - ct);
    let sr = (r[1] + cr).max(ut + ct);
    // The contact speed (Toro 10.37).
    let (dl, dr) = (l[0] * (sl - l[1]), r[0] * (sr - r[1]));
    let sm = (r[4] - l[4] + dl * l[1] - dr * r[1]) / (dl - dr);
    // The side of the contact the face lies on, its outer wave speed and that speed clamped
    // to the face (0 when the outer wave has not crossed it: the flux is that side's own).
    let left = sm >= 0.0;
    let k: [f64; 5] = std::array::from_fn(|q| sel(left, l[q], r[q]));
    let ek = sel(left, el, er);
    let sk = sel(left, sl, sr);
    let sc = sel(left, sl.min(0.0), sr.max(0.0));
    let fk = euler_flux(&k, ek);
    let d = k[0] * (sk - k[1]);
    let f = d / (sk - sm);
    let es = f * (ek / k[0] + (sm - k[1]) * (sm + k[4] / d));
    let us = [f, f * sm, f * k[2], f * k[3], es];
    let uk = [k[0], k[0] * k[1], k[0] * k[2], k[0] * k[3], ek];
    std::array::from_fn(|q| fk[q] + sc * (us[q] - uk[q]))
}

/// The flux of the isothermal gas (sound speed `cs`) between the primitive states `l` and
/// `r`: HLL (Einfeldt's speeds) for density and normal momentum, and the transverse momenta
/// carried by the mass flux with the upwind side's transverse velocity. This is the HLLC
/// flux of the isothermal equations: the contact, across which only the transverse velocity
/// jumps, is held exactly (a shear layer at rest does not diffuse at first order).
#[inline(always)]
pub fn hllc_isothermal(l: &[f64; 4], r: &[f64; 4], cs: f64) -> [f64; 4] {
    let (ql, qr) = (l[0].sqrt(), r[0].sqrt());
    let ut = (ql * l[1] + qr * r[1]) / (ql + qr);
    let sl = (l[1].min(ut) - cs).min(0.0);
    let sr = (r[1].max(ut) + cs).max(0.0);
    let c2 = cs * cs;
    let (ml, mr) = (l[0] * l[1], r[0] * r[1]);
    let (fl0, fr0) = (ml, mr);
    let (fl1, fr1) = (ml * l[1] + c2 * l[0], mr * r[1] + c2 * r[0]);
    let id = 1.0 / (sr - sl);
    let f0 = (sr * fl0 - sl * fr0 + sl * sr * (r[0] - l[0])) * id;
    let f1 = (sr * fl1 - sl * fr1 + sl * sr * (mr - ml)) * id;
    let up = f0 >= 0.0;
    [f0, f1, f0 * sel(up, l[2], r[2]), f0 * sel(up, l[3], r[3])]
}
