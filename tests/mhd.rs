//! MHD shock tubes against exact solutions (tests/common/mhd_exact.rs): Brio & Wu (the
//! compound-wave solution that shock-capturing schemes converge to) and Ryu & Jones 2a (all
//! seven waves; the exact solver reproduces Dai & Woodward's tabulated states to their five
//! digits), and decomposition independence.

mod common;
use common::mhd_exact::{brio_wu_compound, rj2a_exact, MhdRiemann, Prim};
use common::*;
use piernik_mpi::mhd::STATE_1D_FIELDS;

/// Runs a shipped tube at `n` cells on `ranks` ranks; returns the final file's primitive
/// fields (rho, vx, vy, vz, p, By, Bz) and the file.
fn run_tube(
    name: &str,
    n: usize,
    ranks: usize,
    blocks: usize,
) -> (Vec<[f64; 7]>, std::path::PathBuf, tempfile::TempDir) {
    run_tube_flux(name, n, ranks, blocks, "rtvd")
}

/// [`run_tube`] with the ionized fluid's sweeps given by `mhd.flux = flux`.
fn run_tube_flux(
    name: &str,
    n: usize,
    ranks: usize,
    blocks: usize,
    flux: &str,
) -> (Vec<[f64; 7]>, std::path::PathBuf, tempfile::TempDir) {
    let dir = tmp();
    let sets = [
        format!("domain.n=[{n}]"),
        format!("domain.blocks=[{blocks}]"),
        "output.dt=1e9".to_string(),
        format!("mhd.flux=\"{flux}\""),
    ];
    let s: Vec<&str> = sets.iter().map(|x| x.as_str()).collect();
    run_ok(ranks, &problem(name), &s, dir.path());
    let f = out_file(dir.path(), name, 1);
    let names = STATE_1D_FIELDS;
    let cols: Vec<Vec<f64>> = names.iter().map(|q| field(&f, q)).collect();
    let w = (0..n).map(|i| std::array::from_fn(|k| cols[k][i])).collect();
    (w, f, dir)
}

fn prim7(s: &Prim) -> [f64; 7] {
    [s.rho, s.v[0], s.v[1], s.v[2], s.p, s.b[1], s.b[2]]
}

/// Compares the numerical state with the exact one in the middle of every plateau of at
/// least 16 cells: each quantity within `tol` of the exact value (relative to the largest
/// magnitude of that quantity over the tube, so that a velocity near zero is not divided by
/// zero). Plateaus of 8 to 15 cells, squeezed between waves smeared over several cells each,
/// are held to `narrow` x `tol`. Returns the largest relative deviation.
fn check_plateaus(label: &str, w: &[[f64; 7]], ex: &MhdRiemann, t: f64, tol: f64, narrow: f64) -> f64 {
    let n = w.len();
    let dx = 1.0 / n as f64;
    let scale: [f64; 7] = std::array::from_fn(|k| w.iter().map(|s| s[k].abs()).fold(0.0, f64::max).max(1e-12));
    // Plateaus: runs of cells whose exact state is the same constant.
    let exact: Vec<[f64; 7]> = (0..n)
        .map(|i| prim7(&ex.state((i as f64 + 0.5) * dx, t, 0.5)))
        .collect();
    let mut worst = 0.0f64;
    let mut checked = 0;
    let mut i = 0;
    while i < n {
        let mut j = i;
        while j + 1 < n && exact[j + 1] == exact[i] {
            j += 1;
        }
        let width = j - i + 1;
        if width >= 8 {
            let c = (i + j) / 2;
            let tol_here = if width >= 16 { tol } else { narrow * tol };
            let mut here = 0.0f64;
            for k in 0..7 {
                let d = (w[c][k] - exact[c][k]).abs() / scale[k];
                worst = worst.max(d);
                here = here.max(d);
                assert!(
                    d < tol_here,
                    "{label}: quantity {k} at x = {:.4}: {} vs exact {} ({d:.2e} of the scale {})",
                    (c as f64 + 0.5) * dx,
                    w[c][k],
                    exact[c][k],
                    scale[k]
                );
            }
            println!(
                "{label}: plateau of {width} cells at x = {:.4}: largest deviation {here:.2e}",
                (c as f64 + 0.5) * dx
            );
            checked += 1;
        }
        i = j + 1;
    }
    assert!(checked >= 4, "{label}: only {checked} plateaus checked");
    println!("{label}: {checked} plateaus, largest deviation {worst:.2e} of the scale");
    worst
}

/// L1 error of the density against the exact cell averages.
fn l1_density(w: &[[f64; 7]], ex: &MhdRiemann, t: f64) -> f64 {
    let n = w.len();
    let dx = 1.0 / n as f64;
    (0..n)
        .map(|i| (w[i][0] - ex.cell_average(i as f64 * dx, (i + 1) as f64 * dx, t, 0.5)[0]).abs())
        .sum::<f64>()
        / n as f64
}

/// A tube at N = 512 against its exact solution (plateaus of 16 cells and more within 2%,
/// narrower ones within 5%; RJ2a's two of 12 and 13 cells, between a rotational
/// discontinuity and a slow shock, are off by 3.0% and 1.8%), at N = 1024 every plateau
/// within 2% (RJ2a: 1.1% and 1.0%), and the density error falling from N = 256 to 512.
fn tube_against_exact(name: &str, ex: &MhdRiemann, t: f64) {
    let (w, _, _d) = run_tube(name, 512, 2, 2);
    check_plateaus(&format!("{name} N=512"), &w, ex, t, 0.02, 2.5);
    let (w1024, _, _d1) = run_tube(name, 1024, 2, 2);
    check_plateaus(&format!("{name} N=1024"), &w1024, ex, t, 0.02, 1.0);
    let e512 = l1_density(&w, ex, t);
    let (w256, _, _d2) = run_tube(name, 256, 2, 2);
    let e256 = l1_density(&w256, ex, t);
    println!("{name} L1(rho): N=256 {e256:.3e}, N=512 {e512:.3e}");
    assert!(e512 < 0.8 * e256 && e512 < 1e-2, "L1 {e256} -> {e512}");
}

#[test]
fn brio_wu_plateaus_and_convergence() {
    tube_against_exact("brio_wu", &brio_wu_compound(), 0.1);
}

#[test]
fn rj2a_plateaus_and_convergence() {
    tube_against_exact("rj2a", &rj2a_exact(), 0.2);
}

/// With the HLLD sweeps (`mhd.flux = "hlld"`, MUSCL–Hancock, van Leer) every plateau of both
/// tubes at N = 512 within 2%, RJ2a's two narrow ones included (measured: 1.51% and 1.18% on
/// the plateaus of 12 and 13 cells; Brio–Wu 0.42% at most), every plateau at N = 1024 within
/// 1%, and the density error falling from N = 256 to 512.
#[test]
fn tubes_with_hlld_hold_every_plateau_at_512() {
    for (name, ex, t) in [("brio_wu", brio_wu_compound(), 0.1), ("rj2a", rj2a_exact(), 0.2)] {
        let (w, _, _d) = run_tube_flux(name, 512, 2, 2, "hlld");
        check_plateaus(&format!("{name} HLLD N=512"), &w, &ex, t, 0.02, 1.0);
        let (w1024, _, _d1) = run_tube_flux(name, 1024, 2, 2, "hlld");
        check_plateaus(&format!("{name} HLLD N=1024"), &w1024, &ex, t, 0.01, 1.0);
        let e512 = l1_density(&w, &ex, t);
        let (w256, _, _d2) = run_tube_flux(name, 256, 2, 2, "hlld");
        let e256 = l1_density(&w256, &ex, t);
        println!("{name} HLLD L1(rho): N=256 {e256:.3e}, N=512 {e512:.3e}");
        assert!(e512 < 0.8 * e256 && e512 < 1e-2, "L1 {e256} -> {e512}");
    }
}

#[test]
fn tubes_do_not_depend_on_the_decomposition() {
    for flux in ["rtvd", "hlld"] {
        for name in ["brio_wu", "rj2a"] {
            let (_, f1, _d1) = run_tube_flux(name, 256, 1, 1, flux);
            for (ranks, blocks) in [(2, 2), (4, 4), (2, 8)] {
                let (_, f, _d) = run_tube_flux(name, 256, ranks, blocks, flux);
                assert_bitwise(
                    &f1,
                    &f,
                    &format!("{name} ({flux}): 1 rank vs {ranks} ranks, {blocks} blocks"),
                );
            }
        }
    }
}

/// The field loop through the whole code: on 1, 2 and 4 ranks and several block layouts the
/// same fields to the last bit, div B at round-off on every block (face fields shared across
/// block, rank and periodic edges stay identical), total energy conserved, and the magnetic
/// energy after one crossing as in the CT unit test (0.66 of the initial at 64 x 32).
#[test]
fn field_loop_div_b_and_decomposition() {
    let sets = ["domain.n=[64,32]", "output.dt=0.5"];
    let mut first: Option<(Vec<std::path::PathBuf>, tempfile::TempDir)> = None;
    for (ranks, blocks) in [(1, "[1,1]"), (2, "[2,1]"), (2, "[2,2]"), (4, "[2,2]"), (4, "[4,2]")] {
        let dir = tmp();
        let b = format!("domain.blocks={blocks}");
        let mut s = sets.to_vec();
        s.push(&b);
        run_ok(ranks, &problem("field_loop"), &s, dir.path());
        let sm = summary(dir.path());
        let div = sm["max_div_b"].as_f64().unwrap();
        assert!(div < 1e-12, "{ranks} ranks {blocks}: |div B| dx/|B| = {div:e}");
        assert!(sm["energy_rel_change"].as_f64().unwrap().abs() < 1e-13, "{sm}");
        let files = numbered_outputs(dir.path(), "field_loop");
        assert_eq!(files.len(), 3);
        match &first {
            None => {
                let eb = |f: &std::path::Path| -> f64 {
                    let (bx, by) = (field(f, "magnetic_field_x"), field(f, "magnetic_field_y"));
                    bx.iter().zip(&by).map(|(a, b)| a * a + b * b).sum::<f64>()
                };
                let q = eb(&files[2]) / eb(&files[0]);
                println!("field loop 64x32: magnetic energy after one crossing {q:.4} of the initial, div B {div:.1e}");
                assert!(q > 0.6 && q < 0.7, "magnetic energy ratio {q}");
                first = Some((files, dir));
            }
            Some((f0, _)) => {
                for (a, b) in f0.iter().zip(&files) {
                    assert_bitwise(a, b, &format!("field loop: 1 rank vs {ranks} ranks {blocks}"));
                }
            }
        }
    }
}

/// Linear MHD waves along x (amplitude 1e-6, one period): the error (root of the summed
/// squares of the L1 errors of rho, v, p, By, Bz against the initial state) falls at second
/// order from N = 32 to 256. Measured orders (32->64->128->256): fast 1.96 2.0 2.06, Alfven
/// 1.96 1.86 1.77, slow 2.0 2.09 2.12, entropy 1.77 1.93 2.01.
#[test]
fn linear_waves_converge_second_order() {
    linear_waves_converge("rtvd");
}

/// The same with the HLLD sweeps. Measured orders (32->64->128->256): see docs/validation.md.
#[test]
fn linear_waves_converge_second_order_with_hlld() {
    linear_waves_converge("hlld");
}

fn linear_waves_converge(flux: &str) {
    let quantities = STATE_1D_FIELDS;
    for (wave, period) in [("fast", 0.5), ("alfven", 1.0), ("slow", 2.0), ("entropy", 1.0)] {
        let mut errs = vec![];
        for n in [32usize, 64, 128, 256] {
            let dir = tmp();
            let sets = [
                format!("problem.wave=\"{wave}\""),
                format!("time.t_end={period}"),
                format!("domain.n=[{n}]"),
                format!("mhd.flux=\"{flux}\""),
            ];
            let s: Vec<&str> = sets.iter().map(|x| x.as_str()).collect();
            run_ok(2, &problem("mhd_linear_wave"), &s, dir.path());
            let (f0, f1) = (
                out_file(dir.path(), "mhd_linear_wave", 0),
                out_file(dir.path(), "mhd_linear_wave", 1),
            );
            let e: f64 = quantities
                .iter()
                .map(|q| l1(&field(&f1, q), &field(&f0, q)).powi(2))
                .sum::<f64>()
                .sqrt();
            errs.push(e);
        }
        let orders: Vec<f64> = errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
        let overall = (errs[0] / errs[3]).log2() / 3.0;
        println!("{flux} {wave}: errors {errs:?}, orders {orders:.2?}, overall {overall:.2}");
        assert!(errs[0] < 1e-7, "{flux} {wave}: error at N = 32 {}", errs[0]);
        assert!(
            orders.iter().all(|&o| o > 1.7) && overall > 1.8,
            "{flux} {wave}: orders {orders:?}"
        );
    }
}

/// The Orszag–Tang vortex to t = 0.5 at 64^2: finishes without floors, div B at round-off,
/// total energy conserved, density within the range the vortex reaches (0.09–0.49 at 256^2),
/// and the same bits on 1, 2 and 4 ranks.
#[test]
fn orszag_tang_robust_and_decomposition_independent() {
    let mut first: Option<(std::path::PathBuf, tempfile::TempDir)> = None;
    for (ranks, blocks) in [(1, "[1,1]"), (2, "[2,1]"), (4, "[2,2]")] {
        let dir = tmp();
        let b = format!("domain.blocks={blocks}");
        run_ok(
            ranks,
            &problem("orszag_tang"),
            &["domain.n=[64,64]", "output.dt=1.0", &b],
            dir.path(),
        );
        let sm = summary(dir.path());
        assert!(sm["max_div_b"].as_f64().unwrap() < 1e-12, "{sm}");
        assert!(sm["energy_rel_change"].as_f64().unwrap().abs() < 1e-13, "{sm}");
        assert_eq!(sm["floors"]["gas"], serde_json::json!([0, 0]), "{sm}");
        let f = out_file(dir.path(), "orszag_tang", 1);
        match &first {
            None => {
                let rho = field(&f, "gas_density");
                let (lo, hi) = rho
                    .iter()
                    .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
                println!("orszag_tang 64^2 at t = 0.5: density {lo:.4} .. {hi:.4}");
                assert!(lo > 0.05 && hi > 0.35 && hi < 0.6, "density range {lo} .. {hi}");
                first = Some((f, dir));
            }
            Some((f0, _)) => assert_bitwise(f0, &f, &format!("orszag_tang: 1 rank vs {ranks} ranks {blocks}")),
        }
    }
}
