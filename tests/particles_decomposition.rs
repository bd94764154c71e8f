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
        "particles.sticking.mode=\"none\"",
    ];
    matrix(
        "dust_in_gas 64^2 CIC",
        &problem("dust_in_gas"),
        "dust_in_gas",
        &sets,
        L2D,
        false,
    );
    let sets = [
        "domain.n=[32,32]",
        "particles.init.count=300",
        "particles.kernel=\"ngp\"",
        "particles.init.velocity_spread=3.0",
        "time.t_end=0.4",
        "particles.sticking.mode=\"none\"",
    ];
    matrix(
        "dust_in_gas 32^2 NGP",
        &problem("dust_in_gas"),
        "dust_in_gas",
        &sets,
        &[(1, "[1,1]"), (2, "[1,2]"), (4, "[4,4]")],
        false,
    );
}

/// The particles with back-reaction on a gas advanced by the HLLC sweeps.
#[test]
fn dust_in_gas_on_hllc_gas() {
    let sets = [
        "domain.n=[48,48]",
        "particles.init.count=400",
        "particles.init.mass=2.5e-5",
        "time.t_end=0.5",
        "particles.sticking.mode=\"none\"",
        "particles.backreaction=true",
        "scheme.flux=\"hllc\"",
    ];
    matrix(
        "dust_in_gas 48^2 CIC, hllc gas",
        &problem("dust_in_gas"),
        "dust_in_gas",
        &sets,
        L2D,
        false,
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
        "particles.sticking.mode=\"none\"",
    ];
    matrix(
        "dust_in_gas 16^3 TSC",
        &problem("dust_in_gas"),
        "dust_in_gas",
        &sets,
        &[(1, "[1,1,1]"), (2, "[2,1,2]"), (4, "[2,2,2]")],
        false,
    );
}

/// Back-reaction with the TSC kernel in 3D: 27-cell deposits across block and rank corners,
/// periodic images on every face.
#[test]
fn dust_in_gas_3d_tsc_backreaction() {
    let sets = [
        "domain.n=[16,16,16]",
        "domain.lo=[0.0,0.0,0.0]",
        "domain.hi=[1.0,1.0,1.0]",
        "domain.boundary=[\"periodic\",\"periodic\",\"periodic\"]",
        "particles.kernel=\"tsc\"",
        "particles.init.count=2000",
        "particles.init.mass=2e-5",
        "particles.init.velocity_spread=2.0",
        "particles.backreaction=true",
        "time.t_end=0.5",
        "particles.sticking.mode=\"none\"",
    ];
    matrix(
        "dust_in_gas 16^3 TSC, back-reaction",
        &problem("dust_in_gas"),
        "dust_in_gas",
        &sets,
        &[(1, "[1,1,1]"), (2, "[2,1,2]"), (3, "[2,2,2]"), (4, "[1,4,2]")],
        false,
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
    matrix("sound wave + drag, TSC", &f, "wave", &[], L2D, false);
    matrix(
        "sound wave + drag, CIC",
        &f,
        "wave",
        &["particles.kernel=\"cic\""],
        &[(1, "[1,1]"), (4, "[4,4]")],
        false,
    );
}
