//! The shearing box: the equilibrium of Nakagawa, Sekiya & Hayashi (1986) of gas and dust
//! with back-reaction, kept for ten orbits on a grid of (ε, τ_s); stiff drag with large steps
//! relaxing to it; a free particle's epicycle; the checks of `[shearing_box]`.

mod common;
use common::*;
use std::path::Path;

use common::particles::matrix;

const ETA_VK: f64 = 0.05;
const ORBIT: f64 = 2.0 * std::f64::consts::PI;

/// The NSH velocities relative to the shear flow: gas u and dust w (x, y).
fn nsh(eps: f64, tau: f64) -> ([f64; 2], [f64; 2]) {
    let d = (1.0 + eps).powi(2) + tau * tau;
    (
        [2.0 * eps * tau * ETA_VK / d, -(1.0 + eps + tau * tau) * ETA_VK / d],
        [-2.0 * tau * ETA_VK / d, -(1.0 + eps) * ETA_VK / d],
    )
}

fn dataset(file: &Path, name: &str) -> Vec<f64> {
    hdf5::File::open(file)
        .unwrap()
        .dataset(name)
        .unwrap()
        .read_raw::<f64>()
        .unwrap()
}

/// The largest deviation, in units of η v_K, of any gas or particle velocity component (z
/// included, whose equilibrium is 0) from the NSH values over the outputs of `dir` from time
/// `from` on.
fn nsh_error(dir: &Path, eps: f64, tau: f64, from: f64) -> f64 {
    let (u, w) = nsh(eps, tau);
    let mut worst = 0.0f64;
    let outs = numbered_outputs(dir, "nsh");
    assert!(outs.len() >= 2, "{} outputs", outs.len());
    for f in outs.iter().filter(|f| time_of(f) >= from) {
        for (name, ex) in [
            ("data/grid_0000000000/gas_velocity_x", u[0]),
            ("data/grid_0000000000/gas_velocity_y", u[1]),
            ("data/grid_0000000000/gas_velocity_z", 0.0),
            ("particles/vx", w[0]),
            ("particles/vy", w[1]),
            ("particles/vz", 0.0),
        ] {
            let v = dataset(f, name);
            assert!(!v.is_empty());
            for x in v {
                worst = worst.max((x - ex).abs() / ETA_VK);
            }
        }
    }
    worst
}

#[test]
fn nsh_equilibrium_holds_for_ten_orbits() {
    // 8 x 8 cells of 0.025 H, 4 particles per cell, Courant number 0.8 (dt = 0.02 / Omega):
    // dt / t_s from 0.02 to 2.
    let mut report = vec![];
    for eps in [0.2, 1.0, 3.0] {
        for tau in [0.01, 0.1, 1.0] {
            let dir = tmp();
            let sets = [
                format!("problem.epsilon={eps}"),
                format!("problem.tau_s={tau}"),
                "domain.n=[8,1,8]".to_string(),
            ];
            let sets: Vec<&str> = sets.iter().map(|s| s.as_str()).collect();
            run_ok(1, &problem("nsh"), &sets, dir.path());
            let e = nsh_error(dir.path(), eps, tau, 0.0);
            report.push(format!("eps {eps} tau_s {tau}: {e:.2e}"));
            assert!(
                e < 1e-3,
                "eps {eps}, tau_s {tau}: a velocity {e:.3e} eta v_K off the NSH values"
            );
        }
    }
    println!(
        "largest NSH velocity errors over 10 orbits (units of eta v_K):\n  {}",
        report.join("\n  ")
    );
}

#[test]
fn nsh_equilibrium_holds_with_an_azimuthal_dimension() {
    // The box in x-y, 8 x 8 cells on 2 ranks cut [2, 2]: the particles drift along y with the
    // shear flow, cross the shear-periodic radial faces shifted by q Omega L_x t, and deposit
    // across them through halos that follow the shift; the gas is advected by the shear.
    // A lattice of 2 x 2 particles per cell stays uniform under the shear, so NSH holds.
    let mut report = vec![];
    for eps in [0.2, 1.0, 3.0] {
        for tau in [0.01, 0.1, 1.0] {
            let dir = tmp();
            let sets = [
                format!("problem.epsilon={eps}"),
                format!("problem.tau_s={tau}"),
                "domain.n=[8,8]".to_string(),
                "domain.lo=[-0.1,-0.1]".to_string(),
                "domain.hi=[0.1,0.1]".to_string(),
                "domain.boundary=[\"periodic\",\"periodic\"]".to_string(),
                "particles.init.per_cell=[2,2]".to_string(),
                "domain.blocks=[2,2]".to_string(),
            ];
            let sets: Vec<&str> = sets.iter().map(|s| s.as_str()).collect();
            run_ok(2, &problem("nsh"), &sets, dir.path());
            let e = nsh_error(dir.path(), eps, tau, 0.0);
            report.push(format!("eps {eps} tau_s {tau}: {e:.2e}"));
            assert!(
                e < 1e-3,
                "x-y box, eps {eps}, tau_s {tau}: a velocity {e:.3e} eta v_K off the NSH values"
            );
        }
    }
    println!(
        "largest NSH velocity errors over 10 orbits in an x-y box (units of eta v_K):\n  {}",
        report.join("\n  ")
    );
}

#[test]
fn stiff_drag_relaxes_to_the_nsh_drift_with_large_steps() {
    // tau_s = 1e-3 with dt = 0.02 / Omega (dt / t_s = 20): particles kicked by +-eta v_K
    // (each cell's dust momentum unchanged) are back at the NSH drift within the first output
    // and stay there, on 2 ranks.
    for eps in [1.0, 3.0] {
        let dir = tmp();
        let sets = [
            format!("problem.epsilon={eps}"),
            "problem.tau_s=1e-3".to_string(),
            format!("problem.dust_dv={ETA_VK}"),
            "domain.n=[8,1,8]".to_string(),
            format!("time.t_end={}", ORBIT),
            format!("output.dt={}", ORBIT / 4.0),
        ];
        let sets: Vec<&str> = sets.iter().map(|s| s.as_str()).collect();
        run_ok(2, &problem("nsh"), &sets, dir.path());
        let outs = numbered_outputs(dir.path(), "nsh");
        let v0 = dataset(&outs[0], "particles/vx");
        let (_, w) = nsh(eps, 1e-3);
        assert!(
            v0.iter().all(|&v| ((v - w[0]).abs() - ETA_VK).abs() < 1e-12),
            "the kick is not in the initial particles"
        );
        let e = nsh_error(dir.path(), eps, 1e-3, 0.1);
        println!("stiff drag, eps {eps}: largest deviation after the first output {e:.2e} eta v_K");
        assert!(e < 1e-3, "eps {eps}: {e:.3e} eta v_K off the NSH drift");
    }
}

/// A scene of particles alone in the rotating frame.
const FREE: &str = r#"
[problem]
name = "dust_in_gas"

[shearing_box]
omega = 1.0
q = Q

[domain]
n = [4, 1, 4]
lo = [-1.0, -0.5, -1.0]
hi = [1.0, 0.5, 1.0]
boundary = ["periodic", "periodic", "periodic"]

[time]
t_end = T_END

[particles]
drag = "none"
max_cell_fraction = 0.05

[particles.init]
kind = "lattice"
per_cell = [1, 1, 1]
velocity = [0.01, 0.0, 0.0]

[output]
dir = "out"
dt = DT
"#;

#[test]
fn a_free_particle_keeps_its_epicycle_for_100_orbits() {
    // v_x = v0 cos(kappa t), v_y = -(2 - q) Omega / kappa v0 sin(kappa t), kappa =
    // Omega sqrt(2 (2 - q)): Keplerian (kappa = Omega) and a flat rotation curve (q = 1).
    for q in [1.5f64, 1.0] {
        let dir = tmp();
        let text = FREE
            .replace("Q", &q.to_string())
            .replace("T_END", &(100.0 * ORBIT).to_string())
            .replace("DT", &(10.0 * ORBIT / 7.0).to_string());
        let p = dir.path().join("free.toml");
        std::fs::write(&p, text).unwrap();
        let out = dir.path().join("out");
        run_ok(1, &p, &[], &out);
        let kap = (2.0 * (2.0 - q)).sqrt();
        let (v0, mut worst, mut n) = (0.01, 0.0f64, 0);
        for f in numbered_outputs(&out, "dust_in_gas") {
            let t = time_of(&f);
            let (vx, vy) = (dataset(&f, "particles/vx"), dataset(&f, "particles/vy"));
            let ex = [v0 * (kap * t).cos(), -(2.0 - q) / kap * v0 * (kap * t).sin()];
            for i in 0..vx.len() {
                let amp = (vx[i] * vx[i] + 2.0 * vy[i] * vy[i] / (2.0 - q)).sqrt();
                assert!((amp / v0 - 1.0).abs() < 1e-6, "q {q}, t {t}: amplitude {amp}");
                worst = worst.max((vx[i] - ex[0]).abs().max((vy[i] - ex[1]).abs()) / v0);
            }
            n += 1;
        }
        assert!(n >= 70, "{n} outputs");
        println!("epicycle q = {q}: largest velocity error over 100 orbits {worst:.2e} of v0");
        assert!(
            worst < 1e-6,
            "q {q}: the epicycle's phase or amplitude drifts ({worst:.3e} of v0)"
        );
    }
}

#[test]
fn bad_shearing_box_input_is_refused() {
    let nsh = problem("nsh");
    for (set, key) in [
        ("shearing_box.omega=0.0", "shearing_box.omega"),
        ("shearing_box.q=2.0", "shearing_box.q"),
        ("shearing_box.eta_vk=nan", "shearing_box.eta_vk"),
        ("shearing_box.speed=1.0", "speed"),
        ("domain.n=[1,8,8]", "radial"),
        ("particles.stopping_time=0.5", "particles.stopping_time"),
        ("problem.tau_s=-1.0", "problem.tau_s"),
        ("problem.epsilon=0.0", "problem.epsilon"),
        ("particles.backreaction=false", "particles.backreaction"),
        ("particles.init.mass=1.0", "particles.init.mass"),
        (
            "domain.boundary=[\"outflow\",\"periodic\",\"periodic\"]",
            "domain.boundary[0]",
        ),
    ] {
        assert_refused(&nsh, &["domain.n=[8,1,8]", set], key);
    }
    // nsh needs the shearing box.
    let dir = tmp();
    let text = std::fs::read_to_string(&nsh).unwrap();
    let cut = text.replace("[shearing_box]", "[shearing_boxx]");
    let p = dir.path().join("p.toml");
    std::fs::write(
        &p,
        cut.replace("[shearing_boxx]\nomega = 1.0\nq = 1.5\neta_vk = 0.05\n", ""),
    )
    .unwrap();
    let o = singleton()
        .arg(&p)
        .arg("-o")
        .arg(dir.path().join("out"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("[shearing_box]"), "{err}");
}

/// The amplitude of the mode exp(i(k x + k z)) in the particles' density, 2 |<exp(-i k.x)>|,
/// and the same of a gas field, in an output of a one-wavelength box.
fn mode_amplitudes(f: &Path, l: f64, n: usize) -> (f64, f64) {
    let k = 2.0 * std::f64::consts::PI / l;
    let (x, z) = (dataset(f, "particles/x"), dataset(f, "particles/z"));
    let (mut re, mut im) = (0.0, 0.0);
    for i in 0..x.len() {
        let ph = k * (x[i] + z[i]);
        re += ph.cos();
        im -= ph.sin();
    }
    let rho_p = 2.0 * (re * re + im * im).sqrt() / x.len() as f64;
    let ux = dataset(f, "data/grid_0000000000/gas_velocity_x");
    let (mut re, mut im) = (0.0, 0.0);
    for kz in 0..n {
        for ix in 0..n {
            let ph = k * l * ((ix as f64 + 0.5) + (kz as f64 + 0.5)) / n as f64;
            re += ux[kz * n + ix] * ph.cos();
            im -= ux[kz * n + ix] * ph.sin();
        }
    }
    (rho_p, 2.0 * (re * re + im * im).sqrt() / (n * n) as f64)
}

/// The least-squares slope of ln(a) against t.
fn log_slope(t: &[f64], a: &[f64]) -> f64 {
    let n = t.len() as f64;
    let (mt, ml) = (t.iter().sum::<f64>() / n, a.iter().map(|x| x.ln()).sum::<f64>() / n);
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for i in 0..t.len() {
        sxy += (t[i] - mt) * (a[i].ln() - ml);
        sxx += (t[i] - mt) * (t[i] - mt);
    }
    sxy / sxx
}

#[test]
fn streaming_mode_lina_grows_at_its_rate() {
    // linA of Youdin & Johansen (2007): tau_s = 0.1, eps = 3, K = 30, s = 0.4190 Omega; 32^2
    // cells per wavelength, one particle per cell, HLLC gas, amplitude 1e-5, to t = 3 / Omega
    // on 2 ranks. The rate is fitted to the particles' density mode from t = 1 on.
    let dir = tmp();
    run_ok(2, &problem("streaming_lina"), &[], dir.path());
    let l = 2.0 * std::f64::consts::PI * 0.05 / 30.0;
    let (mut t, mut ap, mut ag) = (vec![], vec![], vec![]);
    for f in numbered_outputs(dir.path(), "streaming_mode") {
        let (p, g) = mode_amplitudes(&f, l, 32);
        if time_of(&f) >= 1.0 - 1e-9 {
            t.push(time_of(&f));
            ap.push(p);
            ag.push(g);
        }
    }
    assert!(t.len() >= 4, "{} outputs after t = 1", t.len());
    let (sp, sg) = (log_slope(&t, &ap), log_slope(&t, &ag));
    println!("linA at 32^2, 1 particle per cell: growth rate {sp:.4} from the particle density, {sg:.4} from the gas u_x (0.4190)");
    assert!(
        (sp / 0.4190 - 1.0).abs() < 0.05,
        "linA grows at {sp:.4}, not 0.4190 (5%)"
    );
}

#[test]
fn streaming_2d_is_the_same_on_any_decomposition() {
    // The nonlinear scene for a short while: particles migrating across block and rank edges,
    // their deposits and the gas's frame forces, bit for bit on 1, 2 and 4 ranks.
    matrix(
        "streaming_2d",
        &problem("streaming_2d"),
        "nsh",
        &[
            "domain.n=[32,1,32]",
            "particles.init.count=1024",
            "time.t_end=0.6",
            "output.dt=0.2",
        ],
        &[(1, "[1,1,1]"), (2, "[2,1,1]"), (4, "[2,1,2]"), (4, "[1,1,4]")],
        false,
    );
}

#[test]
fn streaming_3d_is_the_same_on_any_decomposition() {
    // The 3D scene at 16^3 for a while: particles crossing the shear-periodic faces into
    // blocks along y and z of other ranks, their halos across the shifted faces, the gas's
    // remapped ghosts and flux correction, bit for bit on 1, 2 and 4 ranks.
    matrix(
        "streaming_3d",
        &problem("streaming_3d"),
        "nsh",
        &[
            "domain.n=[16,16,16]",
            "particles.init.count=4096",
            "time.t_end=0.6",
            "output.dt=0.2",
        ],
        &[
            (1, "[1,1,1]"),
            (2, "[1,2,1]"),
            (4, "[2,2,1]"),
            (4, "[1,2,2]"),
            (3, "[2,2,2]"),
        ],
        false,
    );
}

#[test]
fn the_summary_reports_the_load_of_the_ranks() {
    // The slowest rank's work over the mean (printed, never asserted against a time): 1 on
    // one rank, at least 1 and finite on two.
    for ranks in [1, 2] {
        let dir = tmp();
        run_ok(
            ranks,
            &problem("streaming_2d"),
            &["domain.n=[32,1,32]", "particles.init.count=1024", "time.t_end=0.2"],
            dir.path(),
        );
        let s = summary(dir.path());
        let l = &s["load"];
        println!("{ranks} rank(s): load {l}");
        for k in ["imbalance_first", "imbalance_last", "imbalance_run"] {
            let v = l[k].as_f64().unwrap_or_else(|| panic!("load.{k} missing: {l}"));
            assert!(v.is_finite() && v >= 1.0 - 1e-12, "load.{k} = {v}");
            if ranks == 1 {
                assert_eq!(v, 1.0, "one rank: load.{k}");
            }
        }
        let (mx, mean) = (l["work_s_max"].as_f64().unwrap(), l["work_s_mean"].as_f64().unwrap());
        assert!(mean > 0.0 && mx >= mean, "work max {mx}, mean {mean}");
    }
}
