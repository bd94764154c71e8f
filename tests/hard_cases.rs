//! Hard cases: the Einfeldt 1-2-0-3 near-vacuum rarefaction, Woodward & Colella's
//! interacting blast waves, the 2D Noh implosion, the 3D Sedov–Taylor blast at a pressure
//! ratio of 1e6, the Shu–Osher shock–entropy interaction and the 2D MHD blast at beta =
//! 1e-3. Each shipped scene (run/<name>) runs on 2 ranks at modest resolution; the tests
//! check that it finishes, that density and pressure stay positive, the floors used (from
//! summary.json) and the error against the exact solution (Einfeldt: exact Riemann solver;
//! Noh: analytic; Sedov: the self-similar solution) or, for Woodward–Colella and Shu–Osher,
//! against a run of this code at 8x the resolution (averaged onto the coarse cells).

mod common;
use common::exact::{sedov_self_check, ExactRiemann, RiemannState, SedovTaylor};
use common::*;
use std::path::{Path, PathBuf};

/// Runs shipped scene `name` on `ranks` ranks with `sets`; returns the folder, the last
/// output and the summary.
fn run_case(name: &str, ranks: usize, sets: &[String]) -> (tempfile::TempDir, PathBuf, serde_json::Value) {
    let dir = tmp();
    let s: Vec<&str> = sets.iter().map(|x| x.as_str()).collect();
    run_ok(ranks, &problem(name), &s, dir.path());
    let base = match name {
        "einfeldt" => "sod",
        "sedov_3d" => "sedov",
        other => other,
    };
    let last = numbered_outputs(dir.path(), base).pop().expect("no output");
    let sm = summary(dir.path());
    (dir, last, sm)
}

/// Density and pressure of the output, asserted finite and positive.
fn positive_state(f: &Path) -> (Vec<f64>, Vec<f64>) {
    let rho = field(f, "gas_density");
    let p = field(f, "gas_pressure");
    let bad = rho
        .iter()
        .zip(&p)
        .position(|(r, q)| !(r.is_finite() && q.is_finite() && *r > 0.0 && *q > 0.0));
    assert!(bad.is_none(), "{}: cell {bad:?} not positive", f.display());
    (rho, p)
}

/// Density and pressure floors applied in the run.
fn floors(sm: &serde_json::Value) -> (u64, u64) {
    let f = &sm["floors"]["gas"];
    (f[0].as_u64().unwrap(), f[1].as_u64().unwrap())
}

fn n1(n: usize) -> Vec<String> {
    vec![format!("domain.n=[{n}]")]
}

/// Averages of `fine` over groups of `k` cells (1D).
fn coarsen(fine: &[f64], k: usize) -> Vec<f64> {
    fine.chunks(k).map(|c| c.iter().sum::<f64>() / k as f64).collect()
}

#[test]
fn sedov_solution_self_check() {
    sedov_self_check();
}

/// Einfeldt 1-2-0-3 (t = 0.15): L1 of density against the exact cell averages, no floors
/// (the positivity guard of the scheme keeps the near-vacuum positive). Measured: 6.94e-3
/// (N = 200), 3.84e-3 (N = 400), ratio 1.81; no floor; minimum p 2.45e-3 (exact p* 1.89e-3).
#[test]
fn einfeldt_near_vacuum() {
    let ex = ExactRiemann::new(RiemannState::new(1.0, -2.0, 0.4), RiemannState::new(1.0, 2.0, 0.4), 1.4);
    let mut errs = vec![];
    for n in [200usize, 400] {
        let (_d, f, sm) = run_case("einfeldt", 2, &n1(n));
        assert!((time_of(&f) - 0.15).abs() < 1e-14);
        let (rho, p) = positive_state(&f);
        let dx = 1.0 / n as f64;
        let exact: Vec<f64> = (0..n)
            .map(|i| ex.cell_average_exact(0.5, 0.15, i as f64 * dx, (i + 1) as f64 * dx).rho)
            .collect();
        let e = l1(&rho, &exact);
        let pmin = p.iter().cloned().fold(f64::INFINITY, f64::min);
        println!(
            "einfeldt N={n}: {} steps, {:.3} s, floors {:?}, L1(rho) {e:.4e}, min rho {:.4e}, min p {pmin:.4e}",
            sm["steps"],
            sm["wall_s"].as_f64().unwrap(),
            floors(&sm),
            rho.iter().cloned().fold(f64::INFINITY, f64::min)
        );
        assert_eq!(floors(&sm), (0, 0), "einfeldt N={n}: floors used");
        errs.push(e);
    }
    assert!(errs[0] < 8e-3 && errs[1] < 4.5e-3, "einfeldt L1(rho) {errs:?}");
    assert!(
        errs[0] / errs[1] > 1.5,
        "einfeldt: error does not fall with N: {errs:?}"
    );
}

/// Woodward–Colella (t = 0.038) against a run at 8x the resolution (N = 3200). Measured:
/// L1(rho) 0.1145 (N = 400), 0.0531 (N = 800); peak density 5.16 / 6.04; no floors.
#[test]
fn woodward_colella_blast_waves() {
    let nref = 3200;
    let (_dr, fr, smr) = run_case("woodward_colella", 2, &n1(nref));
    let (rref, _) = positive_state(&fr);
    assert_eq!(floors(&smr), (0, 0));
    let (mut errs, mut peaks) = (vec![], vec![]);
    println!(
        "woodward_colella reference N={nref}: {} steps, {:.2} s, floors {:?}",
        smr["steps"],
        smr["wall_s"].as_f64().unwrap(),
        floors(&smr)
    );
    for n in [400usize, 800] {
        let (_d, f, sm) = run_case("woodward_colella", 2, &n1(n));
        let (rho, _) = positive_state(&f);
        let e = l1(&rho, &coarsen(&rref, nref / n));
        let peak = rho.iter().cloned().fold(0.0, f64::max);
        println!(
            "woodward_colella N={n}: {} steps, {:.3} s, floors {:?}, L1(rho) vs N={nref} {e:.4e}, peak rho {peak:.3}",
            sm["steps"],
            sm["wall_s"].as_f64().unwrap(),
            floors(&sm)
        );
        assert_eq!(floors(&sm), (0, 0), "woodward_colella N={n}: floors used");
        errs.push(e);
        peaks.push(peak);
    }
    assert!(errs[0] < 0.135 && errs[1] < 0.065, "woodward_colella L1(rho) {errs:?}");
    assert!(
        errs[0] / errs[1] > 1.7,
        "woodward_colella: error does not fall with N: {errs:?}"
    );
    assert!(
        peaks[1] > 5.5 && peaks[1] < 6.6,
        "woodward_colella: density spike {peaks:?}"
    );
}

/// Shu–Osher (t = 1.8) against a run at 8x the resolution (N = 3200). Measured: L1(rho)
/// 6.73e-2 (N = 400), 2.51e-2 (N = 800); no floors.
#[test]
fn shu_osher_shock_entropy() {
    let nref = 3200;
    let (_dr, fr, smr) = run_case("shu_osher", 2, &n1(nref));
    let (rref, _) = positive_state(&fr);
    assert_eq!(floors(&smr), (0, 0));
    let mut errs = vec![];
    println!(
        "shu_osher reference N={nref}: {} steps, {:.2} s, floors {:?}",
        smr["steps"],
        smr["wall_s"].as_f64().unwrap(),
        floors(&smr)
    );
    for n in [400usize, 800] {
        let (_d, f, sm) = run_case("shu_osher", 2, &n1(n));
        let (rho, _) = positive_state(&f);
        let e = l1(&rho, &coarsen(&rref, nref / n));
        println!(
            "shu_osher N={n}: {} steps, {:.3} s, floors {:?}, L1(rho) vs N={nref} {e:.4e}",
            sm["steps"],
            sm["wall_s"].as_f64().unwrap(),
            floors(&sm)
        );
        assert_eq!(floors(&sm), (0, 0), "shu_osher N={n}: floors used");
        errs.push(e);
    }
    assert!(errs[0] < 0.08 && errs[1] < 0.03, "shu_osher L1(rho) {errs:?}");
    assert!(
        errs[0] / errs[1] > 2.0,
        "shu_osher: error does not fall with N: {errs:?}"
    );
}

/// Noh's figures of a 2D output on [0,1]^2 at t = 0.6: L1 of density against the exact
/// solution within r < 0.5 (the region the zero-gradient outer faces have not reached), the
/// mean density of the plateau 0.05 < r < 0.15 and the shock radius (outermost radius where
/// the density binned in rings of one cell exceeds the mean of the post-shock 16 and the
/// pre-shock 1 + t/r).
fn noh_figures(rho: &[f64], n: usize) -> (f64, f64, f64) {
    let (t, dx) = (0.6, 1.0 / n as f64);
    let (mut e, mut ne, mut pl, mut np) = (0.0, 0, 0.0, 0);
    let nb = n / 2;
    let mut bins = vec![(0.0, 0usize); nb];
    for j in 0..n {
        for i in 0..n {
            let (x, y) = ((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx);
            let r = x.hypot(y);
            let d = rho[j * n + i];
            if r < 0.5 {
                let ex = if r < t / 3.0 { 16.0 } else { 1.0 + t / r };
                e += (d - ex).abs();
                ne += 1;
            }
            if r > 0.05 && r < 0.15 {
                pl += d;
                np += 1;
            }
            let b = (r / dx) as usize;
            if b < nb {
                bins[b].0 += d;
                bins[b].1 += 1;
            }
        }
    }
    let mut rs = 0.0;
    for (b, &(s, c)) in bins.iter().enumerate() {
        let r = (b as f64 + 0.5) * dx;
        if c > 0 && s / c as f64 > 0.5 * (16.0 + 1.0 + t / r) {
            rs = r;
        }
    }
    (e / ne as f64, pl / np as f64, rs)
}

/// Noh in 2D (t = 0.6, shock at r = 0.2, plateau rho = 16). Measured at 100^2 / 200^2: L1
/// 0.378 / 0.267, plateau 14.92 / 15.29, shock radius 0.2050 / 0.2025, pressure floors in
/// 3.90% / 2.57% of the cell updates (no density floor).
#[test]
fn noh_implosion_2d() {
    for n in [100usize, 200] {
        let (_d, f, sm) = run_case("noh", 2, &[format!("domain.n=[{n},{n}]")]);
        let (rho, _) = positive_state(&f);
        let (e, pl, rs) = noh_figures(&rho, n);
        let fl = floors(&sm);
        let share = fl.1 as f64 / (sm["steps"].as_f64().unwrap() * (n * n) as f64);
        println!("noh {n}^2: {} steps, {:.3} s, floors {fl:?} ({:.2}% of cell updates), L1(rho, r<0.5) {e:.4}, plateau {pl:.3}, shock radius {rs:.4}", sm["steps"], sm["wall_s"].as_f64().unwrap(), 100.0 * share);
        assert_eq!(fl.0, 0, "noh {n}^2: density floors");
        let (emax, plmin, smax, rlo, rhi) = if n == 100 {
            (0.45, 14.5, 0.047, 0.19, 0.215)
        } else {
            (0.32, 14.9, 0.032, 0.19, 0.21)
        };
        assert!(e < emax, "noh {n}^2: L1(rho) {e}");
        assert!(pl > plmin && pl < 16.3, "noh {n}^2: plateau density {pl}");
        assert!(rs > rlo && rs < rhi, "noh {n}^2: shock radius {rs}");
        assert!(
            share < smax,
            "noh {n}^2: pressure floors in {:.2}% of the cell updates",
            100.0 * share
        );
    }
    // The same bits on 1 and 2 ranks (one and two blocks) and on 4 blocks.
    let (_a, fa, _) = run_case("noh", 1, &["domain.n=[64,64]".into()]);
    let (_b, fb, _) = run_case("noh", 2, &["domain.n=[64,64]".into()]);
    let (_c, fc, _) = run_case("noh", 2, &["domain.n=[64,64]".into(), "domain.blocks=[2,2]".into()]);
    assert_bitwise(&fa, &fb, "noh 64^2: 1 vs 2 ranks");
    assert_bitwise(&fa, &fc, "noh 64^2: 1 rank vs 2 ranks with 4 blocks");
}

/// Sedov–Taylor in 3D at a pressure ratio of 1e6 (t = 0.05): L1 of density against the
/// self-similar solution (cell averages from 4^3 points per cell) and the shock radius
/// (outermost radius where the density binned in shells of one cell exceeds the mean of
/// its peak and the ambient density). Measured at 32^3 / 64^3: L1 7.81e-2 / 5.49e-2 (ratio
/// 1.42), shock radius +3.43% / +1.18% of the exact 0.3475; no floors.
#[test]
fn sedov_3d_pressure_ratio_1e6() {
    let st = SedovTaylor::new(5.0 / 3.0, 3);
    let t = 0.05;
    let r_exact = st.shock_radius(1.0, 1.0, t);
    let mut errs = vec![];
    for n in [32usize, 64] {
        let (_d, f, sm) = run_case("sedov_3d", 2, &[format!("domain.n=[{n},{n},{n}]")]);
        let (rho, _) = positive_state(&f);
        let dx = 1.0 / n as f64;
        let ns = 4;
        let mut e = 0.0;
        let nb = n;
        let mut bins = vec![(0.0, 0usize); nb];
        for k in 0..n {
            for j in 0..n {
                for i in 0..n {
                    let c = [i, j, k].map(|q| -0.5 + (q as f64 + 0.5) * dx);
                    let mut avg = 0.0;
                    for a in 0..ns * ns * ns {
                        let o =
                            [a % ns, (a / ns) % ns, a / (ns * ns)].map(|q| ((q as f64 + 0.5) / ns as f64 - 0.5) * dx);
                        let r = ((c[0] + o[0]).powi(2) + (c[1] + o[1]).powi(2) + (c[2] + o[2]).powi(2)).sqrt();
                        avg += st.state(1.0, 1.0, t, r)[0];
                    }
                    avg /= (ns * ns * ns) as f64;
                    let d = rho[(k * n + j) * n + i];
                    e += (d - avg).abs();
                    let r = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
                    let b = (r / dx) as usize;
                    if b < nb {
                        bins[b].0 += d;
                        bins[b].1 += 1;
                    }
                }
            }
        }
        e /= (n * n * n) as f64;
        let prof: Vec<f64> = bins
            .iter()
            .map(|&(s, c)| if c > 0 { s / c as f64 } else { 0.0 })
            .collect();
        let peak = prof.iter().cloned().fold(0.0, f64::max);
        let rs = prof
            .iter()
            .enumerate()
            .filter(|(_, &v)| v > 0.5 * (peak + 1.0))
            .map(|(b, _)| (b as f64 + 0.5) * dx)
            .fold(0.0, f64::max);
        println!("sedov_3d {n}^3: {} steps, {:.3} s, floors {:?}, L1(rho) {e:.4e}, shock radius {rs:.4} (exact {r_exact:.4}, {:+.2}%), peak of the shell profile {peak:.3}", sm["steps"], sm["wall_s"].as_f64().unwrap(), floors(&sm), 100.0 * (rs / r_exact - 1.0));
        assert_eq!(floors(&sm), (0, 0), "sedov_3d {n}^3: floors used");
        let (emax, rmax) = if n == 32 { (0.095, 0.05) } else { (0.066, 0.025) };
        assert!(e < emax, "sedov_3d {n}^3: L1(rho) {e}");
        assert!(
            (rs / r_exact - 1.0).abs() < rmax,
            "sedov_3d {n}^3: shock radius {rs} against {r_exact}"
        );
        errs.push(e);
    }
    assert!(
        errs[0] / errs[1] > 1.25,
        "sedov_3d: error does not fall with N: {errs:?}"
    );
}

/// The 2D MHD blast at beta = 1e-3 (t = 0.05) at 100 x 150: positive, pressure floors in
/// 1.91% of the cell updates (measured), no density floor.
#[test]
fn mhd_blast_low_beta() {
    let n = [100usize, 150];
    let (_d, f, sm) = run_case("mhd_blast", 2, &[format!("domain.n=[{},{}]", n[0], n[1])]);
    let (rho, p) = positive_state(&f);
    let fl = floors(&sm);
    let share = fl.1 as f64 / (sm["steps"].as_f64().unwrap() * (n[0] * n[1]) as f64);
    println!(
        "mhd_blast {}x{}: {} steps, {:.3} s, floors {fl:?} ({:.2}% of cell updates), min rho {:.3e}, min p {:.3e}",
        n[0],
        n[1],
        sm["steps"],
        sm["wall_s"].as_f64().unwrap(),
        100.0 * share,
        rho.iter().cloned().fold(f64::INFINITY, f64::min),
        p.iter().cloned().fold(f64::INFINITY, f64::min)
    );
    assert_eq!(fl.0, 0, "mhd_blast: density floors");
    assert!(
        share < 0.023,
        "mhd_blast: pressure floors in {:.2}% of the cell updates",
        100.0 * share
    );
}
