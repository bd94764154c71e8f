//! Unit tests of the RTVD kernel: limiters, fluxes, conservation, positivity.

use super::kernel::{within, zalesak_factor};
use super::limiter::{minmod, moncen, superbee, vanleer};
use super::*;

#[test]
fn limiters_are_symmetric_tvd() {
    for lim in [vanleer, minmod, moncen, superbee] {
        assert_eq!(lim(1.0, -1.0), 0.0);
        assert_eq!(lim(0.0, 1.0), 0.0);
        assert!((lim(1.0, 1.0) - 1.0).abs() < 1e-15);
        assert_eq!(lim(0.3, 0.7), lim(0.7, 0.3));
        assert!(lim(0.3, 0.7) <= 2.0 * 0.3 + 1e-15);
    }
    assert!((vanleer(1.0, 3.0) - 1.5).abs() < 1e-15);
    assert_eq!(minmod(1.0, 3.0), 1.0);
    assert_eq!(moncen(1.0, 3.0), 2.0);
    assert_eq!(superbee(1.0, 3.0), 2.0);
}

#[test]
fn zalesak_factor_keeps_the_bounds() {
    // Random first-order states inside their bounds and random corrections: the cell
    // updated with R times the corrections on both faces meets every bound.
    let mut x = 0x2545_f491_4f6c_dd1du64;
    let mut r = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut limited = 0;
    for _ in 0..10_000 {
        let range: [(f64, f64); 3] = std::array::from_fn(|_| {
            let a = 4.0 * r() - 2.0;
            (a, a + 2.0 * r())
        });
        let rho = 0.1 + r();
        let mut u1 = [rho, 0.0, 0.0, 0.0];
        for k in 1..4 {
            let (lo, hi) = range[k - 1];
            u1[k] = rho * (lo + (hi - lo) * r());
        }
        let ar: [f64; 4] = std::array::from_fn(|_| r() - 0.5);
        let al: [f64; 4] = std::array::from_fn(|_| r() - 0.5);
        let dtdx = 0.8 * r();
        let f = zalesak_factor(&u1, &ar, &al, &range, dtdx);
        assert!((0.0..=1.0).contains(&f));
        limited += (f < 1.0) as u32;
        let t: [f64; 4] = std::array::from_fn(|v| u1[v] - dtdx * f * (ar[v] - al[v]));
        assert!(t[0] >= 0.1 * u1[0] * (1.0 - 1e-12), "density {t:?}");
        for k in 1..4 {
            let (lo, hi) = range[k - 1];
            let v = t[k] / t[0];
            let tol = 1e-12 * (1.0 + lo.abs().max(hi.abs()));
            assert!(v >= lo - tol && v <= hi + tol, "v {v} not in [{lo}, {hi}]");
        }
        assert!(within(&u1, &range));
    }
    assert!(limited > 1000, "the test should exercise the limiting: {limited}");
}

/// Linear advection of a smooth profile with dust at uniform velocity: exact shift after
/// one period, second order.
/// Linear advection of a smooth profile with dust at uniform velocity: exact shift after
/// one period, second order.
#[test]
fn uniform_advection_converges_second_order() {
    let mut errs = vec![];
    for &n in &[64usize, 128, 256] {
        let l = n + 8;
        let dx = 1.0 / n as f64;
        let mut rho: Vec<f64> = (0..n)
            .map(|i| 1.0 + 0.1 * (2.0 * std::f64::consts::PI * (i as f64 + 0.5) * dx).sin())
            .collect();
        let rho0 = rho.clone();
        let dt = 0.5 * dx;
        let steps = (1.0 / dt).round() as usize;
        let mut ws = Workspace::default();
        let mut u = vec![0.0; 4 * l];
        let lines = Lines {
            base: 0,
            stride: 1,
            lanes: 1,
            l0: 4,
            l1: n + 4,
        };
        for _ in 0..steps {
            for i in 0..l {
                let g = (i + n - 4) % n;
                u[i] = rho[g];
                u[l + i] = rho[g];
                u[2 * l + i] = 0.0;
                u[3 * l + i] = 0.0;
            }
            rtvd_lines::<4, Dust>(
                &Dust,
                Limiter::VanLeer,
                &mut u,
                l,
                &[0, 1, 2, 3],
                &lines,
                dt / dx,
                &mut ws,
                None,
            );
            rho.copy_from_slice(&u[4..n + 4]);
        }
        let e: f64 = rho.iter().zip(&rho0).map(|(a, b)| (a - b).abs()).sum::<f64>() / n as f64;
        errs.push(e);
    }
    let o1 = (errs[0] / errs[1]).log2();
    let o2 = (errs[1] / errs[2]).log2();
    assert!(o1 > 1.8 && o2 > 1.8, "orders {o1} {o2}, errors {errs:?}");
}
