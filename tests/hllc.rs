//! The HLLC sweeps of the gas fluids (`scheme.flux = "hllc"`) against exact solutions and
//! against Athena++ measured side by side: Sod's tube, an isolated contact, a smooth sound
//! wave (adiabatic and isothermal) and the 3D Sedov–Taylor blast of the speed-at-error study.

mod common;
use common::exact::{ExactRiemann, RiemannState, SedovTaylor};
use common::*;
use std::path::Path;

const HLLC: &str = "scheme.flux=\"hllc\"";

/// L1 of the density against the exact cell averages of Sod's tube (the set-up of
/// `piernik-study`'s sod case: [-0.5, 0.5], t = 0.25, CFL 0.8) at `n` cells with `sets`.
fn sod_l1(n: usize, sets: &[&str]) -> f64 {
    let dir = tmp();
    let ns = format!("domain.n=[{n}]");
    let mut s = vec![
        ns.as_str(),
        "domain.lo=[-0.5]",
        "domain.hi=[0.5]",
        "time.t_end=0.25",
        "output.dt=1e9",
    ];
    s.extend_from_slice(sets);
    run_ok(2, &problem("sod"), &s, dir.path());
    let f = out_file(dir.path(), "sod", 1);
    let rho = field(&f, "gas_density");
    let ex = ExactRiemann::new(
        RiemannState::new(1.0, 0.0, 1.0),
        RiemannState::new(0.125, 0.0, 0.1),
        1.4,
    );
    let dx = 1.0 / n as f64;
    let t = time_of(&f);
    assert!((t - 0.25).abs() < 1e-14);
    let exact: Vec<f64> = (0..n)
        .map(|i| {
            ex.cell_average_exact(0.0, t, -0.5 + i as f64 * dx, -0.5 + (i + 1) as f64 * dx)
                .rho
        })
        .collect();
    l1(&rho, &exact)
}

/// Athena++'s L1 on the sod case at `n` cells, from its table measured side by side
/// (docs/peers/athena_sod.csv, `ci/peer-athena-sod`).
fn athena_sod_l1(n: usize) -> f64 {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/peers/athena_sod.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| l.split(',').collect::<Vec<_>>())
        .find(|f| f[0] == n.to_string())
        .map(|f| f[3].parse().unwrap())
        .unwrap_or_else(|| panic!("no N = {n} in {}", path.display()))
}

/// At equal N the HLLC sweeps reach Athena++'s error on Sod (VL2, PLM, HLLC) or below it:
/// measured 1.56e-3 (monotonised central, the default limiter with HLLC; the shipped Sod
/// scene names van Leer) and 1.73e-3 (van Leer) at N = 256 against Athena++'s 1.84e-3;
/// RTVD: 2.97e-3.
#[test]
fn sod_at_athena_error_or_below() {
    let ath = athena_sod_l1(256);
    const MC: &str = "scheme.limiter=\"moncen\"";
    let e = sod_l1(256, &[HLLC, MC]);
    let evl = sod_l1(256, &[HLLC]);
    let e512 = sod_l1(512, &[HLLC, MC]);
    println!("sod N=256: hllc {e:.4e} (vanleer {evl:.4e}), Athena++ {ath:.4e}; N=512 hllc {e512:.4e}");
    assert!(e <= ath, "hllc at N = 256: {e:e} above Athena++'s {ath:e}");
    assert!(
        evl <= 1.05 * ath,
        "hllc-vanleer at N = 256: {evl:e} not within 5% of Athena++'s {ath:e}"
    );
    assert!(e / e512 > 1.5, "the error does not fall with N: {e:e} -> {e512:e}");
    assert!(e512 <= athena_sod_l1(512), "hllc at N = 512: {e512:e}");
}

/// An isolated contact at rest (density 1 | 0.125, pressure 1, at rest) stays exactly where
/// it is with HLLC: the flux of every face is the pressure alone. RTVD's relaxation smears
/// it (shown for contrast).
#[test]
fn a_contact_at_rest_stays_sharp() {
    let sets = ["domain.n=[64]", "problem.p_r=1.0", "time.t_end=0.5", "output.dt=1e9"];
    let run = |flux: &[&str]| {
        let dir = tmp();
        let mut s = sets.to_vec();
        s.extend_from_slice(flux);
        run_ok(2, &problem("sod"), &s, dir.path());
        field(&out_file(dir.path(), "sod", 1), "gas_density")
    };
    let rho = run(&[HLLC]);
    for (i, r) in rho.iter().enumerate() {
        let exact = if i < 32 { 1.0 } else { 0.125 };
        assert!((r - exact).abs() < 1e-13, "hllc: cell {i}: {r} against {exact}");
    }
    let smeared = run(&[]).iter().filter(|&&r| r > 0.126 && r < 0.999).count();
    println!("contact at rest, t = 0.5: hllc exact, rtvd {smeared} cells in between");
    assert!(smeared > 2, "rtvd: {smeared} cells in the contact");
}

/// The smooth sound wave after one crossing of the periodic box: second order with HLLC,
/// adiabatic and isothermal.
#[test]
fn sound_wave_second_order() {
    for gas in ["", r#"fluids.gas={kind="isothermal",sound_speed=1.0}"#] {
        let mut e = vec![];
        for n in [64usize, 128, 256] {
            let dir = tmp();
            let ns = format!("domain.n=[{n}]");
            let mut s = vec![ns.as_str(), "output.dt=1e9", HLLC, "scheme.limiter=\"vanleer\""];
            if !gas.is_empty() {
                s.push(gas);
            }
            run_ok(2, &problem("sound_wave"), &s, dir.path());
            let a = field(&out_file(dir.path(), "sound_wave", 0), "gas_density");
            let b = field(&out_file(dir.path(), "sound_wave", 1), "gas_density");
            e.push(l1(&a, &b));
        }
        let order = (e[0] / e[2]).log2() / 2.0;
        println!(
            "sound wave {}: L1 {e:?}, order {order:.3}",
            if gas.is_empty() { "adiabatic" } else { "isothermal" }
        );
        assert!(order > 1.9, "order {order} (errors {e:?})");
        assert!(e[0] < 1e-8, "L1 at N = 64: {}", e[0]);
    }
}

/// The 3D blast of the speed-at-error study (`piernik-study --cases sedov_3d`: E = 1 in the
/// cells within 3.5 cells of the centre, rho = 1, p = 1e-5, gamma 5/3, t = 0.05): L1 of the
/// density against the self-similar solution averaged over 4^3 points per cell, at or below
/// Athena++'s (VL2, PLM, HLLC, CFL 0.4; 5.01e-2 at 32^3, 3.70e-2 at 64^3, measured on this
/// host with ed4d1e3e). Measured: 4.58e-2 and 3.42e-2; RTVD 7.79e-2 and 5.46e-2.
#[test]
fn sedov_3d_at_athena_error_or_below() {
    let st = SedovTaylor::new(5.0 / 3.0, 3);
    let text = std::fs::read_to_string(problem("sedov_3d")).unwrap();
    let dir0 = tmp();
    let file = dir0.path().join("sedov_p0.toml");
    std::fs::write(&file, text.replace("pressure_ratio = 1e6", "p0 = 1e-5")).unwrap();
    for (n, athena) in [(32usize, 5.01e-2), (64, 3.70e-2)] {
        let dir = tmp();
        let ns = format!("domain.n=[{n},{n},{n}]");
        run_ok(2, &file, &[ns.as_str(), "output.dt=1e9", HLLC], dir.path());
        let f = out_file(dir.path(), "sedov", 1);
        let (t, rho) = (time_of(&f), field(&f, "gas_density"));
        let dx = 1.0 / n as f64;
        let s = 4;
        let mut e = 0.0;
        for (c, r) in rho.iter().enumerate() {
            let ijk = [c % n, (c / n) % n, c / (n * n)];
            let mut avg = 0.0;
            for q in 0..s * s * s {
                let o = [q % s, (q / s) % s, q / (s * s)];
                let r2: f64 = (0..3)
                    .map(|d| (-0.5 + (ijk[d] as f64 + (o[d] as f64 + 0.5) / s as f64) * dx).powi(2))
                    .sum();
                avg += st.state(1.0, 1.0, t, r2.sqrt())[0];
            }
            e += (r - avg / (s * s * s) as f64).abs();
        }
        e /= (n * n * n) as f64;
        println!("sedov_3d p0 = 1e-5, {n}^3, hllc: L1(rho) {e:.4e} (Athena++ {athena:.3e})");
        assert!(e <= athena, "{n}^3: L1 {e:e} above Athena++'s {athena:e}");
    }
}
