//! Sod's shock tube against the exact Riemann solution, and the same tube along x, y and z.

mod common;
use common::exact::{ExactRiemann, RiemannState};
use common::*;

/// L1 error of density against the exact cell averages, at t = 0.2 on [0, 1] with x0 = 0.5.
fn sod_l1(n: usize, extra: &[&str]) -> f64 {
    let dir = tmp();
    let nset = format!("domain.n=[{n}]");
    let mut sets = vec![nset.as_str()];
    sets.extend_from_slice(extra);
    run_ok(2, &problem("sod"), &sets, dir.path());
    let f = out_file(dir.path(), "sod", 4);
    assert!((time_of(&f) - 0.2).abs() < 1e-15, "last output not at t_end");
    let rho = field(&f, "gas_density");
    let ex = ExactRiemann::new(
        RiemannState::new(1.0, 0.0, 1.0),
        RiemannState::new(0.125, 0.0, 0.1),
        1.4,
    );
    let dx = 1.0 / n as f64;
    let exact: Vec<f64> = (0..n)
        .map(|i| ex.cell_average_exact(0.5, 0.2, i as f64 * dx, (i + 1) as f64 * dx).rho)
        .collect();
    l1(&rho, &exact)
}

#[test]
fn exact_solver_self_check() {
    common::exact::self_check();
}

#[test]
fn sod_converges_to_exact_solution() {
    // Reference (independent RTVD implementation, van Leer, CFL 0.8): 3.2e-3 at N = 256 and
    // 1.8e-3 at N = 512.
    let e256 = sod_l1(256, &[]);
    let e512 = sod_l1(512, &[]);
    println!(
        "Sod L1(rho): N=256 {e256:.4e}, N=512 {e512:.4e}, ratio {:.3}",
        e256 / e512
    );
    assert!(e256 <= 3.2e-3, "L1 at N=256 = {e256:e} above 3.2e-3");
    assert!(e512 <= 1.8e-3, "L1 at N=512 = {e512:e} above 1.8e-3");
    // Shocks and contacts limit the order to about 1 (contact: 1/2 for a first-order
    // scheme); a falling error by at least 1.5x per doubling is required.
    assert!(e256 / e512 > 1.5, "error does not fall with N: {e256:e} -> {e512:e}");
}

#[test]
fn sod_limiters_all_close_to_exact() {
    for (lim, bound) in [("minmod", 5e-3), ("moncen", 3.2e-3), ("superbee", 3.2e-3)] {
        let e = sod_l1(256, &[&format!("scheme.limiter=\"{lim}\"")]);
        println!("Sod N=256 {lim}: L1 = {e:.4e}");
        assert!(e < bound, "{lim}: L1 {e:e} above {bound:e}");
    }
}

#[test]
fn sod_along_x_y_z_identical() {
    let dx = tmp();
    let dy = tmp();
    let dz = tmp();
    run_ok(1, &problem("sod"), &["domain.n=[128]"], dx.path());
    run_ok(
        2,
        &problem("sod"),
        &[
            "problem.direction=\"y\"",
            "domain.n=[1,128]",
            "domain.lo=[0.0,0.0]",
            "domain.hi=[1.0,1.0]",
            "domain.boundary=[\"periodic\",\"outflow\"]",
        ],
        dy.path(),
    );
    run_ok(
        2,
        &problem("sod"),
        &[
            "problem.direction=\"z\"",
            "domain.n=[1,1,128]",
            "domain.lo=[0.0,0.0,0.0]",
            "domain.hi=[1.0,1.0,1.0]",
            "domain.boundary=[\"periodic\",\"periodic\",\"outflow\"]",
        ],
        dz.path(),
    );
    let fx = out_file(dx.path(), "sod", 4);
    let fy = out_file(dy.path(), "sod", 4);
    let fz = out_file(dz.path(), "sod", 4);
    for (q, qy, qz) in [
        ("gas_density", "gas_density", "gas_density"),
        ("gas_pressure", "gas_pressure", "gas_pressure"),
        ("gas_velocity_x", "gas_velocity_y", "gas_velocity_z"),
    ] {
        let a = field(&fx, q);
        let b = field(&fy, qy);
        let c = field(&fz, qz);
        assert!(
            a.iter().zip(&b).all(|(p, r)| p.to_bits() == r.to_bits()),
            "{q}: x and y tubes differ"
        );
        assert!(
            a.iter().zip(&c).all(|(p, r)| p.to_bits() == r.to_bits()),
            "{q}: x and z tubes differ"
        );
    }
    for t in ["gas_velocity_x", "gas_velocity_z"] {
        assert!(
            field(&fy, t).iter().all(|&v| v == 0.0),
            "transverse velocity {t} not zero in the y tube"
        );
    }
}
