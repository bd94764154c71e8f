//! The pressureless dust sine wave against the exact Burgers solution (Hopf / Lax–Oleinik,
//! exact after the shock too), and its stability long after the shock.

mod common;
use common::exact::{burgers_sine_velocity, dust_sine_density};
use common::*;

const TS: f64 = 0.15915494309189535; // 1 / (2 pi A), A = 1

/// Runs dust_sine with N cells to t and returns (x centres, velocity, density).
fn run_to(n: usize, t: f64, extra: &[&str]) -> (Vec<f64>, Vec<f64>, Vec<f64>, serde_json::Value) {
    let dir = tmp();
    let sets_own = [
        format!("domain.n=[{n}]"),
        format!("time.t_end={t:.17e}"),
        "output.dt=1e9".to_string(),
    ];
    let mut sets: Vec<&str> = sets_own.iter().map(|s| s.as_str()).collect();
    sets.extend_from_slice(extra);
    run_ok(2, &problem("dust_sine"), &sets, dir.path());
    let f = out_file(dir.path(), "dust_sine", 1);
    assert_eq!(time_of(&f), t);
    let x = (0..n).map(|i| (i as f64 + 0.5) / n as f64).collect();
    (
        x,
        field(&f, "dust_velocity_x"),
        field(&f, "dust_density"),
        summary(dir.path()),
    )
}

fn vel_err(n: usize, t: f64) -> f64 {
    let (x, v, _, _) = run_to(n, t, &[]);
    let ex: Vec<f64> = x.iter().map(|&x| burgers_sine_velocity(1.0, x, t)).collect();
    l1(&v, &ex)
}

#[test]
fn velocity_before_shock_second_order() {
    let t = 0.5 * TS;
    let e: Vec<f64> = [128, 256, 512].iter().map(|&n| vel_err(n, t)).collect();
    let o1 = (e[0] / e[1]).log2();
    let o2 = (e[1] / e[2]).log2();
    println!("dust_sine L1(v)/A at t_s/2: {e:?}, orders {o1:.2} {o2:.2}");
    // Reference: 1.4e-4 at N = 256.
    assert!(e[1] <= 1.4e-4, "L1(v) at N=256 = {:e}", e[1]);
    assert!(o1 > 1.8 && o2 > 1.8, "orders {o1} {o2}");
}

#[test]
fn velocity_after_shock() {
    let e = vel_err(256, 2.0 * TS);
    println!("dust_sine L1(v)/A at 2 t_s, N=256: {e:.3e}");
    // Reference: 7.3e-3.
    assert!(e <= 7.3e-3, "L1(v) after the shock = {e:e}");
    let e512 = vel_err(512, 2.0 * TS);
    println!("dust_sine L1(v)/A at 2 t_s, N=512: {e512:.3e}");
    assert!(
        e512 < 0.7 * e,
        "error after the shock does not fall with N: {e} -> {e512}"
    );
}

#[test]
fn density_before_shock_and_peak_grows() {
    let t = 0.5 * TS;
    let mut errs = vec![];
    for n in [128usize, 256, 512] {
        let (x, _, rho, _) = run_to(n, t, &[]);
        let ex: Vec<f64> = x.iter().map(|&x| dust_sine_density(1.0, 1.0, x, t)).collect();
        errs.push(l1(&rho, &ex));
    }
    println!("dust_sine L1(rho) at t_s/2, N = 128, 256, 512: {errs:?}");
    // With the local freezing speed c = |v| the split fluxes have a kink at the stagnation
    // point x = 1/2, where the density peak forms: a few cells there keep an O(1%) error,
    // so the density converges at first order in L1 (measured 1.44 from 128 to 256, 1.06
    // from 256 to 512) while the velocity converges at second order.
    assert!(errs[1] < 7e-4, "density error at N=256: {:e}", errs[1]);
    assert!(
        errs[2] < 0.55 * errs[1] && errs[1] < 0.55 * errs[0],
        "density error does not fall with N: {errs:?}"
    );
    // The density peak sits at the centre and grows. (Before the shock the stagnation-point
    // kink leaves a 0.5% dip in the two central cells, so the maximum may sit one cell off.)
    let mut last = 1.0;
    for t in [0.5 * TS, 0.9 * TS, 2.0 * TS, 4.0 * TS] {
        let (x, _, rho, _) = run_to(256, t, &[]);
        let (imax, &pk) = rho.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1)).unwrap();
        assert!(
            (x[imax] - 0.5).abs() <= 2.0 / 256.0,
            "peak at x = {} at t = {t}",
            x[imax]
        );
        assert!(pk > last, "peak does not grow: {pk} after {last}");
        last = pk;
    }
    assert!(last > 50.0, "after 4 t_s the peak holds too little: {last}");
}

#[test]
fn stable_long_after_shock_every_limiter() {
    for lim in ["vanleer", "minmod", "moncen", "superbee"] {
        for n in [64usize, 128, 256, 512, 1024] {
            let l = format!("scheme.limiter=\"{lim}\"");
            let (_, v, rho, s) = run_to(n, 10.0 * TS, &[&l]);
            assert!(
                v.iter().chain(&rho).all(|x| x.is_finite()),
                "{lim} N={n}: non-finite values"
            );
            assert!(rho.iter().all(|&r| r > 0.0), "{lim} N={n}: non-positive density");
            let vmax = s["max_velocity"]["dust"].as_f64().unwrap();
            println!("{lim:>8} N={n:<5} max |v|/A over the run = {vmax:.4}");
            assert!(vmax <= 1.3, "{lim} N={n}: |v| reached {vmax} > 1.3 A");
            // The exact solution never exceeds A; the velocity bound of the pressureless
            // fluid (flux-corrected transport, see src/rtvd) holds the scheme to it within
            // the 6e-4 A that cells next to a corrected one can still gain (superbee).
            assert!(
                vmax <= 1.001,
                "{lim} N={n}: |v| reached {vmax} A: the velocity bound is broken"
            );
            assert!(
                s["mass_rel_change"].as_f64().unwrap().abs() < 1e-12,
                "{lim} N={n}: mass not conserved"
            );
        }
    }
}
