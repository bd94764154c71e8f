//! The shear-periodic radial faces of a shearing box with an azimuthal dimension: a vortical
//! shearing wave against the linear solution (Johnson & Gammie 2005, integrated by
//! `piernik_mpi::exact::ShearingWave`), with its convergence; mass and momenta conserved to
//! round-off across the faces; the same bits on any decomposition along x, y and z (the
//! remap gathers data from other ranks); bad input.

mod common;
use common::*;
use std::path::Path;

use common::particles::fsum;
use piernik_mpi::exact::ShearingWave;

fn dataset(file: &Path, name: &str) -> Vec<f64> {
    hdf5::File::open(file)
        .unwrap()
        .dataset(name)
        .unwrap()
        .read_raw::<f64>()
        .unwrap()
}

fn field(file: &Path, name: &str) -> Vec<f64> {
    dataset(file, &format!("data/grid_0000000000/gas_{name}"))
}

/// The wave of the shipped scene (Ω = 1, q = 1.5, c_s = 1, box [-1/2, 1/2]², waves [-2, 1]).
fn scene_wave() -> ShearingWave {
    let tau = 2.0 * std::f64::consts::PI;
    ShearingWave {
        omega: 1.0,
        q: 1.5,
        cs: 1.0,
        k0: [-2.0 * tau, tau, 0.0],
    }
}

/// The complex amplitude 2 <f exp(-i k(t).x)> of a field on an n x n grid of [-1/2, 1/2]².
fn amplitude(f: &[f64], n: usize, k: [f64; 3]) -> [f64; 2] {
    let (mut re, mut im) = (0.0, 0.0);
    for j in 0..n {
        for i in 0..n {
            let (x, y) = ((i as f64 + 0.5) / n as f64 - 0.5, (j as f64 + 0.5) / n as f64 - 0.5);
            let ph = k[0] * x + k[1] * y;
            re += f[j * n + i] * ph.cos();
            im -= f[j * n + i] * ph.sin();
        }
    }
    let s = 2.0 / (n * n) as f64;
    [s * re, s * im]
}

/// The largest error of the u_x and u_y amplitudes over the outputs of a run at n² cells,
/// in units of the initial velocity amplitude.
fn wave_error(n: usize) -> f64 {
    let dir = tmp();
    let size = format!("domain.n=[{n},{n}]");
    run_ok(1, &problem("shearing_wave"), &[&size], dir.path());
    let w = scene_wave();
    let a = 1e-4;
    let outs = numbered_outputs(dir.path(), "shearing_wave");
    assert_eq!(outs.len(), 9, "outputs every 0.5 to t = 4");
    let times: Vec<f64> = outs.iter().map(|f| time_of(f)).collect();
    let exact = w.evolve(w.vortical(a), &times);
    let mut worst = 0.0f64;
    for (f, (t, ex)) in outs.iter().zip(times.iter().zip(&exact)) {
        let k = w.k(*t);
        for (name, c) in [("velocity_x", 1), ("velocity_y", 2)] {
            let got = amplitude(&field(f, name), n, k);
            let e = (got[0] - ex[c][0]).hypot(got[1] - ex[c][1]) / a;
            worst = worst.max(e);
        }
    }
    worst
}

#[test]
fn a_shearing_wave_follows_the_linear_solution_at_second_order() {
    // The wave swings from leading (k_x = -2 k_y) through k_x = 0 at t = 4/3 to trailing
    // (k_x = 4 k_y at t = 4), crossing the radial faces all the while.
    let (e32, e64) = (wave_error(32), wave_error(64));
    println!("shearing wave, largest amplitude error over t <= 4 (units of the initial amplitude): 32^2 {e32:.3e}, 64^2 {e64:.3e}, ratio {:.2}", e32 / e64);
    assert!(e64 < 0.06, "64^2: error {e64:.3e} of the initial amplitude");
    assert!(e32 / e64 > 2.5, "convergence: {e32:.3e} at 32^2, {e64:.3e} at 64^2");
}

/// Total mass and momenta (relative to the shear flow) of an output.
fn totals(f: &Path) -> [f64; 4] {
    let rho = field(f, "density");
    let m = |c: &str| -> f64 {
        let v = field(f, &format!("velocity_{c}"));
        fsum(&rho.iter().zip(&v).map(|(r, u)| r * u).collect::<Vec<_>>())
    };
    [fsum(&rho), m("x"), m("y"), m("z")]
}

#[test]
fn mass_and_momenta_cross_the_shear_periodic_faces_intact() {
    // A nonlinear wave (amplitude 0.05 c_s) in 3D on 4 ranks cut along y and z. Without the
    // flux correction of the faces the mass drifts by 1e-6 here. The total momenta relative
    // to the shear flow start at zero; only the frame's forces change them, which keep zero
    // totals at zero, and nothing else does.
    let dir = tmp();
    run_ok(
        4,
        &problem("shearing_wave"),
        &[
            "domain.n=[24,24,12]",
            "domain.lo=[-0.5,-0.5,0.0]",
            "domain.hi=[0.5,0.5,0.5]",
            "domain.boundary=[\"periodic\",\"periodic\",\"periodic\"]",
            "domain.blocks=[1,2,2]",
            "problem.waves=[-2,1,1]",
            "problem.amplitude=0.05",
            "time.t_end=2.0",
        ],
        dir.path(),
    );
    let outs = numbered_outputs(dir.path(), "shearing_wave");
    let t0 = totals(&outs[0]);
    let scale = t0[0] * 0.05;
    let mut worst = [0.0f64; 4];
    for f in &outs[1..] {
        let t = totals(f);
        for (c, w) in worst.iter_mut().enumerate() {
            let e = if c == 0 {
                (t[0] / t0[0] - 1.0).abs()
            } else {
                (t[c] - t0[c]).abs() / scale
            };
            *w = w.max(e);
        }
    }
    println!(
        "shear-periodic faces: mass {:.1e} (relative), momenta x, y, z {:.1e} {:.1e} {:.1e} (of the wave's)",
        worst[0], worst[1], worst[2], worst[3]
    );
    assert!(worst[0] < 1e-13, "mass changed by {:e}", worst[0]);
    for (c, w) in worst.iter().enumerate().skip(1) {
        assert!(*w < 1e-12, "momentum {c} changed by {w:e} of the wave's");
    }
}

#[test]
fn the_shear_periodic_remap_is_the_same_on_any_decomposition() {
    // 2D: cuts along y put the remap's sources on other ranks; 3D: along y and z.
    type Case<'a> = (&'a [&'a str], &'a [(usize, &'a str)]);
    let cases: [Case; 2] = [
        (
            &["domain.n=[48,48]", "problem.amplitude=0.05", "time.t_end=1.5"],
            &[
                (1, "[1,1]"),
                (2, "[1,2]"),
                (3, "[1,3]"),
                (4, "[2,2]"),
                (4, "[4,4]"),
                (3, "[2,3]"),
            ],
        ),
        (
            &[
                "domain.n=[16,16,8]",
                "domain.lo=[-0.5,-0.5,0.0]",
                "domain.hi=[0.5,0.5,0.5]",
                "domain.boundary=[\"periodic\",\"periodic\",\"periodic\"]",
                "problem.waves=[-2,1,1]",
                "problem.amplitude=0.05",
                "time.t_end=1.5",
            ],
            &[(1, "[1,1,1]"), (2, "[1,2,1]"), (4, "[1,2,2]"), (4, "[2,4,2]")],
        ),
    ];
    for (sets, layouts) in cases {
        let run = |(ranks, blocks): (usize, &str)| {
            let dir = tmp();
            let b = format!("domain.blocks={blocks}");
            let mut s = sets.to_vec();
            s.push(&b);
            run_ok(ranks, &problem("shearing_wave"), &s, dir.path());
            let files = numbered_outputs(dir.path(), "shearing_wave");
            (dir, files)
        };
        let (_d0, reference) = run(layouts[0]);
        assert!(reference.len() >= 3);
        for &l in &layouts[1..] {
            let (_d, files) = run(l);
            assert_eq!(files.len(), reference.len());
            for (a, b) in reference.iter().zip(&files) {
                assert_bitwise(a, b, &format!("shearing wave {l:?} vs {:?}", layouts[0]));
            }
        }
    }
}

#[test]
fn bad_azimuthal_input_is_refused() {
    let sw = problem("shearing_wave");
    for (set, key) in [
        ("domain.boundary=[\"periodic\",\"outflow\"]", "domain.boundary[1]"),
        ("problem.waves=[1,0,0]", "ny"),
        ("shearing_box.eta_vk=0.05", "eta_vk"),
        ("problem.waves=[1,1,1]", "z"),
        ("problem.amplitude=0.5", "problem.amplitude"),
    ] {
        assert_refused(&sw, &[set], key);
    }
}
