//! The self check of the Riemann and Burgers solutions against published values and
//! invariants.

use super::burgers::fubini_coefficients;
use super::*;

/// Toro (2009) Table 4.3: the five standard tests, gamma = 1.4:
/// `(left, right, p*, u*, rho*_L, rho*_R)`, values quoted to 5-6 digits.
pub const TORO_TESTS: [(RiemannState, RiemannState, f64, f64, f64, f64); 5] = [
    // Test 1: Sod
    (
        RiemannState::new(1.0, 0.0, 1.0),
        RiemannState::new(0.125, 0.0, 0.1),
        0.30313,
        0.92745,
        0.42632,
        0.26557,
    ),
    // Test 2: "123" problem (Einfeldt 1-2-0-3), two strong rarefactions
    (
        RiemannState::new(1.0, -2.0, 0.4),
        RiemannState::new(1.0, 2.0, 0.4),
        0.00189,
        0.0,
        0.02185,
        0.02185,
    ),
    // Test 3: left half of the Woodward–Colella blast wave
    (
        RiemannState::new(1.0, 0.0, 1000.0),
        RiemannState::new(1.0, 0.0, 0.01),
        460.894,
        19.5975,
        0.57506,
        5.99924,
    ),
    // Test 4: collision of two shocks
    (
        RiemannState::new(5.99924, 19.5975, 460.894),
        RiemannState::new(5.99242, -6.19633, 46.0950),
        1691.64,
        8.68975,
        14.2823,
        31.0426,
    ),
    // Test 5: stationary contact (moving frame of test 3)
    (
        RiemannState::new(1.0, -19.59745, 1000.0),
        RiemannState::new(1.0, -19.59745, 0.01),
        460.894,
        0.0,
        0.57506,
        5.99924,
    ),
];

/// Run the key assertions on both exact solutions (takes a few ms in an
/// optimised build).  Panics with a descriptive message on failure.
///
/// Riemann: star states of Toro's five tests (Table 4.3, to the quoted
/// digits); Sod wave speeds and sampled states; exact conservation of the
/// sampled solution (`int U dx` over a box containing all waves equals the
/// initial integral minus `t [F(U_R) - F(U_L)]`, to ~1e-12 relative).
/// Burgers: characteristic residual before the shock, agreement with the
/// Fubini–Bessel series at `t = t_s/2`, oddness about `x = 1/2`, `|u| <= |A|`,
/// the large-time sawtooth, `u = dw/dx`, and dust mass conservation at
/// `t = 0.9 t_s`.
pub fn self_check() {
    // ---------------- Riemann: Toro Table 4.3 ----------------
    let gamma = 1.4;
    for (i, &(l, r, ps, us, rl, rr)) in TORO_TESTS.iter().enumerate() {
        let st = riemann_star(l, r, gamma);
        let rel = |v: f64| 6e-5 * v.abs().max(1e-2);
        check_close(&format!("Toro test {} p*", i + 1), st.p, ps, rel(ps).max(6e-6));
        check_close(&format!("Toro test {} u*", i + 1), st.u, us, rel(us).max(6e-5));
        check_close(&format!("Toro test {} rho*L", i + 1), st.rho_l, rl, rel(rl).max(6e-6));
        check_close(&format!("Toro test {} rho*R", i + 1), st.rho_r, rr, rel(rr).max(6e-6));
        // exact conservation of the sampled solution over a box holding all waves
        let sol = ExactRiemann::new(l, r, gamma);
        let t = 0.1;
        let big = 2.0 * (sol.left_head.abs().max(sol.right_head.abs())) * t + 1.0;
        let q = sol.cell_integral_exact(0.0, t, -big, big);
        let ql = l.conserved(gamma);
        let qr = r.conserved(gamma);
        let fl = l.flux(gamma);
        let fr = r.flux(gamma);
        for k in 0..3 {
            let want = big * (ql[k] + qr[k]) - t * (fr[k] - fl[k]);
            let scale = big * (ql[k].abs() + qr[k].abs()) + t * (fr[k].abs() + fl[k].abs());
            check_close(
                &format!("Toro test {} conservation of component {k}", i + 1),
                q[k],
                want,
                1e-12 * scale,
            );
        }
    }
    // Sod: wave speeds and sampled regions
    let sod = ExactRiemann::new(
        RiemannState::new(1.0, 0.0, 1.0),
        RiemannState::new(0.125, 0.0, 0.1),
        gamma,
    );
    assert_eq!(sod.left_wave, WaveKind::Rarefaction);
    assert_eq!(sod.right_wave, WaveKind::Shock);
    check_close("Sod rarefaction head", sod.left_head, -(1.4f64).sqrt(), 1e-14);
    check_close("Sod rarefaction tail", sod.left_tail, -0.07027, 1e-5);
    check_close("Sod shock speed", sod.right_head, 1.75216, 1e-5);
    let s = sod.sample(-2.0);
    assert!(s == sod.left, "Sod sample left");
    let s = sod.sample(2.0);
    assert!(s == sod.right, "Sod sample right");
    let s = sod.sample(0.5);
    check_close("Sod star-L density", s.rho, sod.star.rho_l, 0.0);
    let s = sod.sample(1.5);
    check_close("Sod star-R density", s.rho, sod.star.rho_r, 0.0);
    let s = sod.sample(-0.6); // inside the fan: u - c = xi, Riemann invariant, isentropy
    let c = s.sound_speed(gamma);
    check_close("Sod fan u - c = xi", s.u - c, -0.6, 1e-14);
    check_close("Sod fan invariant", s.u + 5.0 * c, 5.0 * (1.4f64).sqrt(), 1e-13);
    check_close("Sod fan isentropy", s.p / s.rho.powf(gamma), 1.0, 1e-13);

    // ---------------- Burgers ----------------
    let a = 1.0;
    let ts = burgers_sine_shock_time(a);
    let k2 = 2.0 * PI;
    let u0 = |x: f64| a * (k2 * x).sin();
    let n = 257;
    // small t: u ~ u0(x - t u0(x)) with O((2 pi A t)^2 A) error
    let t = 0.01 * ts;
    for i in 0..n {
        let x = i as f64 / (n - 1) as f64;
        let u = burgers_sine_velocity(a, x, t);
        check_close("Burgers small-t", u, u0(x - t * u0(x)), 2.0 * 1e-4 * a);
    }
    // pre-shock: characteristic residual and u = (x - xi)/t = u0(xi)
    for &frac in &[0.3, 0.9, 0.999] {
        let t = frac * ts;
        for i in 0..n {
            let x = -0.3 + 1.6 * i as f64 / (n - 1) as f64;
            let p = burgers_sine_point(a, x, t);
            check_close("Burgers characteristic residual", p.xi + t * u0(p.xi), x, 1e-13);
            check_close("Burgers u = u0(xi)", p.u, u0(p.xi), 1e-13);
        }
    }
    // Fubini–Bessel series at t = t_s/2
    let t = 0.5 * ts;
    let b = fubini_coefficients(a, t, 90, 512);
    for i in 0..33 {
        let x = i as f64 / 32.0 + 0.01;
        let series: f64 = b
            .iter()
            .enumerate()
            .map(|(j, bn)| bn * (k2 * (j + 1) as f64 * x).sin())
            .sum();
        check_close(
            "Burgers vs Fubini series",
            burgers_sine_velocity(a, x, t),
            series,
            1e-12,
        );
    }
    // post-shock: oddness about 1/2, bound |u| <= |A|, shock at 1/2, u = w_x
    for &frac in &[1.5, 3.0, 10.0] {
        let t = frac * ts;
        for i in 1..256 {
            let d = i as f64 / 512.0; // dyadic: 0.5 +- d exact, so oddness is exact
            let up = burgers_sine_velocity(a, 0.5 + d, t);
            let um = burgers_sine_velocity(a, 0.5 - d, t);
            assert!(
                up == -um,
                "exact::self_check: Burgers oddness at d = {d}, t = {t}: {up} vs {um}"
            );
            assert!(up.abs() <= a.abs(), "exact::self_check: Burgers |u| > A");
            // periodicity
            check_close(
                "Burgers periodicity",
                burgers_sine_velocity(a, 0.5 + d + 2.0, t),
                up,
                1e-13,
            );
        }
        assert!(burgers_sine_velocity(a, 0.5, t) == 0.0);
        assert!(burgers_sine_velocity(a, 0.5 - 1e-9, t) > 0.0 && burgers_sine_velocity(a, 0.5 + 1e-9, t) < 0.0);
        let h = 1e-5;
        for &x in &[0.1, 0.3, 0.45, 0.7] {
            let dw = (burgers_sine_potential(a, x + h, t) - burgers_sine_potential(a, x - h, t)) / (2.0 * h);
            check_close("Burgers u = dw/dx", dw, burgers_sine_velocity(a, x, t), 1e-7);
        }
    }
    // large time: sawtooth u ~ (x - round(x))/t between the shocks at 1/2 (mod 1)
    // (for A > 0; for A < 0 it is (x - 1/2)/t with shocks at 0 (mod 1)).
    // The deviation is t|u - x'/t| = |xi*| ~ |x'|/(1 + t/t_s): <= 0.04 (8% of
    // the sawtooth amplitude 0.5/t) at t = 10 t_s for |x'| < 0.4.
    for &(frac, tol) in &[(10.0, 0.04), (100.0, 0.0045)] {
        let t = frac * ts;
        for i in 0..=80 {
            let xp = -0.4 + 0.8 * i as f64 / 80.0;
            let u = burgers_sine_velocity(a, xp + 3.0, t);
            assert!(
                (t * u - xp).abs() <= tol,
                "exact::self_check: sawtooth A>0 at x' = {xp}, t = {t}: t u = {}",
                t * u
            );
            let u = burgers_sine_velocity(-a, 0.5 + xp, t);
            assert!(
                (t * u - xp).abs() <= tol,
                "exact::self_check: sawtooth A<0 at x - 1/2 = {xp}, t = {t}: t u = {}",
                t * u
            );
        }
    }
    // dust: mass conservation at t = 0.9 t_s (trapezoid rule, periodic, spectral)
    let rho0 = 1.7;
    let t = 0.9 * ts;
    let m = 20000;
    let mass: f64 = (0..m)
        .map(|i| dust_sine_density(rho0, a, i as f64 / m as f64, t))
        .sum::<f64>()
        / m as f64;
    check_close("dust mass conservation", mass, rho0, 1e-10);
    check_close(
        "dust peak density",
        dust_sine_density(rho0, a, 0.5, t),
        rho0 / (1.0 - 0.9),
        1e-12,
    );
    let cav = dust_sine_cell_average(rho0, a, t, 0.0, 1.0);
    check_close("dust cell average over the period", cav, rho0, 1e-14);
}
