//! The unsplit HLLD step of two and three dimensions (`mhd.flux = "hlld"`, VL2 with upwind
//! corner EMFs): oblique linear waves and the circularly polarized Alfvén wave converge at
//! second order; the Orszag–Tang vortex at 256^2 (where split HLLD sweeps lost the pressure)
//! runs through without floors and lands closer to a finer RTVD run than RTVD at the same
//! resolution; the field loop keeps div B and returns with the RTVD scheme's magnetic
//! energy; the low-beta blast in 2D and 3D; the same bits on any rank count and layout,
//! with particles too.

mod common;
use common::*;
use std::path::Path;

const HLLD: &str = "mhd.flux=\"hlld\"";
const CFL: &str = "time.cfl=0.4";

/// The primitive fields of a state, for error norms.
const STATE: [&str; 8] = [
    "gas_density",
    "gas_velocity_x",
    "gas_velocity_y",
    "gas_velocity_z",
    "gas_pressure",
    "magnetic_field_x",
    "magnetic_field_y",
    "magnetic_field_z",
];

/// Root of the summed squares of the L1 errors of the state fields of `f1` against `f0`.
fn state_error(f1: &Path, f0: &Path) -> f64 {
    STATE
        .iter()
        .map(|q| l1(&field(f1, q), &field(f0, q)).powi(2))
        .sum::<f64>()
        .sqrt()
}

fn square_2d(n: usize) -> Vec<String> {
    vec![
        format!("domain.n=[{n},{n}]"),
        "domain.lo=[0.0,0.0]".into(),
        "domain.hi=[1.0,1.0]".into(),
        "domain.boundary=[\"periodic\",\"periodic\"]".into(),
        HLLD.into(),
        CFL.into(),
    ]
}

fn refs(v: &[String]) -> Vec<&str> {
    v.iter().map(|s| s.as_str()).collect()
}

fn orders(errs: &[f64]) -> Vec<f64> {
    errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

/// Linear waves along the diagonal of the unit square (amplitude 1e-6, one period) and the
/// travelling circularly polarized Alfvén wave (b_perp = 0.1), against their initial states:
/// second order from 32^2 (16^2 for the Alfvén wave) to 256^2 (128^2), div B at round-off.
#[test]
fn waves_converge_at_second_order() {
    let s2 = std::f64::consts::SQRT_2;
    let cases: [(&str, &str, f64, &[usize]); 5] = [
        ("mhd_linear_wave", "fast", 0.5 / s2, &[32, 64, 128, 256]),
        ("mhd_linear_wave", "alfven", 1.0 / s2, &[32, 64, 128, 256]),
        ("mhd_linear_wave", "slow", 2.0 / s2, &[32, 64, 128, 256]),
        ("mhd_linear_wave", "entropy", 1.0 / s2, &[32, 64, 128, 256]),
        ("cpaw", "", 1.0 / s2, &[16, 32, 64, 128]),
    ];
    for (scene, wave, period, ns) in cases {
        let mut errs = vec![];
        for &n in ns {
            let dir = tmp();
            let mut sets = square_2d(n);
            if !wave.is_empty() {
                sets.push(format!("problem.wave=\"{wave}\""));
            }
            sets.push(format!("time.t_end={period}"));
            run_ok(2, &problem(scene), &refs(&sets), dir.path());
            let div = summary(dir.path())["max_div_b"].as_f64().unwrap();
            assert!(div < 1e-13, "{scene} {wave} {n}^2: |div B| dx/|B| = {div:e}");
            errs.push(state_error(
                &out_file(dir.path(), scene, 1),
                &out_file(dir.path(), scene, 0),
            ));
        }
        let o = orders(&errs);
        let e: Vec<String> = errs.iter().map(|x| format!("{x:.3e}")).collect();
        println!("unsplit hlld {scene} {wave}: N {ns:?} errors {e:?}, orders {o:.2?}");
        // The Alfvén wave at 16^2 (11 cells per wavelength) is not yet in the asymptotic
        // range (order 1.59 to 32^2; the RTVD scheme 1.78).
        let skip = usize::from(scene == "cpaw");
        assert!(o.iter().skip(skip).all(|&x| x > 1.8), "{scene} {wave}: orders {o:?}");
    }
}

/// The density of the last output of an Orszag–Tang run at `n`^2 with `sets`.
fn orszag_tang(n: usize, ranks: usize, sets: &[&str]) -> (Vec<f64>, serde_json::Value) {
    let dir = tmp();
    let nn = format!("domain.n=[{n},{n}]");
    let mut s = vec![nn.as_str(), "output.dt=1.0"];
    s.extend_from_slice(sets);
    run_ok(ranks, &problem("orszag_tang"), &s, dir.path());
    (
        field(&out_file(dir.path(), "orszag_tang", 1), "gas_density"),
        summary(dir.path()),
    )
}

/// Averages of a square `n` x `n` field over 2 x 2 cells.
fn coarsen2(a: &[f64], n: usize) -> Vec<f64> {
    let m = n / 2;
    let mut out = vec![0.0; m * m];
    for j in 0..m {
        for i in 0..m {
            out[j * m + i] = 0.25
                * (a[2 * j * n + 2 * i]
                    + a[2 * j * n + 2 * i + 1]
                    + a[(2 * j + 1) * n + 2 * i]
                    + a[(2 * j + 1) * n + 2 * i + 1]);
        }
    }
    out
}

/// The Orszag–Tang vortex to t = 0.5. At 256^2 (where split HLLD sweeps drove the pressure
/// negative at t = 0.41): no floors, no redone steps, total energy conserved, div B at
/// round-off, the density in the vortex's range. At 128^2 it is closer to an RTVD run at
/// 256^2 (an independent scheme, twice the resolution) than RTVD at 128^2 is: measured
/// L1(rho) 3.55e-3 against 5.59e-3. And the same bits on 1, 2 and 4 ranks at 64^2.
#[test]
fn orszag_tang_runs_through_and_is_more_accurate_than_rtvd() {
    let (_r256, sm) = orszag_tang(256, 2, &[HLLD, CFL]);
    println!(
        "orszag_tang 256^2 unsplit hlld: {} steps, {:.2} s",
        sm["steps"],
        sm["wall_s"].as_f64().unwrap()
    );
    assert_eq!(sm["floors"]["gas"], serde_json::json!([0, 0]), "{sm}");
    assert_eq!(sm["retries"].as_u64(), Some(0), "{sm}");
    assert!(sm["energy_rel_change"].as_f64().unwrap().abs() < 1e-13, "{sm}");
    assert!(sm["max_div_b"].as_f64().unwrap() < 1e-12, "{sm}");
    let (lo, hi) = _r256
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
    println!("  density {lo:.4} .. {hi:.4}");
    assert!(lo > 0.07 && hi > 0.45 && hi < 0.55, "density range {lo} .. {hi}");

    let (h128, _) = orszag_tang(128, 2, &[HLLD, CFL]);
    let (r128, _) = orszag_tang(128, 2, &[]);
    let (r256, _) = orszag_tang(256, 2, &[]);
    let reference = coarsen2(&r256, 256);
    let (eh, er) = (l1(&h128, &reference), l1(&r128, &reference));
    println!("orszag_tang 128^2 against rtvd 256^2: L1(rho) hlld {eh:.3e}, rtvd {er:.3e}");
    assert!(eh < 0.8 * er, "hlld {eh:e} against rtvd {er:e}");

    let mut first: Option<Vec<f64>> = None;
    for (ranks, blocks) in [(1, "[1,1]"), (2, "[2,1]"), (4, "[2,2]"), (4, "[4,4]")] {
        let b = format!("domain.blocks={blocks}");
        let (rho, sm) = orszag_tang(64, ranks, &[HLLD, CFL, &b]);
        assert_eq!(sm["floors"]["gas"], serde_json::json!([0, 0]), "{sm}");
        match &first {
            None => first = Some(rho),
            Some(r0) => assert!(
                r0.iter().zip(&rho).all(|(a, b)| a.to_bits() == b.to_bits()),
                "orszag_tang 64^2: 1 rank vs {ranks} ranks {blocks} differ"
            ),
        }
    }
}

/// The field loop (Gardiner & Stone 2005) after one crossing: div B at round-off, total
/// energy conserved, the same bits on 1, 2 and 4 ranks and four layouts, and the magnetic
/// energy kept as the RTVD scheme keeps it (0.652 of the initial at 64 x 32 and 0.840 at
/// 128 x 64; RTVD 0.660 and 0.841: the field's advection is upwinded alike).
#[test]
fn field_loop_keeps_div_b_and_its_energy() {
    let eb = |f: &Path| -> f64 {
        let (bx, by) = (field(f, "magnetic_field_x"), field(f, "magnetic_field_y"));
        bx.iter().zip(&by).map(|(a, b)| a * a + b * b).sum::<f64>()
    };
    let mut first: Option<(Vec<std::path::PathBuf>, tempfile::TempDir)> = None;
    for (ranks, blocks) in [(1, "[1,1]"), (2, "[2,1]"), (2, "[2,2]"), (4, "[4,2]")] {
        let dir = tmp();
        let b = format!("domain.blocks={blocks}");
        run_ok(
            ranks,
            &problem("field_loop"),
            &["domain.n=[64,32]", "output.dt=0.5", HLLD, CFL, &b],
            dir.path(),
        );
        let sm = summary(dir.path());
        let div = sm["max_div_b"].as_f64().unwrap();
        assert!(div < 1e-12, "{ranks} ranks {blocks}: |div B| dx/|B| = {div:e}");
        assert!(sm["energy_rel_change"].as_f64().unwrap().abs() < 1e-13, "{sm}");
        let files = numbered_outputs(dir.path(), "field_loop");
        match &first {
            None => {
                let q = eb(&files[2]) / eb(&files[0]);
                println!("field loop 64x32 unsplit hlld: magnetic energy after one crossing {q:.4} of the initial");
                assert!(q > 0.62 && q < 0.7, "magnetic energy ratio {q}");
                first = Some((files, dir));
            }
            Some((f0, _)) => {
                for (a, b) in f0.iter().zip(&files) {
                    assert_bitwise(a, b, &format!("field loop: 1 rank vs {ranks} ranks {blocks}"));
                }
            }
        }
    }
    let dir = tmp();
    run_ok(2, &problem("field_loop"), &["output.dt=1.0", HLLD, CFL], dir.path());
    let files = numbered_outputs(dir.path(), "field_loop");
    let q = eb(&files[1]) / eb(&files[0]);
    println!("field loop 128x64 unsplit hlld: magnetic energy after one crossing {q:.4}");
    assert!(q > 0.82, "magnetic energy ratio at 128x64 {q}");
}

/// The blast in a field of plasma beta 1e-3, 2D at 100 x 150 to t = 0.05 and 3D at 32^3 to
/// t = 0.03: mass conserved, div B at round-off, point-symmetric to round-off (1e-12 of
/// each field's largest value, of the magnetic pressure for the thermal pressure: the HLLD
/// flux's arithmetic is not mirror-exact), pressure
/// floors in under 0.5% of the cell updates (measured 0.084% in 2D and 0.23% in 3D; the
/// RTVD scheme 1.97% and 1.65%), the same bits on 1, 2 and 4 ranks.
#[test]
fn low_beta_blast() {
    let three_d = [
        "domain.n=[32,32,32]",
        "domain.lo=[-0.5,-0.5,-0.5]",
        "domain.hi=[0.5,0.5,0.5]",
        "domain.boundary=[\"periodic\",\"periodic\",\"periodic\"]",
        "time.t_end=0.03",
        "output.dt=0.03",
    ];
    let two_d = ["domain.n=[100,150]", "output.dt=0.05"];
    for (label, sets, cells, layouts) in [
        (
            "2D",
            &two_d[..],
            100 * 150,
            &[(1, "[1,1]"), (2, "[2,1]"), (4, "[2,2]")][..],
        ),
        (
            "3D",
            &three_d[..],
            32 * 32 * 32,
            &[(1, "[1,1,1]"), (2, "[1,1,2]"), (4, "[2,2,1]")][..],
        ),
    ] {
        let mut first: Option<(std::path::PathBuf, tempfile::TempDir)> = None;
        for &(ranks, blocks) in layouts {
            let dir = tmp();
            let b = format!("domain.blocks={blocks}");
            let mut s = sets.to_vec();
            s.extend([HLLD, CFL, &b]);
            run_ok(ranks, &problem("mhd_blast"), &s, dir.path());
            let sm = summary(dir.path());
            assert!(sm["mass_rel_change"].as_f64().unwrap().abs() < 1e-14, "{sm}");
            assert!(sm["max_div_b"].as_f64().unwrap() < 1e-12, "{sm}");
            assert_eq!(sm["floors"]["gas"][0].as_u64(), Some(0), "density floors: {sm}");
            let share = sm["floors"]["gas"][1].as_f64().unwrap() / (cells as f64 * sm["steps"].as_f64().unwrap());
            assert!(
                share < 0.005,
                "{label}: pressure floors in {:.3}% of the cell updates",
                100.0 * share
            );
            let last = numbered_outputs(dir.path(), "mhd_blast").last().unwrap().clone();
            match &first {
                None => {
                    println!(
                        "mhd_blast {label} unsplit hlld: pressure floors in {:.3}% of the cell updates",
                        100.0 * share
                    );
                    // The thermal pressure is the small difference of energies of the size of
                    // the magnetic pressure: its round-off is measured against that.
                    let bx = field(&last, "magnetic_field_x");
                    let pb = bx.iter().fold(0.0f64, |m, x| m.max(0.5 * x * x));
                    for q in STATE {
                        let a = field(&last, q);
                        let sign = if q.contains("velocity") { -1.0 } else { 1.0 };
                        let mut big = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                        if q == "gas_pressure" {
                            big = big.max(pb);
                        }
                        let worst = a
                            .iter()
                            .zip(a.iter().rev())
                            .map(|(x, y)| (x - sign * y).abs())
                            .fold(0.0, f64::max);
                        assert!(
                            worst <= 1e-12 * big,
                            "{label} {q} not point-symmetric: {worst:e} of {big:e}"
                        );
                    }
                    let rho = field(&last, "gas_density");
                    assert!(rho.iter().all(|&r| r > 0.1 && r < 10.0), "density out of range");
                    first = Some((last, dir));
                }
                Some((f0, _)) => assert_bitwise(
                    f0,
                    &last,
                    &format!("mhd_blast {label}: 1 rank vs {ranks} ranks {blocks}"),
                ),
            }
        }
    }
}

/// Dust particles with drag and back-reaction in the Orszag–Tang vortex with the unsplit
/// step: the same fields and particles on 1, 2 and 4 ranks, none lost, momentum conserved.
#[test]
fn particles_in_the_unsplit_vortex() {
    use common::particles::{assert_parts_bitwise, read_parts, write_file};
    let scene = std::fs::read_to_string(problem("orszag_tang")).unwrap()
        + r#"
[particles]
kernel = "cic"
drag = "epstein"
grain_size = 0.01
grain_density = 1.0
backreaction = true

[particles.init]
kind = "random"
count = 2000
velocity_spread = 0.3
mass = 1e-5
seed = 5
"#;
    let d = tmp();
    let f = write_file(d.path(), "scene.toml", &scene);
    let mut first: Option<(std::path::PathBuf, tempfile::TempDir)> = None;
    for (ranks, blocks) in [(1, "[1,1]"), (2, "[2,1]"), (4, "[2,2]")] {
        let dir = tmp();
        let b = format!("domain.blocks={blocks}");
        run_ok(
            ranks,
            &f,
            &["domain.n=[64,64]", "time.t_end=0.2", "output.dt=1.0", HLLD, CFL, &b],
            dir.path(),
        );
        let sm = summary(dir.path());
        assert!(sm["max_div_b"].as_f64().unwrap() < 1e-12, "{sm}");
        assert_eq!(sm["particles_lost"].as_u64(), Some(0), "{sm}");
        assert!(sm["momentum_abs_change"].as_f64().unwrap() < 1e-13, "{sm}");
        let last = out_file(dir.path(), "orszag_tang", 1);
        match &first {
            None => first = Some((last, dir)),
            Some((f0, _)) => {
                assert_bitwise(
                    f0,
                    &last,
                    &format!("unsplit OT with particles: 1 rank vs {ranks} ranks {blocks}"),
                );
                assert_parts_bitwise(&read_parts(f0), &read_parts(&last), &format!("{ranks} ranks {blocks}"));
            }
        }
    }
}
