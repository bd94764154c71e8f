//! The dusty box (Laibe & Price 2011): particles and gas coupled by drag with back-reaction
//! in a periodic box. The relative velocity must decay as exp(-(1 + eps) t / t_s), the
//! centre-of-mass velocity stay put, total momentum be conserved to round-off, for any
//! dt / t_s, and the result not depend on the decomposition.

mod common;
use common::*;
use std::path::Path;

fn particles(file: &Path, name: &str) -> Vec<(u64, f64)> {
    let f = hdf5::File::open(file).unwrap();
    let id = f.dataset("particles/id").unwrap().read_raw::<u64>().unwrap();
    let v = f
        .dataset(&format!("particles/{name}"))
        .unwrap()
        .read_raw::<f64>()
        .unwrap();
    let mut p: Vec<(u64, f64)> = id.into_iter().zip(v).collect();
    p.sort_by_key(|a| a.0);
    p
}

/// Relative velocity (mean dust minus mean gas) in every output, with its time.
fn decay(dir: &Path, eps: f64, ts: f64) -> f64 {
    let mut worst = 0.0f64;
    for f in numbered_outputs(dir, "dustybox") {
        let t = time_of(&f);
        let vd: Vec<f64> = particles(&f, "vx").iter().map(|a| a.1).collect();
        let vg = field(&f, "gas_velocity_x");
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let dv = mean(&vd) - mean(&vg);
        let exact = (-(1.0 + eps) * t / ts).exp();
        // Uniform mixture: every particle and every cell the same to round-off.
        assert!(
            vd.iter().all(|&v| (v - vd[0]).abs() < 1e-13),
            "dust velocities not uniform at t = {t}"
        );
        assert!(
            vg.iter().all(|&v| (v - vg[0]).abs() < 1e-13),
            "gas velocities not uniform at t = {t}"
        );
        worst = worst.max((dv - exact).abs());
    }
    worst
}

#[test]
fn relative_velocity_decays_exactly() {
    for (eps, mass, ts) in [
        (1.0, "0.00390625", 0.1),
        (0.01, "0.0000390625", 0.1),
        (10.0, "0.0390625", 0.1),
        (1.0, "0.00390625", 1e-4),
    ] {
        let dir = tmp();
        let sets = [
            format!("particles.init.mass={mass}"),
            format!("particles.stopping_time={ts}"),
        ];
        let sets: Vec<&str> = sets.iter().map(|s| s.as_str()).collect();
        run_ok(2, &problem("dustybox"), &sets, dir.path());
        let err = decay(dir.path(), eps, ts);
        let s = summary(dir.path());
        let dp = s["momentum_abs_change"].as_f64().unwrap();
        // Initial momentum: the dust, eps rho_gas v0 with v0 = 1.
        println!(
            "dustybox eps = {eps}, t_s = {ts} ({} steps): max |dv - exact| = {err:.2e}, momentum change {dp:.2e}",
            s["steps"]
        );
        assert!(
            err < 1e-12,
            "eps {eps} t_s {ts}: relative velocity off the exact decay by {err:e}"
        );
        assert!(dp < 1e-14 * eps.max(1.0), "eps {eps}: momentum not conserved: {dp:e}");
    }
}

#[test]
fn dustybox_independent_of_decomposition() {
    let base = tmp();
    run_ok(1, &problem("dustybox"), &["domain.blocks=[1]"], base.path());
    for (np, blocks) in [(2, "[2]"), (4, "[4]"), (4, "[8]")] {
        let dir = tmp();
        run_ok(
            np,
            &problem("dustybox"),
            &[&format!("domain.blocks={blocks}")],
            dir.path(),
        );
        for (a, b) in numbered_outputs(base.path(), "dustybox")
            .iter()
            .zip(&numbered_outputs(dir.path(), "dustybox"))
        {
            assert_bitwise(a, b, &format!("{np} ranks {blocks}"));
            for q in ["x", "vx", "mass"] {
                let (pa, pb) = (particles(a, q), particles(b, q));
                assert!(
                    pa.iter()
                        .zip(&pb)
                        .all(|(x, y)| x.0 == y.0 && x.1.to_bits() == y.1.to_bits()),
                    "particles {q} differ on {np} ranks {blocks}"
                );
            }
        }
    }
}
