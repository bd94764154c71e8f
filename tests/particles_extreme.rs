//! The particle module at its extremes.
//!
//! Stiff drag, dt/t_s = 1 to 1e6, against exact solutions:
//! - without back-reaction (uniform gas moving at u, a constant acceleration a): every
//!   velocity follows u + a t_s + (v0 - u - a t_s) exp(-t/t_s) to round-off, never passes
//!   the terminal velocity, and reaches it (to the rounding of the interpolation weights) in
//!   the first step of a stiff run; positions stay within a bounded error of the exact path;
//! - with back-reaction, a dusty box whose particles move with two different velocities
//!   (a uniform mixture, dust-to-gas ratio 1 and 10, with and without acceleration): the mean
//!   relative velocity decays as exp(-(1 + eps) t/t_s), each particle's deviation from the
//!   dust mean as exp(-t/t_s), the centre of mass moves at eps a/(1 + eps), and the total
//!   momentum is the initial one plus M_dust a t to round-off.
//!
//! Extreme placements (particles-only scenes whose particles are listed in a CSV file; every
//! velocity and the step are binary fractions, so exact paths are exact in floating point),
//! each identical to the last bit (sorted by id) on 1, 2 and 4 ranks and several block
//! layouts, ids unique, nothing lost or duplicated:
//! - particles exactly on block edges and corners and on the low domain face, particles
//!   landing exactly on the high and low faces, moving along block edges, and crossing block
//!   and domain corners diagonally in one step (2-D and 3-D), with periodic, outflow and
//!   reflecting faces;
//! - all particles in one grid cell, without collisions, with the cell rule and with the
//!   radius rule (one aggregate with the summed mass and the centre-of-mass velocity);
//! - all particles in one block (one rank holds them all, the others none).

// Loops over dimensions index several per-dimension arrays at once.
#![allow(clippy::needless_range_loop)]

mod common;
use common::particles::*;
use common::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// One particle of a CSV list: position, velocity, mass.
type P = ([f64; 3], [f64; 3], f64);

/// The CSV text of a particle list (`{:?}` prints the shortest exact decimal).
fn csv(parts: &[P]) -> String {
    let mut s = String::from("x,y,z,vx,vy,vz,mass\n");
    for (x, v, m) in parts {
        writeln!(
            s,
            "{:?},{:?},{:?},{:?},{:?},{:?},{:?}",
            x[0], x[1], x[2], v[0], v[1], v[2], m
        )
        .unwrap();
    }
    s
}

/// Outputs of a finished run, particles sorted by id.
fn outputs(dir: &Path, base: &str) -> Vec<Parts> {
    numbered_outputs(dir, base).iter().map(|f| read_parts(f)).collect()
}

/// Total mass and momentum of a particle set, compensated sums.
fn totals(p: &Parts) -> (f64, [f64; 3]) {
    let m = fsum(&p.mass);
    let mom = [0, 1, 2].map(|q| {
        let mv: Vec<f64> = (0..p.len()).map(|i| p.mass[i] * p.v[q][i]).collect();
        fsum(&mv)
    });
    (m, mom)
}

// ---------------------------------------------------------------------------------------
// Stiff drag
// ---------------------------------------------------------------------------------------

/// Cells of the 1-D drag boxes (unit periodic box).
const NB: usize = 32;

/// A 1-D periodic dusty box of `NB` cells, isothermal gas (c_s = 1, density 1) moving at
/// `v_gas`, particles from `parts.csv`, the `[particles]` lines `particles`.
fn box_scene(dir: &Path, v_gas: f64, parts: &[P], particles: &str) -> PathBuf {
    write_file(dir, "parts.csv", &csv(parts));
    write_file(
        dir,
        "scene.toml",
        &format!(
            r#"[problem]
name = "dustybox"
rho_gas = 1.0
v_gas = [{v_gas:?}]

[domain]
n = [{NB}]
lo = [0.0]
hi = [1.0]
boundary = ["periodic"]

[time]
t_end = 1e6
cfl = 0.8

[fluids.gas]
kind = "isothermal"
sound_speed = 1.0

[particles]
kernel = "cic"
drag = "constant"
max_cell_fraction = 1.0
{particles}

[particles.init]
kind = "file"
file = "parts.csv"

[output]
dir = "out"
name = "box"
every = 1
"#
        ),
    )
}

/// Drag toward uniform gas (u = 0.25) with a constant acceleration a = 0.7 and without, for
/// dt/t_s = 1, 1e2, 1e4, 1e6 (12 steps, 2 ranks, 4 blocks): exact exponential velocities, no
/// overshoot, the terminal velocity u + a t_s in the first stiff step, positions within a
/// bounded distance of the exact path.
#[test]
fn stiff_drag_exact_relaxation_and_terminal_velocity() {
    let t0 = Instant::now();
    let u = 0.25;
    let dx = 1.0 / NB as f64;
    // The gas step: cfl dx / (c_s + sqrt(u^2 + (0.1 c_s)^2)); the particles (|v| <= 1.2,
    // one cell per step) allow more.
    let dt = 0.8 * dx / (1.0 + (u * u + 0.01f64).sqrt());
    // Particles on block edges (x = k/4), on the low face, and between, velocities -1 to 1.2.
    let parts: Vec<P> = (0..16)
        .map(|k| {
            let x = if k < 4 {
                0.25 * k as f64
            } else {
                0.0371 + 0.0597 * k as f64
            };
            ([x, 0.0, 0.0], [-1.0 + 0.147 * k as f64, 0.0, 0.0], 1e-3)
        })
        .collect();
    for a in [0.0, 0.7] {
        for ratio in [1.0, 1e2, 1e4, 1e6] {
            let ts = dt / ratio;
            let d = tmp();
            let accel = if a != 0.0 {
                format!("acceleration = [{a:?}]")
            } else {
                String::new()
            };
            let f = box_scene(d.path(), u, &parts, &format!("stopping_time = {ts:e}\n{accel}"));
            let out = tmp();
            run_ok(2, &f, &["time.max_steps=12", "domain.blocks=[4]"], out.path());
            let outs = outputs(out.path(), "box");
            assert_eq!(outs.len(), 13);
            let dt_run = outs[1].t;
            assert!((dt_run / dt - 1.0).abs() < 1e-12, "dt = {dt_run}, expected {dt}");
            let term = u + a * ts;
            let p0 = &outs[0];
            let (mut verr, mut xerr, mut over, mut first) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
            for (k, p) in outs.iter().enumerate() {
                assert_eq!(p.id, p0.id);
                let e = (-p.t / ts).exp();
                for i in 0..p.len() {
                    let (v0, v) = (p0.v[0][i], p.v[0][i]);
                    verr = verr.max((v - (term + (v0 - term) * e)).abs());
                    // Past the terminal velocity (positive: overshoot).
                    let s = (v0 - term).signum();
                    over = over.max(-s * (v - term));
                    let xe = p0.x[0][i] + term * p.t + (v0 - term) * ts * (1.0 - e);
                    xerr = xerr.max(periodic_dist(p.x[0][i], xe, 1.0));
                    if k == 1 {
                        first = first.max((v - term).abs());
                    }
                }
            }
            eprintln!(
                "stiff drag a = {a}, dt/t_s = {ratio:e}: max |v - v_exact| = {verr:.2e}, overshoot {over:.1e}, \
                 |v - (u + a t_s)| after one step {first:.2e}, max |x - x_exact| = {xerr:.2e} ({:.2e} cells)",
                xerr / dx
            );
            // Round-off of the interpolated (uniform) gas velocity and of the exponential.
            assert!(verr < 3e-16 * 16.0, "a {a} ratio {ratio}: velocity error {verr:e}");
            assert!(
                over <= 2.0 * f64::EPSILON * term.abs(),
                "a {a} ratio {ratio}: overshoot {over:e}"
            );
            if ratio >= 1e4 {
                assert!(
                    first <= 2.0 * f64::EPSILON * term.abs(),
                    "a {a} ratio {ratio}: {first:e}"
                );
            }
            // The leap-frog error of the positions: at most the displacement of the relaxation,
            // |v0 - u| min(t_s, dt/2), here below 1.2 * 0.01.
            let bound = 2.2 * (0.5 * dt).min(ts);
            assert!(
                xerr < bound,
                "a {a} ratio {ratio}: position error {xerr:e} (bound {bound:e})"
            );
            if ratio >= 1e4 {
                // The exact path's relaxation displacement (v0 - u) t_s, which the first drift
                // does not make: at most max |v0 - u - a t_s| t_s.
                let dev = p0.v[0].iter().map(|v| (v - term).abs()).fold(0.0, f64::max);
                assert!(
                    xerr < dev * ts * (1.0 + 1e-9),
                    "a {a} ratio {ratio}: stiff position error {xerr:e}"
                );
            }
        }
    }
    eprintln!("stiff drag: {:.1} s", t0.elapsed().as_secs_f64());
}

/// Exact dusty box of a uniform mixture: mean dust velocity V, gas velocity U, per particle
/// deviation from the dust mean. Returns (U, V) at t.
fn dustybox_exact(eps: f64, v0: f64, a: f64, ts: f64, t: f64) -> (f64, f64) {
    let k = 1.0 + eps;
    let vcm = eps * v0 / k + eps * a * t / k;
    let w_inf = a * ts / k;
    let w = w_inf + (v0 - w_inf) * (-k * t / ts).exp();
    (vcm - eps * w / k, vcm + w / k)
}

/// Back-reaction in the stiff limit, a dusty box of two interleaved particle populations
/// (1.5 and 0.5, dust mean 1, gas at rest), eps = 1 and 10, a = 0 and 0.5, dt/t_s = 1 to 1e6:
/// the exact solution of the N + 1 coupled equations (one population does not drag the
/// other along), total momentum P0 + M_dust a t.
#[test]
fn stiff_backreaction_dustybox() {
    let t0 = Instant::now();
    let dx = 1.0 / NB as f64;
    // The first step is limited by the particles (one cell at |v| = 1.5).
    let dt0 = dx / 1.5;
    for eps in [1.0, 10.0] {
        let m = eps * dx / 2.0;
        let parts: Vec<P> = (0..NB)
            .flat_map(|i| {
                [
                    ([(i as f64 + 0.25) * dx, 0.0, 0.0], [1.5, 0.0, 0.0], m),
                    ([(i as f64 + 0.75) * dx, 0.0, 0.0], [0.5, 0.0, 0.0], m),
                ]
            })
            .collect();
        for a in [0.0, 0.5] {
            for ratio in [1.0, 1e2, 1e4, 1e6] {
                let ts = dt0 / ratio;
                let d = tmp();
                let accel = if a != 0.0 {
                    format!("acceleration = [{a:?}]")
                } else {
                    String::new()
                };
                let f = box_scene(
                    d.path(),
                    0.0,
                    &parts,
                    &format!("stopping_time = {ts:e}\nbackreaction = true\n{accel}"),
                );
                let out = tmp();
                run_ok(2, &f, &["time.max_steps=10", "domain.blocks=[4]"], out.path());
                let files = numbered_outputs(out.path(), "box");
                let (mut verr, mut uerr, mut perr, mut spread1) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
                let mut p_init = 0.0;
                let mut ratio1 = 0.0;
                for (k, file) in files.iter().enumerate() {
                    let p = read_parts(file);
                    let t = p.t;
                    let (ue, ve) = dustybox_exact(eps, 1.0, a, ts, t);
                    let dev = 0.5 * (-t / ts).exp();
                    for i in 0..p.len() {
                        let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
                        verr = verr.max((p.v[0][i] - (ve + sign * dev)).abs());
                    }
                    let ug = field(file, "gas_velocity_x");
                    let rg = field(file, "gas_density");
                    for &x in &ug {
                        uerr = uerr.max((x - ue).abs());
                    }
                    let gm: Vec<f64> = rg.iter().zip(&ug).map(|(r, u)| r * u * dx).collect();
                    let ptot = fsum(&gm) + totals(&p).1[0];
                    if k == 0 {
                        p_init = ptot;
                    }
                    perr = perr.max((ptot - (p_init + eps * a * t)).abs());
                    if k == 1 {
                        ratio1 = t / ts;
                        let (lo, hi) = p.v[0]
                            .iter()
                            .fold((f64::MAX, f64::MIN), |(l, h), &v| (l.min(v), h.max(v)));
                        spread1 = hi - lo;
                    }
                }
                eprintln!(
                    "back-reaction eps = {eps}, a = {a}, dt/t_s = {ratio1:.3e}: max |v - v_exact| = {verr:.2e}, \
                     |u - u_exact| = {uerr:.2e}, |P - P_exact| = {perr:.2e}, dust velocity spread after one step {spread1:.2e}"
                );
                assert!(
                    verr < 2e-15 && uerr < 5e-16 * (1.0 + eps),
                    "eps {eps} a {a} ratio {ratio}: {verr:e} {uerr:e}"
                );
                assert!(
                    perr < 1e-15 * (1.0 + eps),
                    "eps {eps} a {a} ratio {ratio}: momentum {perr:e}"
                );
                if ratio >= 1e4 {
                    // One velocity for all the dust after the first step.
                    assert!(
                        spread1 < 4.0 * f64::EPSILON,
                        "eps {eps} a {a} ratio {ratio}: spread {spread1:e}"
                    );
                }
            }
        }
    }
    eprintln!("stiff back-reaction: {:.1} s", t0.elapsed().as_secs_f64());
}

/// The stiff two-population box (eps = 10, dt/t_s = 1e6) on 1, 2 and 4 ranks and 1 to 8
/// blocks: the same bits.
#[test]
fn stiff_backreaction_independent_of_decomposition() {
    let dx = 1.0 / NB as f64;
    let m = 10.0 * dx / 2.0;
    let parts: Vec<P> = (0..NB)
        .flat_map(|i| {
            [
                ([(i as f64 + 0.3) * dx, 0.0, 0.0], [1.5 + 0.01 * i as f64, 0.0, 0.0], m),
                ([(i as f64 + 0.75) * dx, 0.0, 0.0], [0.5, 0.0, 0.0], 0.5 * m),
            ]
        })
        .collect();
    let d = tmp();
    let ts = dx / 1.5 * 1e-6;
    let f = box_scene(
        d.path(),
        0.1,
        &parts,
        &format!("stopping_time = {ts:e}\nbackreaction = true\nacceleration = [0.5]"),
    );
    matrix(
        "stiff back-reaction",
        &f,
        "box",
        &["time.max_steps=8"],
        &[(1, "[1]"), (2, "[2]"), (2, "[8]"), (4, "[4]"), (4, "[8]")],
        false,
    );
}

// ---------------------------------------------------------------------------------------
// Extreme placements
// ---------------------------------------------------------------------------------------

/// A particles-only scene on the unit box with `n` cells per dimension (`nd` dimensions),
/// faces `bc`, the particles of `parts`, `[particles]` lines `extra`, outputs every step.
fn free_scene(dir: &Path, nd: usize, n: usize, bc: &str, parts: &[P], t_end: f64, extra: &str) -> PathBuf {
    write_file(dir, "parts.csv", &csv(parts));
    let list = |s: &str| vec![s; nd].join(", ");
    write_file(
        dir,
        "scene.toml",
        &format!(
            r#"[problem]
name = "dust_in_gas"

[domain]
n = [{}]
lo = [{}]
hi = [{}]
boundary = [{}]

[time]
t_end = {t_end:?}

[particles]
{extra}

[particles.init]
kind = "file"
file = "parts.csv"

[output]
dir = "out"
name = "ext"
every = 1
"#,
            list(&n.to_string()),
            list("0.0"),
            list("1.0"),
            list(&format!("\"{bc}\""))
        ),
    )
}

/// The exact straight-line position and velocity along one dimension after `t` from `x0`
/// with `v0` between the faces of the unit interval: periodic wrap, mirror, or None when
/// the path reached x >= 1 or x < 0 (outflow: a particle exactly on the high face is
/// outside, one exactly on the low face inside).
fn exact_1d(bc: &str, x0: f64, v0: f64, t: f64) -> Option<(f64, f64)> {
    match bc {
        "periodic" => Some((wrap(x0 + v0 * t, 0.0, 1.0), v0)),
        // Landing exactly on the high face: mirrored at once (and put just inside).
        "reflecting" if (x0 + v0 * t).rem_euclid(2.0) == 1.0 => Some((1.0, -v0.abs())),
        "reflecting" => Some(mirrored(x0, v0, t, 0.0, 1.0)),
        _ => {
            let x = x0 + v0 * t;
            (0.0..1.0).contains(&x).then_some((x, v0))
        }
    }
}

/// Checks every output of a run against the exact paths (outflow: the particles whose path
/// left the box are exactly the ones missing, `lost` of them in all) and returns the largest
/// position error (0 for the binary-fraction scenes, a few ulps near a reflecting high face,
/// where a particle exactly on the face is put just inside).
fn check_paths(label: &str, outs: &[Parts], nd: usize, bc: &str, lost: u64) -> f64 {
    let p0 = &outs[0];
    let mut err = 0.0f64;
    let mut gone = std::collections::BTreeSet::new();
    for p in outs {
        for i in 0..p0.len() {
            let id = p0.id[i];
            let ex: Option<Vec<(f64, f64)>> = (0..nd).map(|d| exact_1d(bc, p0.x[d][i], p0.v[d][i], p.t)).collect();
            // Once out, always out (outflow).
            let ex = if gone.contains(&id) { None } else { ex };
            match (ex, p.find(id)) {
                (Some(e), Some(j)) => {
                    for d in 0..nd {
                        err = err.max((p.x[d][j] - e[d].0).abs());
                        assert_eq!(p.v[d][j], e[d].1, "{label}: id {id} velocity along {d} at t = {}", p.t);
                        assert!((0.0..1.0).contains(&p.x[d][j]), "{label}: id {id} at {}", p.x[d][j]);
                    }
                }
                (None, None) => {
                    gone.insert(id);
                }
                (e, q) => panic!(
                    "{label}: particle id {id} at t = {}: exact path {e:?}, in the output: {:?}",
                    p.t,
                    q.map(|j| [p.x[0][j], p.x[1][j], p.x[2][j]])
                ),
            }
        }
        assert_eq!(p.len() + gone.len(), p0.len(), "{label}: count at t = {}", p.t);
    }
    assert_eq!(gone.len() as u64, lost, "{label}: particles_lost");
    err
}

/// Layouts of the 2-D scenes: (ranks, blocks).
const L2: [(usize, &str); 5] = [(1, "[1,1]"), (2, "[2,1]"), (2, "[2,2]"), (4, "[2,2]"), (4, "[4,4]")];

/// The particles of the edge and corner scene on the unit square (16 cells, dx = 1/16):
/// speeds 0, 1/2 and 1 and a step of 1/32 (half a cell at speed 1), so every path is exact.
fn edge_particles() -> Vec<P> {
    let q = 1.0 / 64.0;
    let e = 1.0 / 32.0;
    let mut v: Vec<P> = Vec::new();
    let mut add = |x: [f64; 2], vel: [f64; 2]| v.push(([x[0], x[1], 0.0], [vel[0], vel[1], 0.0], 1.0 + v.len() as f64));
    // At rest on block edges and corners of the [2,2] and [4,4] layouts, and on the low faces.
    for x in [0.0, 0.25, 0.5, 0.75] {
        add([x, 0.5], [0.0, 0.0]);
        add([0.5, x + 0.125], [0.0, 0.0]);
    }
    add([0.25, 0.75], [0.0, 0.0]);
    add([0.0, 0.0], [0.0, 0.0]);
    // Landing exactly on the high and low faces after one step, and on block edges.
    add([1.0 - e, 0.3], [1.0, 0.0]);
    add([0.6, 1.0 - e], [0.0, 1.0]);
    add([e, 0.4], [-1.0, 0.0]);
    add([0.7, e], [0.0, -1.0]);
    add([0.5 - e, 0.2], [1.0, 0.0]);
    add([0.75 + e, 0.9], [-1.0, 0.0]);
    // Starting on the faces and moving out.
    add([0.0, 0.55], [-1.0, 0.0]);
    add([0.45, 0.0], [0.5, -1.0]);
    // Along block edges.
    add([0.5, 0.1], [0.0, 1.0]);
    add([0.3, 0.25], [-0.5, 0.0]);
    // Diagonally through block corners: across in one step, and onto the corner exactly.
    add([0.5 - q, 0.5 - q], [1.0, 1.0]);
    add([0.5 - e, 0.5 - e], [1.0, 1.0]);
    add([0.25 + q, 0.75 - q], [-1.0, 1.0]);
    add([0.75 + e, 0.25 + e], [-1.0, -1.0]);
    add([0.25 - q, 0.25 + q], [1.0, -1.0]);
    // Diagonally through the domain's corners.
    add([q, q], [-1.0, -1.0]);
    add([1.0 - q, 1.0 - q], [1.0, 1.0]);
    add([1.0 - e, e], [1.0, -1.0]);
    add([0.0, 1.0 - q], [-0.5, 1.0]);
    v
}

/// Particles on block edges and corners and on the domain faces, landing on them exactly and
/// crossing corners diagonally, with periodic, outflow and reflecting faces: exact paths,
/// nothing lost or duplicated (outflow: exactly the particles that left), the same bits on
/// every layout.
#[test]
fn edges_faces_and_corners_2d() {
    let parts = edge_particles();
    for bc in ["periodic", "outflow", "reflecting"] {
        let d = tmp();
        // 40 steps of 1/32: each moving particle crosses the box (and the corners) once or more.
        let f = free_scene(d.path(), 2, 16, bc, &parts, 1.25, "max_cell_fraction = 0.5");
        let sum = matrix(&format!("edges {bc}"), &f, "ext", &[], &L2, bc == "outflow");
        let out = tmp();
        run_ok(1, &f, &[], out.path());
        let outs = outputs(out.path(), "ext");
        if bc != "outflow" {
            assert_eq!(sum["steps"].as_u64(), Some(40));
        }
        assert!((outs[1].t - 1.0 / 32.0).abs() == 0.0, "step {}", outs[1].t);
        let lost = sum["particles_lost"].as_u64().unwrap();
        let err = check_paths(&format!("edges {bc}"), &outs, 2, bc, lost);
        eprintln!(
            "edges and corners 2-D, {bc}: {} particles, {lost} lost, max |x - x_exact| = {err:.1e}",
            parts.len()
        );
        let tol = if bc == "reflecting" { 4.0 * f64::EPSILON } else { 0.0 };
        assert!(err <= tol, "{bc}: position error {err:e}");
        if bc == "outflow" {
            assert!(lost >= 10, "{lost}");
        } else {
            assert_eq!(lost, 0);
        }
    }
}

/// 3-D: particles through the corner of 8 blocks (across it in one step and onto it
/// exactly), along block edges, and through the domain's corner, on 1, 2 and 4 ranks.
#[test]
fn block_corners_3d() {
    let (q, e) = (1.0 / 32.0, 1.0 / 16.0);
    let mut parts: Vec<P> = Vec::new();
    let mut add = |x: [f64; 3], v: [f64; 3]| parts.push((x, v, 0.5 + parts.len() as f64));
    add([0.5 - q; 3], [1.0; 3]);
    add([0.5 - e; 3], [1.0; 3]);
    add([0.5 + q, 0.5 - q, 0.5 + q], [-1.0, 1.0, -1.0]);
    add([0.5 + e, 0.5 + e, 0.5 - e], [-1.0, -1.0, 1.0]);
    add([0.5, 0.5, 0.1], [0.0, 0.0, 1.0]);
    add([0.5, 0.5, 0.5], [0.0, 0.0, 0.0]);
    add([q; 3], [-1.0; 3]);
    add([1.0 - e, e, 1.0 - e], [1.0, -1.0, 1.0]);
    add([0.0, 0.0, 0.0], [-0.5, 0.5, -1.0]);
    let layouts = [(1, "[1,1,1]"), (2, "[2,2,2]"), (4, "[2,2,2]"), (4, "[2,1,2]")];
    for bc in ["periodic", "outflow", "reflecting"] {
        let d = tmp();
        // dx = 1/8, a step of 1/16 at speed 1: 24 steps.
        let f = free_scene(d.path(), 3, 8, bc, &parts, 1.5, "max_cell_fraction = 0.5");
        let sum = matrix(&format!("corners 3-D {bc}"), &f, "ext", &[], &layouts, bc == "outflow");
        let out = tmp();
        run_ok(2, &f, &["domain.blocks=[2,2,2]"], out.path());
        let outs = outputs(out.path(), "ext");
        let lost = sum["particles_lost"].as_u64().unwrap();
        let err = check_paths(&format!("corners 3-D {bc}"), &outs, 3, bc, lost);
        eprintln!("block corners 3-D, {bc}: {lost} lost, max |x - x_exact| = {err:.1e}");
        let tol = if bc == "reflecting" { 4.0 * f64::EPSILON } else { 0.0 };
        assert!(err <= tol, "{bc}: position error {err:e}");
    }
}

/// A particle exactly on the high face cannot be given: the domain is [lo, hi) (bad input,
/// exit 2, the message names the particle).
#[test]
fn particle_on_the_high_face_is_bad_input() {
    let d = tmp();
    let parts = [([0.5, 0.5, 0.0], [0.0; 3], 1.0), ([1.0, 0.25, 0.0], [0.0; 3], 1.0)];
    let f = free_scene(d.path(), 2, 16, "periodic", &parts, 0.1, "");
    let out = tmp();
    let o = run_raw(1, &f, &[], &out.path().join("o"));
    assert_eq!(o.status.code(), Some(2));
    let msg = String::from_utf8_lossy(&o.stderr);
    assert!(msg.contains("particle 1 lies outside the domain"), "{msg}");
    assert!(!out.path().join("o").exists());
}

/// All particles in one cell, (7, 7) of 16 x 16, next to the corner of the [2,2] blocks: 40
/// particles, 10 of them at exactly one point, unequal masses, slow random velocities
/// (a quarter of a cell per step at most: they stay in the cell during the first step).
fn one_cell_particles() -> Vec<P> {
    let dx = 1.0 / 16.0;
    let mut s = 7u64;
    let mut rnd = move || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..40)
        .map(|k| {
            let x = if k < 10 {
                [7.5 * dx, 7.5 * dx]
            } else {
                [(7.3 + 0.4 * rnd()) * dx, (7.3 + 0.4 * rnd()) * dx]
            };
            let v = [0.2 * (rnd() - 0.5), 0.2 * (rnd() - 0.5)];
            ([x[0], x[1], 0.0], [v[0], v[1], 0.0], 0.5 + rnd())
        })
        .collect()
}

/// All particles in one cell: without collisions they keep their number; with the cell rule
/// and with the radius rule (1.5 cells) they are one aggregate after the first step, id 0,
/// 40 monomers, the summed mass and the momentum of the set (to round-off). The same bits
/// on every layout.
#[test]
fn all_particles_in_one_cell() {
    let parts = one_cell_particles();
    let m0: f64 = fsum(&parts.iter().map(|p| p.2).collect::<Vec<_>>());
    let mut mom0 = [0.0; 2];
    for q in 0..2 {
        mom0[q] = fsum(&parts.iter().map(|p| p.2 * p.1[q]).collect::<Vec<_>>());
    }
    for mode in ["none", "cell", "radius"] {
        let d = tmp();
        let extra = format!(
            "max_cell_fraction = 0.25\n\n[particles.sticking]\nmode = \"{mode}\"{}",
            if mode == "radius" { "\nradius_cells = 1.5" } else { "" }
        );
        let f = free_scene(d.path(), 2, 16, "periodic", &parts, 0.5, &extra);
        let sum = matrix(
            &format!("one cell, {mode}"),
            &f,
            "ext",
            &["time.max_steps=6"],
            &L2,
            mode != "none",
        );
        let out = tmp();
        run_ok(4, &f, &["time.max_steps=6", "domain.blocks=[4,4]"], out.path());
        let outs = outputs(out.path(), "ext");
        let mut worst = (0.0f64, 0.0f64);
        for p in &outs {
            let (m, mom) = totals(p);
            worst.0 = worst.0.max((m / m0 - 1.0).abs());
            worst.1 = worst.1.max((mom[0] - mom0[0]).abs().max((mom[1] - mom0[1]).abs()));
            assert_eq!(p.monomers.iter().sum::<u64>(), 40);
        }
        let p1 = &outs[1];
        eprintln!(
            "one cell, {mode}: {} particles after one step, {} at the end, mass rel. change {:.1e}, momentum change {:.1e}, \
             sticking {}",
            p1.len(),
            outs.last().unwrap().len(),
            worst.0,
            worst.1,
            sum["sticking"]
        );
        // Round-off of sums of 40 terms.
        let scale: f64 = parts.iter().map(|p| p.2 * (p.1[0].abs() + p.1[1].abs())).sum();
        assert!(
            worst.0 < 4.0 * f64::EPSILON && worst.1 < 2.0 * f64::EPSILON * scale,
            "{mode}: {worst:?}"
        );
        if mode == "none" {
            assert!(outs.iter().all(|p| p.len() == 40));
        } else {
            assert_eq!(p1.len(), 1, "{mode}");
            assert_eq!((p1.id[0], p1.monomers[0]), (0, 40));
            assert!((p1.mass[0] / m0 - 1.0).abs() < 4.0 * f64::EPSILON);
            for q in 0..2 {
                assert!(
                    (p1.v[q][0] - mom0[q] / m0).abs() < 2.0 * f64::EPSILON * scale / m0,
                    "{mode}: velocity {}",
                    p1.v[q][0]
                );
            }
            assert_eq!(sum["sticking"]["merges"].as_u64(), Some(39));
        }
    }
}

/// All particles in one block's region ([0, 1/2)^2 of the unit square: one of 4 blocks, 4 of
/// 16), fast enough to spread over the box: ranks that start with none, or end with none,
/// with and without the radius rule.
#[test]
fn all_particles_in_one_block() {
    for mode in ["none", "radius"] {
        let d = tmp();
        write_file(
            d.path(),
            "scene.toml",
            &format!(
                r#"[problem]
name = "dust_in_gas"

[domain]
n = [16, 16]
lo = [0.0, 0.0]
hi = [1.0, 1.0]
boundary = ["periodic", "outflow"]

[time]
t_end = 0.5

[particles]
max_cell_fraction = 0.5

[particles.init]
kind = "random"
count = 300
region_lo = [0.0, 0.0]
region_hi = [0.5, 0.5]
velocity = [0.2, 0.3]
velocity_spread = 1.0
seed = 4

[particles.sticking]
mode = "{mode}"
radius_cells = 0.5

[output]
dir = "out"
name = "ext"
every = 4
"#
            ),
        );
        let f = d.path().join("scene.toml");
        // The count changes: outflow faces along y (and collisions).
        let sum = matrix(&format!("one block, {mode}"), &f, "ext", &[], &L2, true);
        let lost = sum["particles_lost"].as_u64().unwrap();
        let merges = sum["sticking"]["merges"].as_u64().unwrap_or(0);
        eprintln!(
            "one block, {mode}: {} particles at the end, {lost} lost, {merges} merges",
            sum["particles"]
        );
        assert_eq!(sum["particles"].as_u64().unwrap() + lost + merges, 300);
        assert!(lost > 0);
    }
}
