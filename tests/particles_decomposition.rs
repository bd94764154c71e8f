//! Decomposition independence of runs with particles: the same scene on 1, 2 and 4 ranks
//! and different block layouts writes the same particles (sorted by id: ids, masses,
//! monomers, positions, velocities) and the same grid fields, to the last bit, in every
//! output.
//!
//! Scenes: the shipped dust_in_gas (at 64^2 with 400 particles, CIC, uniform gas moving
//! along y), the same in 3-D with the TSC kernel and in 2-D with NGP, and a sound wave along
//! the diagonal of a 2-D box with drag (the gas velocity varies in space and time, so the
//! interpolation reads ghost cells that must hold the neighbours' current values).

mod common;
use common::particles::*;
use common::*;
use std::path::Path;
use std::time::Instant;

fn matrix(label: &str, file: &Path, base: &str, sets: &[&str], layouts: &[(usize, &str)]) {
    let t0 = Instant::now();
    let run = |(ranks, blocks): (usize, &str)| {
        let dir = tmp();
        let b = format!("domain.blocks={blocks}");
        let mut s = sets.to_vec();
        s.push(&b);
        run_ok(ranks, file, &s, dir.path());
        let files = numbered_outputs(dir.path(), base);
        let sm = summary(dir.path());
        (dir, files, sm)
    };
    let (ref_dir, ref_files, ref_sum) = run(layouts[0]);
    assert!(ref_files.len() >= 3, "{label}: {} outputs", ref_files.len());
    let ref_parts: Vec<Parts> = ref_files.iter().map(|f| read_parts(f)).collect();
    let n0 = ref_parts[0].len();
    assert!(n0 > 0);
    for p in &ref_parts {
        assert_eq!(p.len(), n0, "{label}: particle count changed");
    }
    for &l in &layouts[1..] {
        let (_dir, files, sm) = run(l);
        assert_eq!(files.len(), ref_files.len(), "{label} {l:?}: number of outputs");
        assert_eq!(sm["steps"], ref_sum["steps"], "{label} {l:?}: steps");
        assert_eq!(sm["particles"], ref_sum["particles"], "{label} {l:?}: particles");
        for (k, (a, f)) in ref_parts.iter().zip(&files).enumerate() {
            let what = format!("{label}: {l:?} vs {:?}, output {k}", layouts[0]);
            assert_parts_bitwise(a, &read_parts(f), &what);
            assert_bitwise(&ref_files[k], f, &what);
        }
    }
    drop(ref_dir);
    eprintln!(
        "{label}: {n0} particles, {} steps, {} outputs, {} layouts identical, {:.1} s",
        ref_sum["steps"],
        ref_files.len(),
        layouts.len(),
        t0.elapsed().as_secs_f64()
    );
}

const L2D: &[(usize, &str)] = &[
    (1, "[1,1]"),
    (1, "[4,4]"),
    (2, "[2,1]"),
    (2, "[4,4]"),
    (4, "[2,2]"),
    (4, "[4,2]"),
];

#[test]
fn dust_in_gas_shipped_2d() {
    let sets = [
        "domain.n=[64,64]",
        "particles.init.count=400",
        "particles.init.mass=2.5e-5",
        "time.t_end=0.6",
    ];
    matrix(
        "dust_in_gas 64^2 CIC",
        &problem("dust_in_gas"),
        "dust_in_gas",
        &sets,
        L2D,
    );
    let sets = [
        "domain.n=[32,32]",
        "particles.init.count=300",
        "particles.kernel=\"ngp\"",
        "particles.init.velocity_spread=3.0",
        "time.t_end=0.4",
    ];
    matrix(
        "dust_in_gas 32^2 NGP",
        &problem("dust_in_gas"),
        "dust_in_gas",
        &sets,
        &[(1, "[1,1]"), (2, "[1,2]"), (4, "[4,4]")],
    );
}

#[test]
fn dust_in_gas_3d_tsc() {
    let sets = [
        "domain.n=[16,16,16]",
        "domain.lo=[0.0,0.0,0.0]",
        "domain.hi=[1.0,1.0,1.0]",
        "domain.boundary=[\"periodic\",\"periodic\",\"periodic\"]",
        "particles.kernel=\"tsc\"",
        "particles.init.count=300",
        "particles.init.velocity_spread=2.0",
        "time.t_end=1.0",
    ];
    matrix(
        "dust_in_gas 16^3 TSC",
        &problem("dust_in_gas"),
        "dust_in_gas",
        &sets,
        &[(1, "[1,1,1]"), (2, "[2,1,2]"), (4, "[2,2,2]")],
    );
}

/// A sound wave of relative amplitude 0.1 along the diagonal, with drag (t_s = 0.02): the
/// particles sample a gas velocity that varies over the blocks and in time.
#[test]
fn sound_wave_with_drag() {
    let d = tmp();
    let f = write_file(
        d.path(),
        "scene.toml",
        r#"[problem]
name = "sound_wave"
amplitude = 0.1
direction = "diagonal"

[domain]
n = [32, 32]
lo = [0.0, 0.0]
hi = [1.0, 1.0]
boundary = ["periodic", "periodic"]

[time]
t_end = 1.0

[fluids.gas]
kind = "isothermal"
sound_speed = 1.0

[particles]
kernel = "tsc"
drag = "constant"
stopping_time = 0.02

[particles.init]
kind = "random"
count = 500
velocity_spread = 1.0
seed = 4

[output]
dir = "out"
name = "wave"
dt = 0.2
"#,
    );
    matrix("sound wave + drag, TSC", &f, "wave", &[], L2D);
    matrix(
        "sound wave + drag, CIC",
        &f,
        "wave",
        &["particles.kernel=\"cic\""],
        &[(1, "[1,1]"), (4, "[4,4]")],
    );
}
