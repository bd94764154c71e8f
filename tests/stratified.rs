//! The stratified shearing box (`shearing_box.vertical_gravity`): isothermal gas in
//! hydrostatic balance stays in it (to round-off with `balanced`, the default; the bare split
//! step sets it moving), on any decomposition; particles without back-reaction settle as the
//! damped oscillator z'' = −Ω²z − z'/t_s.

mod common;
use common::particles::read_parts;
use common::*;

/// The largest |u| (in units of c_s = 1) and |ρ/ρ_eq − 1| over the outputs of `dir`.
fn departure(dir: &std::path::Path, n: [usize; 3], lo: f64, hi: f64) -> (f64, f64) {
    let outs = numbered_outputs(dir, "stratified");
    assert!(outs.len() >= 10, "{} outputs", outs.len());
    let dz = (hi - lo) / n[2] as f64;
    let (mut du, mut dr) = (0.0f64, 0.0f64);
    for f in &outs {
        for c in ["x", "y", "z"] {
            let u = field(f, &format!("gas_velocity_{c}"));
            assert_eq!(u.len(), n.iter().product::<usize>());
            du = u.iter().fold(du, |m, v| m.max(v.abs()));
        }
        // Datasets are stored (z, y, x).
        let rho = field(f, "gas_density");
        for (i, r) in rho.iter().enumerate() {
            let k = i / (n[0] * n[1]);
            let z = lo + (k as f64 + 0.5) * dz;
            dr = dr.max((r / (-0.5 * z * z).exp() - 1.0).abs());
        }
    }
    (du, dr)
}

#[test]
fn hydrostatic_gas_stays_at_rest_for_ten_orbits() {
    let p = problem("stratified");
    let sets = ["time.t_end=62.83185307179586", "output.dt=6.283185307179586"];
    let n = [8, 1, 64];
    // Balanced: still to round-off, on one rank and on two with the column cut in z.
    let one = tmp();
    run_ok(1, &p, &sets, one.path());
    let (du, dr) = departure(one.path(), n, -3.0, 3.0);
    println!("balanced, 10 orbits: max |u| {du:.2e} c_s, max |rho/rho_eq - 1| {dr:.2e}");
    assert!(
        du < 1e-13 && dr < 1e-13,
        "the balanced gas moves: |u| {du:e}, density {dr:e}"
    );
    let two = tmp();
    let mut s2 = sets.to_vec();
    s2.push("domain.blocks=[2,1,2]");
    run_ok(2, &p, &s2, two.path());
    for (a, b) in numbered_outputs(one.path(), "stratified")
        .iter()
        .zip(numbered_outputs(two.path(), "stratified").iter())
    {
        assert_bitwise(a, b, "stratified on 2 ranks, blocks [2,1,2]");
    }
    // Without the balance the split step's truncation error sets the gas moving: the
    // check above would see it.
    let bare = tmp();
    let mut s3 = sets.to_vec();
    s3.push("shearing_box.balanced=false");
    run_ok(1, &p, &s3, bare.path());
    let (du, dr) = departure(bare.path(), n, -3.0, 3.0);
    println!("unbalanced, 10 orbits: max |u| {du:.2e} c_s, max |rho/rho_eq - 1| {dr:.2e}");
    assert!(
        du > 1e-3,
        "the unbalanced gas should drift at the truncation level: |u| {du:e}"
    );
}

#[test]
fn particles_settle_as_a_damped_oscillator() {
    // tau_s = 0.1, from rest: z(t) = z0 (l2 e^(l1 t) - l1 e^(l2 t)) / (l2 - l1) with
    // l = (-1/t_s +- sqrt(1/t_s^2 - 4 Omega^2)) / 2 (overdamped), Omega = 1.
    let dir = tmp();
    run_ok(
        1,
        &problem("stratified"),
        &["time.t_end=31.41592653589793", "output.dt=3.141592653589793"],
        dir.path(),
    );
    let a: f64 = 10.0;
    let d = (a * a - 4.0).sqrt();
    let (l1, l2) = (0.5 * (-a + d), 0.5 * (-a - d));
    let outs = numbered_outputs(dir.path(), "stratified");
    let p0 = read_parts(&outs[0]);
    assert_eq!(p0.len(), 8 * 64);
    let (mut worst, mut n) = (0.0f64, 0);
    for f in &outs[1..] {
        let p = read_parts(f);
        assert_eq!(p.id, p0.id, "particles lost or gained");
        let t = p.t;
        let r = (l2 * (l1 * t).exp() - l1 * (l2 * t).exp()) / (l2 - l1);
        for i in 0..p.len() {
            // In units of the box's half height 3 H.
            worst = worst.max((p.x[2][i] - r * p0.x[2][i]).abs() / 3.0);
            assert!(
                p.v[0][i].abs() < 1e-12 && p.v[1][i].abs() < 1e-12,
                "horizontal drift at t {t}"
            );
        }
        n += 1;
    }
    assert!(n >= 10, "{n} outputs");
    println!("settling over 5 orbits: largest height error {worst:.2e} of 3 H (rate {l1:.4} Omega)");
    assert!(
        worst < 2e-3,
        "the settling departs from the damped oscillator: {worst:e} of 3 H"
    );
}

#[test]
fn bad_stratified_input_is_refused() {
    let p = problem("stratified");
    for (set, key) in [
        ("shearing_box.vertical_gravity=false", "vertical_gravity"),
        ("shearing_box.balanced=1", "shearing_box.balanced"),
        ("problem.rho0=-1.0", "problem.rho0"),
        ("particles.init.mass=1.0", "particles.init.mass"),
    ] {
        assert_refused(&p, &[set], key);
    }
}
