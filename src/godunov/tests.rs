//! Unit tests of the HLLC fluxes and the MUSCL–Hancock step.

use super::riemann::energy;
use super::*;
use crate::rtvd::{Limiter, Lines};

const G: f64 = 1.4;

fn euler(w: &[f64; 5]) -> [f64; 5] {
    let e = energy(w, G);
    let [rho, u, v, z, p] = *w;
    [rho * u, rho * u * u + p, rho * u * v, rho * u * z, (e + p) * u]
}

#[test]
fn equal_states_give_the_physical_flux() {
    for w in [
        [1.3, 0.4, -0.2, 0.1, 0.9],
        [0.7, -2.5, 0.3, 0.0, 0.2],
        [2.0, 5.0, 1.0, -1.0, 0.5],
    ] {
        let (f, e) = (hllc_adiabatic(&w, &w, G), euler(&w));
        for k in 0..5 {
            assert!(
                (f[k] - e[k]).abs() < 1e-13 * (1.0 + e[k].abs()),
                "{w:?} {k}: {} vs {}",
                f[k],
                e[k]
            );
        }
        let wi = [w[0], w[1], w[2], w[3]];
        let f = hllc_isothermal(&wi, &wi, 0.8);
        let e = [
            w[0] * w[1],
            w[0] * w[1] * w[1] + 0.64 * w[0],
            w[0] * w[1] * w[2],
            w[0] * w[1] * w[3],
        ];
        for k in 0..4 {
            assert!((f[k] - e[k]).abs() < 1e-13 * (1.0 + e[k].abs()), "isothermal {k}");
        }
    }
}

#[test]
fn contacts_and_shear_layers_are_held_exactly() {
    // A contact at rest (density and transverse velocity jump; pressure and normal velocity
    // do not): no mass flux, the pressure as momentum flux, nothing else.
    let l = [1.0, 0.0, 0.5, -0.3, 1.0];
    let r = [0.125, 0.0, -0.7, 0.2, 1.0];
    let f = hllc_adiabatic(&l, &r, G);
    let e = [0.0, 1.0, 0.0, 0.0, 0.0];
    for k in 0..5 {
        assert!((f[k] - e[k]).abs() < 1e-14, "contact {k}: {}", f[k]);
    }
    // A moving contact: the flux is the upwind state's.
    let (l, r) = ([1.0, 0.3, 0.5, 0.0, 1.0], [0.2, 0.3, -0.5, 0.1, 1.0]);
    let (f, e) = (hllc_adiabatic(&l, &r, G), euler(&l));
    for k in 0..5 {
        assert!((f[k] - e[k]).abs() < 1e-13, "moving contact {k}: {} vs {}", f[k], e[k]);
    }
    // The isothermal shear layer at rest.
    let f = hllc_isothermal(&[1.0, 0.0, 0.5, 0.1], &[1.0, 0.0, -0.5, 0.3], 1.0);
    assert_eq!(f, [0.0, 1.0, 0.0, 0.0]);
}

#[test]
fn supersonic_states_give_the_upwind_flux() {
    let (l, r) = ([1.0, 3.0, 0.1, 0.2, 1.0], [0.5, 2.8, 0.0, 0.0, 0.8]);
    let (f, e) = (hllc_adiabatic(&l, &r, G), euler(&l));
    for k in 0..5 {
        assert!((f[k] - e[k]).abs() < 1e-13, "{k}");
    }
    let (l, r) = ([1.0, -3.0, 0.1, 0.2, 1.0], [0.5, -2.8, 0.0, 0.0, 0.8]);
    let (f, e) = (hllc_adiabatic(&l, &r, G), euler(&r));
    for k in 0..5 {
        assert!((f[k] - e[k]).abs() < 1e-13, "{k}");
    }
}

/// One line of `n` cells plus 3 ghost cells each side, variable-major, from primitive
/// states.
fn line(ws: &[[f64; 5]]) -> Vec<f64> {
    let n = ws.len();
    let mut u = vec![0.0; 5 * n];
    for (i, w) in ws.iter().enumerate() {
        let e = energy(w, G);
        let c = [w[0], w[0] * w[1], w[0] * w[2], w[0] * w[3], e];
        for k in 0..5 {
            u[k * n + i] = c[k];
        }
    }
    u
}

fn step(u: &mut [f64], n: usize, dtdx: f64, lim: Limiter) {
    let lines = Lines {
        base: 0,
        stride: 1,
        lanes: 1,
        l0: 3,
        l1: n - 3,
    };
    godunov_lines(
        &AdiabaticGas { gamma: G },
        lim,
        u,
        n,
        &[0, 1, 2, 3, 4],
        &lines,
        dtdx,
        &mut GodunovWork::default(),
    );
}

#[test]
fn uniform_flow_stays_uniform_and_mass_is_conserved() {
    let n = 40;
    let ws: Vec<[f64; 5]> = (0..n)
        .map(|i| {
            let x = i as f64 / n as f64;
            [
                1.0 + 0.5 * (6.0 * x).sin().powi(2) * (i > 10 && i < 30) as i32 as f64,
                0.4,
                0.1,
                0.0,
                1.0,
            ]
        })
        .collect();
    let mut u = line(&ws);
    let m0: f64 = u[3..n - 3].iter().sum();
    // The fluxes through the end faces of the advanced lines (3 and n - 4) are those of the
    // uniform ends: what leaves is what comes in.
    step(&mut u, n, 0.5, Limiter::VanLeer);
    let m1: f64 = u[3..n - 3].iter().sum();
    assert!((m1 - m0).abs() < 1e-13, "mass {m0} -> {m1}");
    for i in 3..n - 3 {
        let p = 0.4 * (u[4 * n + i] - 0.5 * (u[n + i].powi(2) + u[2 * n + i].powi(2)) / u[i]);
        assert!((p - 1.0).abs() < 1e-12, "pressure at {i}: {p}");
        assert!((u[n + i] / u[i] - 0.4).abs() < 1e-12, "velocity at {i}");
    }
}

#[test]
fn lanes_and_lines_give_the_same_bits() {
    // The same line advanced as one lane of unit stride and as lane 2 of 3 side by side.
    let n = 24;
    let ws: Vec<[f64; 5]> = (0..n)
        .map(|i| {
            if i < 12 {
                [1.0, 0.0, 0.0, 0.0, 1.0]
            } else {
                [0.125, 0.0, 0.2, 0.0, 0.1]
            }
        })
        .collect();
    let mut a = line(&ws);
    step(&mut a, n, 0.4, Limiter::Moncen);
    let one = line(&ws);
    let mut b1 = vec![0.0; 5 * 3 * n];
    for k in 0..5 {
        for i in 0..n {
            for q in 0..3 {
                b1[k * 3 * n + 3 * i + q] = one[k * n + i];
            }
        }
    }
    let lines = Lines {
        base: 0,
        stride: 3,
        lanes: 3,
        l0: 3,
        l1: n - 3,
    };
    godunov_lines(
        &AdiabaticGas { gamma: G },
        Limiter::Moncen,
        &mut b1,
        3 * n,
        &[0, 1, 2, 3, 4],
        &lines,
        0.4,
        &mut GodunovWork::default(),
    );
    for k in 0..5 {
        for i in 0..n {
            assert_eq!(
                a[k * n + i].to_bits(),
                b1[k * 3 * n + 3 * i + 1].to_bits(),
                "var {k} cell {i}"
            );
        }
    }
}
