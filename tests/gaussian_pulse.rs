//! The Gaussian pulse carried through a periodic box (`run/gaussian_pulse`): the density at
//! t = 0.5 (the pulse split across the periodic boundary) and at t = 1 (back at the start)
//! against the exact moved profile, converging at second order, with pressure and velocity
//! staying uniform.

mod common;
use common::*;

/// The exact density at cell centre `x` and time `t` of the shipped scene (box [0, 1),
/// background 1, peak 1, width 0.05, speed 1).
fn exact(x: f64, t: f64) -> f64 {
    let d = x - (0.5 + t);
    let d = d - d.round();
    1.0 + (-d * d / (2.0 * 0.05 * 0.05)).exp()
}

/// L1 errors of the density at outputs 1 (t = 0.5) and 2 (t = 1) on `n` cells, and the largest
/// departures of the pressure and the velocity from 1 at t = 1.
fn errors(n: usize) -> ([f64; 2], f64, f64) {
    let dir = tmp();
    let nset = format!("domain.n=[{n}]");
    run_ok(2, &problem("gaussian_pulse"), &[&nset, "output.dt=0.5"], dir.path());
    let mut e = [0.0; 2];
    for (k, ek) in e.iter_mut().enumerate() {
        let file = out_file(dir.path(), "gaussian_pulse", k as u32 + 1);
        let t = time_of(&file);
        assert!((t - 0.5 * (k + 1) as f64).abs() < 1e-12, "output {} at t = {t}", k + 1);
        let rho = field(&file, "gas_density");
        let ex: Vec<f64> = (0..n).map(|i| exact((i as f64 + 0.5) / n as f64, t)).collect();
        *ek = l1(&rho, &ex);
    }
    let last = out_file(dir.path(), "gaussian_pulse", 2);
    let dev = |name: &str| field(&last, name).iter().map(|v| (v - 1.0).abs()).fold(0.0, f64::max);
    (e, dev("gas_pressure"), dev("gas_velocity_x"))
}

#[test]
fn pulse_moves_with_the_flow_at_second_order() {
    let ns = [128, 256, 512];
    let runs: Vec<_> = ns.iter().map(|&n| errors(n)).collect();
    for (n, (e, dp, dv)) in ns.iter().zip(&runs) {
        println!(
            "N {n}: L1(rho) {:.3e} at t = 0.5, {:.3e} at t = 1; max |p - 1| {dp:.2e}, max |v - 1| {dv:.2e}",
            e[0], e[1]
        );
    }
    // At N = 256 (measured: 1.50e-3, 2.57e-3; pressure 2.1e-4, velocity 1.1e-4).
    let (e, dp, dv) = runs[1];
    assert!(e[0] < 1.65e-3 && e[1] < 2.8e-3, "L1 at N = 256: {e:?}");
    assert!(
        dp < 2.5e-4 && dv < 1.3e-4,
        "pressure {dp:e} or velocity {dv:e} not uniform"
    );
    // Second order: each doubling of N cuts every error by more than 2^1.8.
    for w in runs.windows(2) {
        for k in 0..2 {
            let order = (w[0].0[k] / w[1].0[k]).log2();
            assert!(order > 1.8, "L1 order {order:.2} at output {}", k + 1);
        }
        assert!(
            w[1].1 < w[0].1 / 3.0 && w[1].2 < w[0].2 / 3.0,
            "p, v departures not falling"
        );
    }
}
