//! Multidimensional MHD: linear waves along the diagonal of a 2D box, the circularly
//! polarized Alfven wave (an exact nonlinear solution) in 1D and 2D, and the blast wave in a
//! strong field in 2D and 3D (conservation, point symmetry, div B, floor counts and
//! decomposition independence).

mod common;
use common::*;
use std::path::Path;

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

fn square_2d(n: usize) -> [String; 4] {
    [
        format!("domain.n=[{n},{n}]"),
        "domain.lo=[0.0,0.0]".into(),
        "domain.hi=[1.0,1.0]".into(),
        "domain.boundary=[\"periodic\",\"periodic\"]".into(),
    ]
}

fn refs(v: &[String]) -> Vec<&str> {
    v.iter().map(|s| s.as_str()).collect()
}

/// Convergence orders of an error ladder at doubling resolution.
fn orders(errs: &[f64]) -> Vec<f64> {
    errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

/// Linear MHD waves along the diagonal of the periodic unit square (wavelength 1/sqrt 2,
/// amplitude 1e-6, one period), the in-plane field from the vector potential: the error
/// against the initial state falls at second order from N^2 = 32^2 to 256^2, and div B
/// stays at round-off. Measured (32->64->128->256): fast 4.50e-8 1.22e-8 3.15e-9 7.82e-10
/// (orders 1.89 1.95 2.01), Alfven 4.53e-8 .. 6.54e-10 (1.98 2.07 2.06), slow 7.70e-8 ..
/// 1.28e-9 (1.83 2.01 2.07), entropy 6.56e-8 .. 1.27e-9 (1.74 1.93 2.02).
#[test]
fn oblique_linear_waves_converge_second_order() {
    let s2 = std::f64::consts::SQRT_2;
    for (wave, period) in [
        ("fast", 0.5 / s2),
        ("alfven", 1.0 / s2),
        ("slow", 2.0 / s2),
        ("entropy", 1.0 / s2),
    ] {
        let mut errs = vec![];
        for n in [32usize, 64, 128, 256] {
            let dir = tmp();
            let mut sets = square_2d(n).to_vec();
            sets.push(format!("problem.wave=\"{wave}\""));
            sets.push(format!("time.t_end={period}"));
            run_ok(2, &problem("mhd_linear_wave"), &refs(&sets), dir.path());
            let div = summary(dir.path())["max_div_b"].as_f64().unwrap();
            assert!(div < 1e-13, "{wave} {n}^2: |div B| dx/|B| = {div:e}");
            errs.push(state_error(
                &out_file(dir.path(), "mhd_linear_wave", 1),
                &out_file(dir.path(), "mhd_linear_wave", 0),
            ));
        }
        let o = orders(&errs);
        let overall = (errs[0] / errs[3]).log2() / 3.0;
        let e: Vec<String> = errs.iter().map(|x| format!("{x:.3e}")).collect();
        println!("2D {wave}: errors {e:?}, orders {o:.2?}, overall {overall:.2}");
        assert!(errs[0] < 1e-7, "{wave}: error at 32^2 {}", errs[0]);
        assert!(o[1] > 1.85 && o[2] > 1.9 && overall > 1.85, "{wave}: orders {o:?}");
    }
    // The same bits on any decomposition.
    let mut files = vec![];
    let mut dirs = vec![];
    for (ranks, blocks) in [(1, "[1,1]"), (4, "[2,2]"), (3, "[3,1]")] {
        let dir = tmp();
        let mut sets = square_2d(48).to_vec();
        sets.push(format!("domain.blocks={blocks}"));
        sets.push("problem.wave=\"alfven\"".into());
        sets.push("time.t_end=0.1".into());
        run_ok(ranks, &problem("mhd_linear_wave"), &refs(&sets), dir.path());
        files.push(out_file(dir.path(), "mhd_linear_wave", 1));
        dirs.push(dir);
    }
    assert_bitwise(&files[0], &files[1], "2D linear wave: 1 vs 4 ranks");
    assert_bitwise(&files[0], &files[2], "2D linear wave: 1 vs 3 ranks");
}

/// The circularly polarized Alfven wave (Toth 2000, b_perp = 0.1, one period), travelling
/// and standing, along x and along the diagonal of the unit square: the error against the
/// exact solution (the initial state) falls at second order, div B at round-off in 2D, and
/// the 2D run gives the same bits on 1, 2 and 4 ranks. Measured (cfl 0.7): travelling 1D
/// N = 32..256 3.16e-3 8.25e-4 1.94e-4 4.59e-5 (orders 1.94 2.09 2.08), 2D 16^2..128^2
/// 2.00e-2 5.82e-3 1.49e-3 3.96e-4 (1.78 1.96 1.91); standing 1D 6.28e-3 .. 7.67e-5
/// (2.07 2.11 2.18), 2D 2.34e-2 .. 4.52e-4 (1.79 1.89 2.02).
#[test]
fn cpaw_converges_to_the_exact_solution() {
    for standing in [false, true] {
        for two_d in [false, true] {
            let mut errs = vec![];
            let ns: &[usize] = if two_d { &[16, 32, 64, 128] } else { &[32, 64, 128, 256] };
            for &n in ns {
                let dir = tmp();
                let mut sets: Vec<String> = if two_d {
                    square_2d(n).to_vec()
                } else {
                    vec![
                        format!("domain.n=[{n}]"),
                        "domain.lo=[0.0]".into(),
                        "domain.hi=[1.0]".into(),
                        "domain.boundary=[\"periodic\"]".into(),
                    ]
                };
                // one period: wavelength 1 (1D) or 1/sqrt 2 (2D) at speed 1; the standing
                // wave is compared at the same time
                let period = if two_d { std::f64::consts::FRAC_1_SQRT_2 } else { 1.0 };
                sets.push(format!("time.t_end={period}"));
                sets.push(format!("problem.standing={standing}"));
                run_ok(2, &problem("cpaw"), &refs(&sets), dir.path());
                if two_d {
                    let div = summary(dir.path())["max_div_b"].as_f64().unwrap();
                    assert!(div < 1e-13, "cpaw {n}^2: |div B| dx/|B| = {div:e}");
                }
                errs.push(state_error(
                    &out_file(dir.path(), "cpaw", 1),
                    &out_file(dir.path(), "cpaw", 0),
                ));
            }
            let o = orders(&errs);
            let label = format!(
                "cpaw {} {}",
                if standing { "standing" } else { "travelling" },
                if two_d { "2D" } else { "1D" }
            );
            let e: Vec<String> = errs.iter().map(|x| format!("{x:.3e}")).collect();
            println!("{label}: N {ns:?} errors {e:?}, orders {o:.2?}");
            assert!(o.iter().skip(1).all(|&x| x > 1.8), "{label}: orders {o:?}");
        }
    }
    let mut first: Option<(std::path::PathBuf, tempfile::TempDir)> = None;
    for (ranks, blocks) in [(1, "[1,1]"), (2, "[1,2]"), (4, "[2,2]")] {
        let dir = tmp();
        let mut sets = square_2d(32).to_vec();
        sets.push(format!("domain.blocks={blocks}"));
        run_ok(ranks, &problem("cpaw"), &refs(&sets), dir.path());
        let f = out_file(dir.path(), "cpaw", 1);
        match &first {
            None => first = Some((f, dir)),
            Some((f0, _)) => assert_bitwise(f0, &f, &format!("cpaw: 1 rank vs {ranks} ranks {blocks}")),
        }
    }
}

/// Checks a blast run: mass conserved, div B at round-off, the fields point-symmetric about
/// the centre to the last bit (velocities odd, the rest even), floors within `max_floor_share`
/// of the cell updates.
fn check_blast(dir: &Path, cells: usize, max_floor_share: f64) -> (std::path::PathBuf, f64) {
    let sm = summary(dir);
    assert!(sm["mass_rel_change"].as_f64().unwrap().abs() < 1e-14, "{sm}");
    let div = sm["max_div_b"].as_f64().unwrap();
    assert!(div < 1e-12, "|div B| dx/|B| = {div:e}");
    let floors = sm["floors"]["gas"][1].as_f64().unwrap();
    assert_eq!(sm["floors"]["gas"][0].as_u64(), Some(0), "density floors: {sm}");
    let share = floors / (cells as f64 * sm["steps"].as_f64().unwrap());
    assert!(
        share < max_floor_share,
        "pressure floors in {:.2}% of the cell updates",
        100.0 * share
    );
    let files = numbered_outputs(dir, "mhd_blast");
    let last = files.last().unwrap().clone();
    for q in STATE {
        let a = field(&last, q);
        let sign = if q.contains("velocity") { -1.0 } else { 1.0 };
        let worst = a
            .iter()
            .zip(a.iter().rev())
            .map(|(x, y)| (x - sign * y).abs())
            .fold(0.0, f64::max);
        assert!(worst == 0.0, "{q} not point-symmetric: {worst:e}");
    }
    let rho = field(&last, "gas_density");
    assert!(rho.iter().all(|&r| r > 0.1 && r < 10.0), "density out of range");
    (last, share)
}

/// The blast in a field of plasma beta 1e-3 (the hard case), 2D at 100 x 150 to t = 0.05
/// and 3D at 32^3 to t = 0.03: finishes on 1, 2 and 4 ranks with the same bits, mass
/// conserved, div B at round-off, point-symmetric, pressure floors in under 3% of the cell
/// updates (measured 1.97% in 2D, 1.65% in 3D; 1.2% at 200 x 300), and the blast elongated along the field.
#[test]
fn mhd_blast_low_beta() {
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
            s.push(&b);
            run_ok(ranks, &problem("mhd_blast"), &s, dir.path());
            let (last, share) = check_blast(dir.path(), cells, 0.03);
            match &first {
                None => {
                    println!(
                        "mhd_blast {label} beta 1e-3: pressure floors in {:.2}% of the cell updates",
                        100.0 * share
                    );
                    if label == "2D" {
                        // The pressure is carried out along the field (at 45 degrees): the
                        // over-pressured gas reaches farther along the diagonal x = y than
                        // across it.
                        let p = field(&last, "gas_pressure");
                        let nx = 100usize;
                        let at = |i: usize, j: usize| p[j * nx + i];
                        let reach = |di: i64, dj: i64| {
                            (1..50)
                                .take_while(|&s| {
                                    let (i, j) = (50 + di * s, 75 + dj * s);
                                    at(i as usize, j as usize) > 1.0
                                })
                                .count()
                        };
                        let (along, across) = (reach(1, 1), reach(1, -1));
                        println!("  p > 1 reaches {along} cells along the field, {across} across");
                        assert!(2 * along >= 3 * across, "along {along}, across {across}");
                    }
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

/// Dust particles in a magnetized gas: the Orszag–Tang vortex at 64^2 with 4000 particles
/// under Epstein drag with back-reaction (the drag's sound speed the thermal one, the field's
/// energy excluded): the same fields and particles to the last bit on 1, 2 and 4 ranks and
/// four block layouts (1x1, 2x1, 2x2, 4x4), div B at round-off, no particle lost, and the
/// momentum of gas and particles together conserved (the vortex's is zero).
#[test]
fn particles_in_a_magnetized_gas() {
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
count = 4000
velocity_spread = 0.3
mass = 1e-5
seed = 5
"#;
    let d = tmp();
    let f = write_file(d.path(), "scene.toml", &scene);
    let mut first: Option<(std::path::PathBuf, tempfile::TempDir)> = None;
    for (ranks, blocks) in [(1, "[1,1]"), (2, "[2,1]"), (4, "[2,2]"), (4, "[4,4]")] {
        let dir = tmp();
        let b = format!("domain.blocks={blocks}");
        run_ok(
            ranks,
            &f,
            &["domain.n=[64,64]", "time.t_end=0.2", "output.dt=1.0", &b],
            dir.path(),
        );
        let sm = summary(dir.path());
        assert!(sm["max_div_b"].as_f64().unwrap() < 1e-12, "{sm}");
        assert_eq!(sm["particles"].as_u64(), Some(4000), "{sm}");
        assert_eq!(sm["particles_lost"].as_u64(), Some(0), "{sm}");
        let last = out_file(dir.path(), "orszag_tang", 1);
        match &first {
            None => {
                // |P| of the gas alone after the run, against the change of the total.
                let (rho, vx) = (field(&last, "gas_density"), field(&last, "gas_velocity_x"));
                let pgas: f64 = rho.iter().zip(&vx).map(|(r, v)| (r * v).abs()).sum::<f64>() / rho.len() as f64;
                let dp = sm["momentum_abs_change"].as_f64().unwrap();
                println!("OT with particles: mean |rho vx| {pgas:.3e}, total momentum change {dp:.2e}");
                assert!(dp < 1e-13, "momentum change {dp:e}");
                first = Some((last, dir));
            }
            Some((f0, _)) => {
                assert_bitwise(
                    f0,
                    &last,
                    &format!("OT with particles: 1 rank vs {ranks} ranks {blocks}"),
                );
                assert_parts_bitwise(
                    &read_parts(f0),
                    &read_parts(&last),
                    &format!("particles: {ranks} ranks {blocks}"),
                );
            }
        }
    }
}

/// A magnetized gas in a box with x inactive (n = [1, 32, 32]): odd steps end with the field
/// step along x, and the floors of the field's change must act then too. Dust particles with
/// back-reaction (sticking on) stir a gas whose pressure sits at its floor; after every step (an output
/// each) the pressure is at or above the floor, and 2 ranks give the bits of 1.
#[test]
fn floors_hold_after_every_step_with_x_inactive() {
    use common::particles::write_file;
    let scene = r#"
[problem]
name = "dust_in_gas"
rho_gas = 1.0
v_gas = 0.5
p_gas = 0.01
b_gas = [1.0, 2.0, 1.5]

[domain]
n = [1, 32, 32]
lo = [0.0, 0.0, 0.0]
hi = [1.0, 1.0, 1.0]
boundary = ["periodic", "periodic", "periodic"]

[time]
t_end = 1.0
max_steps = 12
cfl = 0.8

[fluids.gas]
kind = "ionized"
gamma = 1.6666666666666667
pressure_floor = 0.01

[mhd]

[particles]
kernel = "cic"
drag = "constant"
stopping_time = 0.1
backreaction = true

[particles.sticking]
mode = "radius"
radius_cells = 1.0

[particles.init]
kind = "random"
count = 1600
velocity_spread = 1.0
mass = 6.25e-6
seed = 2026

[output]
dir = "out/dust_in_gas"
every = 1
"#;
    let d = tmp();
    let f = write_file(d.path(), "scene.toml", scene);
    let mut runs = Vec::new();
    for (ranks, blocks) in [(1, "[1,1,1]"), (2, "[1,2,1]")] {
        let dir = tmp();
        let b = format!("domain.blocks={blocks}");
        run_ok(ranks, &f, &[&b], dir.path());
        let files = numbered_outputs(dir.path(), "dust_in_gas");
        assert_eq!(files.len(), 13, "one output a step");
        let sm = summary(dir.path());
        assert!(
            sm["floors"]["gas"][1].as_u64().unwrap() > 0,
            "the pressure floor never fired: {sm}"
        );
        for file in &files {
            let pmin = field(file, "gas_pressure").into_iter().fold(f64::INFINITY, f64::min);
            assert!(
                pmin >= 0.01 * (1.0 - 1e-12),
                "{}: pressure {pmin} below the floor 0.01",
                file.display()
            );
        }
        runs.push((files, dir));
    }
    for (a, b) in runs[0].0.iter().zip(&runs[1].0) {
        assert_bitwise(a, b, "x inactive: 1 rank vs 2 ranks");
    }
}
