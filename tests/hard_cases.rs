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
    run_flux(name, ranks, sets, "rtvd")
}

/// [`run_case`] with the gas sweeps' flux `flux` (`scheme.flux`).
fn run_flux(name: &str, ranks: usize, sets: &[String], flux: &str) -> (tempfile::TempDir, PathBuf, serde_json::Value) {
    let dir = tmp();
    let fs = format!("scheme.flux=\"{flux}\"");
    let mut s: Vec<&str> = sets.iter().map(|x| x.as_str()).collect();
    s.push(&fs);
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
/// HLLC: 2.53e-3 / 1.89e-3, minimum p 3.00e-3 at N = 400; its rarefactions are sharper, so
/// what is left is the error of the near-vacuum centre, which falls more slowly (ratio 1.34).
#[test]
fn einfeldt_near_vacuum() {
    einfeldt("rtvd", [8e-3, 4.5e-3], 1.5);
}

#[test]
fn einfeldt_near_vacuum_hllc() {
    einfeldt("hllc", [3e-3, 2.2e-3], 1.3);
}

/// At N = 200 and 400 with `flux`: the largest L1 errors and the least ratio of the two.
fn einfeldt(flux: &str, emax: [f64; 2], ratio: f64) {
    let ex = ExactRiemann::new(RiemannState::new(1.0, -2.0, 0.4), RiemannState::new(1.0, 2.0, 0.4), 1.4);
    let mut errs = vec![];
    for n in [200usize, 400] {
        let (_d, f, sm) = run_flux("einfeldt", 2, &n1(n), flux);
        assert!((time_of(&f) - 0.15).abs() < 1e-14);
        let (rho, p) = positive_state(&f);
        let dx = 1.0 / n as f64;
        let exact: Vec<f64> = (0..n)
            .map(|i| ex.cell_average_exact(0.5, 0.15, i as f64 * dx, (i + 1) as f64 * dx).rho)
            .collect();
        let e = l1(&rho, &exact);
        let pmin = p.iter().cloned().fold(f64::INFINITY, f64::min);
        println!(
            "einfeldt {flux} N={n}: {} steps, {:.3} s, floors {:?}, L1(rho) {e:.4e}, min rho {:.4e}, min p {pmin:.4e}",
            sm["steps"],
            sm["wall_s"].as_f64().unwrap(),
            floors(&sm),
            rho.iter().cloned().fold(f64::INFINITY, f64::min)
        );
        assert_eq!(floors(&sm), (0, 0), "einfeldt N={n}: floors used");
        errs.push(e);
    }
    assert!(
        errs[0] < emax[0] && errs[1] < emax[1],
        "einfeldt {flux} L1(rho) {errs:?}"
    );
    assert!(
        errs[0] / errs[1] > ratio,
        "einfeldt {flux}: error does not fall with N: {errs:?}"
    );
}

/// Woodward–Colella (t = 0.038) against a run at 8x the resolution (N = 3200). Measured:
/// L1(rho) 0.1145 (N = 400), 0.0531 (N = 800); peak density 5.16 / 6.04; no floors. HLLC
/// against the same reference: 0.0806 / 0.0347, peak 5.62 / 6.14, no floors.
#[test]
fn woodward_colella_blast_waves() {
    woodward_colella(&["rtvd", "hllc"], [[0.135, 0.065], [0.095, 0.04]]);
}

fn woodward_colella<const K: usize>(fluxes: &[&str; K], emax: [[f64; 2]; K]) {
    let nref = 3200;
    let (_dr, fr, smr) = run_case("woodward_colella", 2, &n1(nref));
    let (rref, _) = positive_state(&fr);
    assert_eq!(floors(&smr), (0, 0));
    println!(
        "woodward_colella reference N={nref}: {} steps, {:.2} s, floors {:?}",
        smr["steps"],
        smr["wall_s"].as_f64().unwrap(),
        floors(&smr)
    );
    for (flux, emax) in fluxes.iter().zip(emax) {
        let (mut errs, mut peaks) = (vec![], vec![]);
        for n in [400usize, 800] {
            let (_d, f, sm) = run_flux("woodward_colella", 2, &n1(n), flux);
            let (rho, _) = positive_state(&f);
            let e = l1(&rho, &coarsen(&rref, nref / n));
            let peak = rho.iter().cloned().fold(0.0, f64::max);
            println!(
            "woodward_colella {flux} N={n}: {} steps, {:.3} s, floors {:?}, L1(rho) vs N={nref} {e:.4e}, peak rho {peak:.3}",
            sm["steps"],
            sm["wall_s"].as_f64().unwrap(),
            floors(&sm)
        );
            assert_eq!(floors(&sm), (0, 0), "woodward_colella N={n}: floors used");
            errs.push(e);
            peaks.push(peak);
        }
        assert!(
            errs[0] < emax[0] && errs[1] < emax[1],
            "woodward_colella {flux} L1(rho) {errs:?}"
        );
        assert!(
            errs[0] / errs[1] > 1.7,
            "woodward_colella {flux}: error does not fall with N: {errs:?}"
        );
        assert!(
            peaks[1] > 5.5 && peaks[1] < 6.6,
            "woodward_colella {flux}: density spike {peaks:?}"
        );
    }
}

/// Shu–Osher (t = 1.8) against a run at 8x the resolution (N = 3200). Measured: L1(rho)
/// 6.73e-2 (N = 400), 2.51e-2 (N = 800); no floors. HLLC against the same reference:
/// 3.78e-2 / 9.96e-3, no floors.
#[test]
fn shu_osher_shock_entropy() {
    shu_osher(&["rtvd", "hllc"], [[0.08, 0.03], [0.045, 0.0125]]);
}

fn shu_osher<const K: usize>(fluxes: &[&str; K], emax: [[f64; 2]; K]) {
    let nref = 3200;
    let (_dr, fr, smr) = run_case("shu_osher", 2, &n1(nref));
    let (rref, _) = positive_state(&fr);
    assert_eq!(floors(&smr), (0, 0));
    println!(
        "shu_osher reference N={nref}: {} steps, {:.2} s, floors {:?}",
        smr["steps"],
        smr["wall_s"].as_f64().unwrap(),
        floors(&smr)
    );
    for (flux, emax) in fluxes.iter().zip(emax) {
        let mut errs = vec![];
        for n in [400usize, 800] {
            let (_d, f, sm) = run_flux("shu_osher", 2, &n1(n), flux);
            let (rho, _) = positive_state(&f);
            let e = l1(&rho, &coarsen(&rref, nref / n));
            println!(
                "shu_osher {flux} N={n}: {} steps, {:.3} s, floors {:?}, L1(rho) vs N={nref} {e:.4e}",
                sm["steps"],
                sm["wall_s"].as_f64().unwrap(),
                floors(&sm)
            );
            assert_eq!(floors(&sm), (0, 0), "shu_osher N={n}: floors used");
            errs.push(e);
        }
        assert!(
            errs[0] < emax[0] && errs[1] < emax[1],
            "shu_osher {flux} L1(rho) {errs:?}"
        );
        assert!(
            errs[0] / errs[1] > 2.0,
            "shu_osher {flux}: error does not fall with N: {errs:?}"
        );
    }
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
/// 3.90% / 2.57% of the cell updates (no density floor). HLLC: L1 0.107 / 0.069, plateau
/// 15.77 / 15.90, shock radius 0.1950 / 0.1975, no floors at all.
#[test]
fn noh_implosion_2d() {
    noh(
        "rtvd",
        [(0.45, 14.5, 0.047, 0.19, 0.215), (0.32, 14.9, 0.032, 0.19, 0.21)],
    );
}

#[test]
fn noh_implosion_2d_hllc() {
    noh(
        "hllc",
        [(0.125, 15.5, 1e-4, 0.19, 0.21), (0.08, 15.7, 1e-4, 0.19, 0.21)],
    );
}

/// Noh at 100^2 and 200^2 with `flux`; per resolution the largest L1, the least plateau
/// density, the largest share of pressure floors and the range of the shock radius.
fn noh(flux: &str, bounds: [(f64, f64, f64, f64, f64); 2]) {
    for (n, b) in [100usize, 200].into_iter().zip(bounds) {
        let (_d, f, sm) = run_flux("noh", 2, &[format!("domain.n=[{n},{n}]")], flux);
        let (rho, _) = positive_state(&f);
        let (e, pl, rs) = noh_figures(&rho, n);
        let fl = floors(&sm);
        let share = fl.1 as f64 / (sm["steps"].as_f64().unwrap() * (n * n) as f64);
        println!("noh {flux} {n}^2: {} steps, {:.3} s, floors {fl:?} ({:.2}% of cell updates), L1(rho, r<0.5) {e:.4}, plateau {pl:.3}, shock radius {rs:.4}", sm["steps"], sm["wall_s"].as_f64().unwrap(), 100.0 * share);
        assert_eq!(fl.0, 0, "noh {n}^2: density floors");
        let (emax, plmin, smax, rlo, rhi) = b;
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
    let (_a, fa, _) = run_flux("noh", 1, &["domain.n=[64,64]".into()], flux);
    let (_b, fb, _) = run_flux("noh", 2, &["domain.n=[64,64]".into()], flux);
    let (_c, fc, _) = run_flux(
        "noh",
        2,
        &["domain.n=[64,64]".into(), "domain.blocks=[2,2]".into()],
        flux,
    );
    assert_bitwise(&fa, &fb, "noh 64^2: 1 vs 2 ranks");
    assert_bitwise(&fa, &fc, "noh 64^2: 1 rank vs 2 ranks with 4 blocks");
}

/// Sedov–Taylor in 3D at a pressure ratio of 1e6 (t = 0.05): L1 of density against the
/// self-similar solution (cell averages from 4^3 points per cell) and the shock radius
/// (outermost radius where the density binned in shells of one cell exceeds the mean of
/// its peak and the ambient density). Measured at 32^3 / 64^3: L1 7.81e-2 / 5.49e-2 (ratio
/// 1.42), shock radius +3.43% / +1.18% of the exact 0.3475; no floors. HLLC: L1 4.57e-2 /
/// 3.42e-2 (ratio 1.34), the same shock radii, peak 1.87 / 2.43, no floors.
#[test]
fn sedov_3d_pressure_ratio_1e6() {
    sedov_3d("rtvd", [(0.095, 0.05), (0.066, 0.025)], 1.25);
}

#[test]
fn sedov_3d_pressure_ratio_1e6_hllc() {
    sedov_3d("hllc", [(0.053, 0.05), (0.04, 0.025)], 1.25);
}

/// At 32^3 and 64^3 with `flux`: the largest L1 and relative shock-radius error per
/// resolution, and the least ratio of the two L1 errors.
fn sedov_3d(flux: &str, bounds: [(f64, f64); 2], ratio: f64) {
    let st = SedovTaylor::new(5.0 / 3.0, 3);
    let t = 0.05;
    let r_exact = st.shock_radius(1.0, 1.0, t);
    let mut errs = vec![];
    for (n, (emax, rmax)) in [32usize, 64].into_iter().zip(bounds) {
        let (_d, f, sm) = run_flux("sedov_3d", 2, &[format!("domain.n=[{n},{n},{n}]")], flux);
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
        println!("sedov_3d {flux} {n}^3: {} steps, {:.3} s, floors {:?}, L1(rho) {e:.4e}, shock radius {rs:.4} (exact {r_exact:.4}, {:+.2}%), peak of the shell profile {peak:.3}", sm["steps"], sm["wall_s"].as_f64().unwrap(), floors(&sm), 100.0 * (rs / r_exact - 1.0));
        assert_eq!(floors(&sm), (0, 0), "sedov_3d {n}^3: floors used");
        assert!(e < emax, "sedov_3d {n}^3: L1(rho) {e}");
        assert!(
            (rs / r_exact - 1.0).abs() < rmax,
            "sedov_3d {n}^3: shock radius {rs} against {r_exact}"
        );
        errs.push(e);
    }
    assert!(
        errs[0] / errs[1] > ratio,
        "sedov_3d {flux}: error does not fall with N: {errs:?}"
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
