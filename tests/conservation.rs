//! Periodic runs conserve total mass, momentum and (adiabatic gas) total energy to round-off,
//! judged by the figures of summary.json: |mass_rel_change| and |energy_rel_change| below
//! 1e-12, momentum_abs_change below 1e-12 of the momentum content of the initial state
//! (the sum of |rho v| dV over cells and components, read from output 0), or below an
//! absolute 1e-12 where the flow has no net momentum scale (Sedov).

mod common;
use common::*;
use std::path::Path;

const TOL: f64 = 1e-12;

/// Cell volume of an output (unit extent in unused dimensions).
fn cell_volume(file: &Path) -> f64 {
    let f = hdf5::File::open(file).unwrap();
    let g = f.group("simulation_parameters").unwrap();
    let lo = g.attr("domain_left_edge").unwrap().read_raw::<f64>().unwrap();
    let hi = g.attr("domain_right_edge").unwrap().read_raw::<f64>().unwrap();
    let n = g.attr("domain_dimensions").unwrap().read_raw::<i64>().unwrap();
    (0..3).map(|d| (hi[d] - lo[d]) / n[d] as f64).product()
}

/// Sum over cells and velocity components of |rho v| dV of every fluid in `file`.
fn momentum_content(file: &Path, fluids: &[&str]) -> f64 {
    let dv = cell_volume(file);
    let mut s = 0.0;
    for fl in fluids {
        let rho = field(file, &format!("{fl}_density"));
        for ax in ["x", "y", "z"] {
            let v = field(file, &format!("{fl}_velocity_{ax}"));
            s += rho.iter().zip(&v).map(|(r, v)| (r * v).abs()).sum::<f64>() * dv;
        }
    }
    s
}

struct Figures {
    mass: f64,
    momentum: f64,
    momentum_scale: f64,
    energy: f64,
    steps: u64,
}

/// Runs a periodic scene and returns its conservation figures.
fn run_periodic(ranks: usize, name: &str, sets: &[&str], fluids: &[&str]) -> Figures {
    let dir = tmp();
    run_ok(ranks, &problem(name), sets, dir.path());
    let s = summary(dir.path());
    Figures {
        mass: s["mass_rel_change"].as_f64().unwrap(),
        momentum: s["momentum_abs_change"].as_f64().unwrap(),
        momentum_scale: momentum_content(&out_file(dir.path(), name, 0), fluids),
        energy: s["energy_rel_change"].as_f64().unwrap(),
        steps: s["steps"].as_u64().unwrap(),
    }
}

/// Checks mass and (if `adiabatic`) energy to relative 1e-12, momentum to 1e-12 of the
/// initial momentum content (or absolute 1e-12 when `abs_momentum`).
fn check(label: &str, f: &Figures, adiabatic: bool, abs_momentum: bool) {
    let p_rel = f.momentum / f.momentum_scale;
    let p_note = if abs_momentum {
        "absolute bound".to_string()
    } else {
        format!("momentum content {:.3e}, relative {p_rel:.3e}", f.momentum_scale)
    };
    println!(
        "{label}: {} steps; mass_rel_change {:.3e}, momentum_abs_change {:.3e} ({p_note}), energy_rel_change {:.3e}",
        f.steps, f.mass, f.momentum, f.energy
    );
    assert!(f.steps > 10, "{label}: only {} steps", f.steps);
    assert!(f.mass.abs() < TOL, "{label}: mass_rel_change {:e}", f.mass);
    if abs_momentum {
        assert!(f.momentum < TOL, "{label}: momentum_abs_change {:e}", f.momentum);
    } else {
        assert!(f.momentum_scale > 0.0, "{label}: no momentum in the initial state");
        assert!(
            p_rel < TOL,
            "{label}: momentum_abs_change {:e} is {p_rel:e} of the momentum content {:e}",
            f.momentum,
            f.momentum_scale
        );
    }
    if adiabatic {
        assert!(f.energy.abs() < TOL, "{label}: energy_rel_change {:e}", f.energy);
    } else {
        assert_eq!(f.energy, 0.0, "{label}: energy figure without an adiabatic fluid");
    }
}

#[test]
fn sound_wave_adiabatic() {
    // Amplitude 1e-3 so that momentum is well above the round-off of the mass terms.
    let f = run_periodic(
        2,
        "sound_wave",
        &["domain.n=[128]", "problem.amplitude=1e-3", "output.dt=1e9"],
        &["gas"],
    );
    check("sound_wave adiabatic 1-D", &f, true, false);
    let f = run_periodic(
        4,
        "sound_wave",
        &[
            "domain.n=[32,32]",
            "domain.lo=[0.0,0.0]",
            "domain.hi=[1.0,1.0]",
            r#"domain.boundary=["periodic","periodic"]"#,
            r#"problem.direction="diagonal""#,
            "problem.amplitude=1e-3",
            "output.dt=1e9",
        ],
        &["gas"],
    );
    check("sound_wave adiabatic 2-D diagonal", &f, true, false);
}

#[test]
fn sound_wave_isothermal() {
    let f = run_periodic(
        2,
        "sound_wave",
        &[
            "domain.n=[128]",
            "problem.amplitude=1e-3",
            "output.dt=1e9",
            r#"fluids.gas={kind="isothermal",sound_speed=1.0}"#,
        ],
        &["gas"],
    );
    check("sound_wave isothermal 1-D", &f, false, false);
}

#[test]
fn dust_sine() {
    // Through the shock (t_s = 0.159) to 3 t_s: all the mass collects into one peak.
    let f = run_periodic(2, "dust_sine", &["domain.n=[256]", "output.dt=1e9"], &["dust"]);
    check("dust_sine 1-D", &f, false, false);
}

#[test]
fn sedov_periodic() {
    // The blast crosses the periodic faces (radius ~0.5 at t ~ 0.2) and interacts with its
    // images; net momentum stays zero.
    let f = run_periodic(
        2,
        "sedov",
        &[
            "domain.n=[64,64]",
            "domain.lo=[-0.5,-0.5]",
            "domain.hi=[0.5,0.5]",
            r#"domain.boundary=["periodic","periodic"]"#,
            "time.t_end=0.3",
            "output.dt=1e9",
        ],
        &["gas"],
    );
    check("sedov 2-D periodic", &f, true, true);
    let f = run_periodic(
        4,
        "sedov",
        &[
            "domain.n=[24,24,24]",
            r#"domain.boundary=["periodic","periodic","periodic"]"#,
            "time.t_end=0.2",
            "output.dt=1e9",
        ],
        &["gas"],
    );
    check("sedov 3-D periodic", &f, true, true);
}
