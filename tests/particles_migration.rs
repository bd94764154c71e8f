//! Particle migration between blocks and ranks: particles-only scenes (no fluid, no drag,
//! straight-line motion) with random positions and fast random velocities, so that every
//! particle crosses block and rank boundaries (faces, edges, corners) and periodic wraps
//! many times over a few hundred steps.
//!
//! Checked in every output: the same set of ids, the same count, masses and monomer counts
//! as at the start; all positions inside the domain; positions on the exact straight-line
//! path (wrapped, mirrored or cut off by the faces); and the particle states identical to the
//! last bit across 1, 2 and 4 ranks and several block layouts. Outflow faces remove
//! particles (counted in `particles_lost`, count(end) + lost = count(start), exactly the
//! particles whose path left the domain); reflecting faces lose none and mirror positions
//! and velocities (with a hand-computed 1-D trajectory).

// Loops over dimensions index several per-dimension arrays at once.
#![allow(clippy::needless_range_loop)]

mod common;
use common::particles::*;
use common::*;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// A particles-only scene: `n` cells on the unit box, faces `boundary` (a TOML array),
/// `count` random particles with velocity components within +-`spread`, `frac` of a cell
/// per step, outputs every `every` steps.
#[allow(clippy::too_many_arguments)]
fn scene(dir: &Path, n: &str, boundary: &str, count: u64, spread: f64, frac: f64, t_end: f64, every: u64) -> PathBuf {
    let nd = n.split(',').count();
    let lo = vec!["0.0"; nd].join(", ");
    let hi = vec!["1.0"; nd].join(", ");
    write_file(
        dir,
        "scene.toml",
        &format!(
            r#"[problem]
name = "dust_in_gas"

[domain]
n = {n}
lo = [{lo}]
hi = [{hi}]
boundary = {boundary}

[time]
t_end = {t_end}

[particles]
max_cell_fraction = {frac}

[particles.init]
kind = "random"
count = {count}
velocity_spread = {spread}
seed = 11

[output]
dir = "out"
name = "mig"
every = {every}
"#
        ),
    )
}

/// One finished run: its folder, its outputs (particles sorted by id) and its summary.
struct Run {
    _dir: tempfile::TempDir,
    outs: Vec<Parts>,
    sum: serde_json::Value,
}

fn run_layout(file: &Path, ranks: usize, blocks: &str) -> Run {
    let dir = tmp();
    let b = format!("domain.blocks={blocks}");
    run_ok(ranks, file, &[&b], dir.path());
    let files = numbered_outputs(dir.path(), "mig");
    assert!(files.len() >= 3, "{blocks} on {ranks}: only {} outputs", files.len());
    let outs = files.iter().map(|f| read_parts(f)).collect();
    let sum = summary(dir.path());
    assert_eq!(sum["ranks"].as_u64(), Some(ranks as u64));
    Run { _dir: dir, outs, sum }
}

/// The face kinds of one dimension.
#[derive(Clone, Copy, PartialEq, Debug)]
enum Faces {
    Periodic,
    Outflow,
    Reflecting,
    /// Reflecting at lo, outflow at hi.
    ReflOut,
    /// Outflow at lo, reflecting at hi.
    OutRefl,
}

/// Where the exact straight-line path from `x0` with `v0` is after `t` on the unit interval
/// with faces `f`: `Some((x, v))`, or `None` if it left through an outflow face. Also
/// returns how close the path came to deciding otherwise (distance of the decisive
/// position from the outflow face), to skip particles decided by round-off.
fn exact_1d(f: Faces, x0: f64, v0: f64, t: f64) -> (Option<(f64, f64)>, f64) {
    let y = x0 + v0 * t;
    match f {
        Faces::Periodic => (Some((wrap(y, 0.0, 1.0), v0)), f64::INFINITY),
        Faces::Reflecting => (Some(mirrored(x0, v0, t, 0.0, 1.0)), f64::INFINITY),
        Faces::Outflow => {
            let m = y.abs().min((y - 1.0).abs());
            (((0.0..1.0).contains(&y)).then_some((y, v0)), m)
        }
        Faces::ReflOut => {
            // Folded at lo: X = |y|, lost once X reaches 1 (X is convex in time, so at the end).
            let x = y.abs();
            let v = if y < 0.0 { -v0 } else { v0 };
            ((x < 1.0).then_some((x, v)), (x - 1.0).abs())
        }
        Faces::OutRefl => {
            let x = 1.0 - (1.0 - y).abs();
            let v = if y > 1.0 { -v0 } else { v0 };
            ((x >= 0.0).then_some((x, v)), x.abs())
        }
    }
}

/// Checks a run against the exact paths of the initial particles: survivors and losses,
/// positions and velocities (to `tol`), the invariants of every output (ids, masses,
/// monomers unchanged; positions inside the unit box). Returns the largest position error.
fn check_exact(label: &str, run: &Run, faces: &[Faces], tol: f64) -> f64 {
    let nd = faces.len();
    let p0 = &run.outs[0];
    let n0 = p0.len();
    assert!(
        p0.id.iter().copied().eq(0..n0 as u64),
        "{label}: initial ids are not 0..{n0}"
    );
    let mut err = 0.0f64;
    let mut skipped = 0;
    for (k, p) in run.outs.iter().enumerate() {
        let what = format!("{label}, output {k} (t = {})", p.t);
        let mut expect_ids = Vec::new();
        for i in 0..n0 {
            let mut alive = true;
            let mut margin = f64::INFINITY;
            let mut xv = [(0.0, 0.0); 3];
            for d in 0..nd {
                let (r, m) = exact_1d(faces[d], p0.x[d][i], p0.v[d][i], p.t);
                margin = margin.min(m);
                match r {
                    Some(s) => xv[d] = s,
                    None => alive = false,
                }
            }
            if margin < 1e-9 {
                // Decided by round-off: accept either way.
                skipped += 1;
                if let Some(j) = p.find(i as u64) {
                    expect_ids.push(p.id[j]);
                }
                continue;
            }
            if !alive {
                continue;
            }
            expect_ids.push(i as u64);
            let Some(j) = p.find(i as u64) else {
                panic!("{what}: particle {i} is missing, its path is still inside the domain");
            };
            for d in 0..nd {
                let (x, v) = xv[d];
                let e = if faces[d] == Faces::Periodic {
                    periodic_dist(p.x[d][j], x, 1.0)
                } else {
                    (p.x[d][j] - x).abs()
                };
                err = err.max(e);
                assert!(
                    e <= tol,
                    "{what}: particle {i} dim {d} at {} instead of {x} (error {e:e})",
                    p.x[d][j]
                );
                assert!(
                    p.v[d][j].to_bits() == v.to_bits(),
                    "{what}: particle {i} velocity {d} is {} instead of {v}",
                    p.v[d][j]
                );
            }
        }
        assert!(
            p.id == expect_ids,
            "{what}: {} particles instead of the {} whose paths stay inside",
            p.len(),
            expect_ids.len()
        );
        for j in 0..p.len() {
            let i = p.id[j] as usize;
            assert_eq!(p.mass[j].to_bits(), p0.mass[i].to_bits(), "{what}: mass of {i} changed");
            assert_eq!(p.monomers[j], 1, "{what}: monomers of {i}");
            for d in 0..nd {
                assert!(
                    (0.0..1.0).contains(&p.x[d][j]),
                    "{what}: particle {i} outside the domain: x[{d}] = {}",
                    p.x[d][j]
                );
            }
        }
    }
    assert!(skipped <= 2, "{label}: {skipped} particles decided by round-off");
    let last = run.outs.last().unwrap();
    assert_eq!(
        run.sum["particles"].as_u64(),
        Some(last.len() as u64),
        "{label}: summary particles"
    );
    assert_eq!(
        run.sum["particles"].as_u64().unwrap() + run.sum["particles_lost"].as_u64().unwrap(),
        n0 as u64,
        "{label}: count(end) + lost != count(start)"
    );
    err
}

/// Expected block crossings over the run: sum over particles and dimensions of
/// |v| t / (block width) (a lower estimate of the crossings the migration handled).
fn crossings(p0: &Parts, t: f64, nb: &[usize]) -> f64 {
    (0..p0.len())
        .map(|i| (0..nb.len()).map(|d| p0.v[d][i].abs() * t * nb[d] as f64).sum::<f64>())
        .sum()
}

/// Runs a scene in every layout, checks the first against the exact paths and all others
/// against the first to the last bit. Returns the runs.
fn matrix(label: &str, file: &Path, faces: &[Faces], layouts: &[(usize, &str)], tol: f64) -> Vec<Run> {
    let t0 = Instant::now();
    let runs: Vec<Run> = layouts.iter().map(|&(r, b)| run_layout(file, r, b)).collect();
    let err = check_exact(&format!("{label} {:?}", layouts[0]), &runs[0], faces, tol);
    for (run, l) in runs.iter().zip(layouts).skip(1) {
        assert_eq!(run.outs.len(), runs[0].outs.len(), "{label} {l:?}: number of outputs");
        assert_eq!(run.sum["steps"], runs[0].sum["steps"], "{label} {l:?}: steps");
        assert_eq!(
            run.sum["particles_lost"], runs[0].sum["particles_lost"],
            "{label} {l:?}: lost"
        );
        for (k, (a, b)) in runs[0].outs.iter().zip(&run.outs).enumerate() {
            assert_parts_bitwise(a, b, &format!("{label} {l:?} vs {:?}, output {k}", layouts[0]));
        }
    }
    let p0 = &runs[0].outs[0];
    let t = runs[0].outs.last().unwrap().t;
    let nb: Vec<usize> = layouts
        .iter()
        .map(|(_, b)| {
            b.trim_matches(['[', ']'])
                .split(',')
                .map(|s| s.trim().parse::<usize>().unwrap())
                .collect()
        })
        .max_by_key(|v: &Vec<usize>| v.iter().product::<usize>())
        .unwrap();
    eprintln!(
        "{label}: {} particles, {} steps, {} outputs, {} lost, ~{:.0} block crossings in layout {nb:?}, \
         max position error {err:.2e}, {} layouts identical, {:.1} s",
        p0.len(),
        runs[0].sum["steps"],
        runs[0].outs.len(),
        runs[0].sum["particles_lost"],
        crossings(p0, t, &nb),
        layouts.len(),
        t0.elapsed().as_secs_f64()
    );
    runs
}

#[test]
fn periodic_2d_many_crossings() {
    let d = tmp();
    // Velocities up to 8 domain lengths per unit time, one cell per step at most: 256 steps.
    let f = scene(
        d.path(),
        "[32, 32]",
        r#"["periodic", "periodic"]"#,
        3000,
        8.0,
        1.0,
        1.0,
        32,
    );
    let layouts = [
        (1, "[1,1]"),
        (2, "[2,2]"),
        (4, "[4,2]"),
        (4, "[4,4]"),
        (2, "[4,4]"),
        (1, "[4,4]"),
    ];
    let runs = matrix("2-D periodic", &f, &[Faces::Periodic; 2], &layouts, 1e-11);
    assert!(runs[0].sum["steps"].as_u64().unwrap() >= 250);
    assert_eq!(runs[0].sum["particles_lost"].as_u64(), Some(0));
    assert!(crossings(&runs[0].outs[0], 1.0, &[4, 4]) > 50_000.0);
}

#[test]
fn periodic_3d_and_1d() {
    let d = tmp();
    let f = scene(
        d.path(),
        "[16, 16, 16]",
        r#"["periodic", "periodic", "periodic"]"#,
        1000,
        4.0,
        0.5,
        1.0,
        32,
    );
    let layouts = [
        (1, "[1,1,1]"),
        (1, "[2,2,2]"),
        (2, "[2,2,2]"),
        (4, "[2,2,2]"),
        (4, "[4,2,2]"),
    ];
    matrix("3-D periodic", &f, &[Faces::Periodic; 3], &layouts, 1e-11);

    let d1 = tmp();
    let f1 = scene(d1.path(), "[64]", r#"["periodic"]"#, 500, 10.0, 1.0, 0.5, 64);
    let layouts = [(1, "[1]"), (2, "[4]"), (4, "[8]"), (4, "[16]")];
    matrix("1-D periodic", &f1, &[Faces::Periodic], &layouts, 1e-11);
}

#[test]
fn outflow_removes_and_counts() {
    let d = tmp();
    let f = scene(
        d.path(),
        "[32, 32]",
        r#"["outflow", "periodic"]"#,
        2000,
        2.0,
        0.25,
        0.25,
        8,
    );
    let layouts = [(1, "[1,1]"), (2, "[2,4]"), (4, "[4,4]")];
    let runs = matrix(
        "2-D outflow x, periodic y",
        &f,
        &[Faces::Outflow, Faces::Periodic],
        &layouts,
        1e-11,
    );
    let lost = runs[0].sum["particles_lost"].as_u64().unwrap();
    assert!(lost > 300 && lost < 1000, "{lost} lost");
    // The count never grows from one output to the next.
    for w in runs[0].outs.windows(2) {
        assert!(w[1].len() <= w[0].len());
    }

    // Mixed faces: reflecting on one side, outflow on the other, in both dimensions (so
    // particles leave through two faces and corners, and bounce off the other two).
    let d2 = tmp();
    let f2 = scene(
        d2.path(),
        "[32, 32]",
        r#"[["reflecting", "outflow"], ["outflow", "reflecting"]]"#,
        2000,
        3.0,
        1.0,
        0.4,
        4,
    );
    let runs = matrix(
        "2-D reflecting/outflow faces",
        &f2,
        &[Faces::ReflOut, Faces::OutRefl],
        &layouts,
        1e-11,
    );
    let lost = runs[0].sum["particles_lost"].as_u64().unwrap();
    assert!(lost > 300 && lost < 1900, "{lost} lost");
}

#[test]
fn reflecting_box_2d() {
    let d = tmp();
    let f = scene(
        d.path(),
        "[32, 32]",
        r#"["reflecting", "reflecting"]"#,
        2000,
        6.0,
        1.0,
        1.0,
        32,
    );
    let layouts = [(1, "[1,1]"), (2, "[2,2]"), (4, "[4,4]")];
    let runs = matrix("2-D reflecting", &f, &[Faces::Reflecting; 2], &layouts, 1e-11);
    assert_eq!(runs[0].sum["particles_lost"].as_u64(), Some(0));
    assert!(runs.iter().all(|r| r.outs.iter().all(|p| p.len() == 2000)));
}

/// Two particles in a reflecting 1-D box [0, 1], positions and velocities worked out by
/// hand: x0 = 0.3, v0 = 2.5 hits x = 1 at t = 0.28 and x = 0 at t = 0.68; x0 = 0.9,
/// v0 = -1.3 hits x = 0 at t = 9/13.
#[test]
fn reflecting_1d_hand_computed() {
    let d = tmp();
    write_file(d.path(), "two.csv", "x,vx,mass\n0.3,2.5,1.0\n0.9,-1.3,2.0\n");
    let f = write_file(
        d.path(),
        "scene.toml",
        r#"[problem]
name = "dust_in_gas"

[domain]
n = [64]
lo = [0.0]
hi = [1.0]
boundary = ["reflecting"]

[time]
t_end = 1.0

[particles]
max_cell_fraction = 0.5

[particles.init]
kind = "file"
file = "two.csv"

[output]
dir = "out"
name = "mig"
dt = 0.25
"#,
    );
    // t, then (x, v) of both particles.
    let expect = [
        (0.0, [(0.3, 2.5), (0.9, -1.3)]),
        (0.25, [(0.925, 2.5), (0.575, -1.3)]),
        (0.5, [(0.45, -2.5), (0.25, -1.3)]),
        (0.75, [(0.175, 2.5), (0.075, 1.3)]),
        (1.0, [(0.8, 2.5), (0.4, 1.3)]),
    ];
    let mut first: Option<Run> = None;
    for (ranks, blocks) in [(1, "[1]"), (2, "[4]"), (4, "[16]")] {
        let run = run_layout(&f, ranks, blocks);
        assert_eq!(run.outs.len(), expect.len());
        let mut err = 0.0f64;
        for (p, (t, e)) in run.outs.iter().zip(&expect) {
            assert_eq!(p.t, *t);
            assert_eq!(p.id, [0, 1]);
            assert_eq!(p.mass, [1.0, 2.0]);
            for (j, &(x, v)) in e.iter().enumerate() {
                err = err.max((p.x[0][j] - x).abs());
                assert!(
                    (p.x[0][j] - x).abs() < 1e-13,
                    "t = {t}, particle {j}: x = {} vs {x}",
                    p.x[0][j]
                );
                assert_eq!(p.v[0][j], v, "t = {t}, particle {j}: v");
                let (xm, vm) = mirrored(expect[0].1[j].0, expect[0].1[j].1, *t, 0.0, 1.0);
                assert!((xm - x).abs() < 1e-15 && vm == v, "hand-computed value vs mirrored()");
            }
        }
        assert_eq!(run.sum["particles_lost"].as_u64(), Some(0));
        eprintln!(
            "1-D reflecting, 2 particles, {blocks} on {ranks} ranks: {} steps, max |x - x_exact| = {err:.2e}",
            run.sum["steps"]
        );
        if let Some(r0) = &first {
            for (k, (a, b)) in r0.outs.iter().zip(&run.outs).enumerate() {
                assert_parts_bitwise(a, b, &format!("1-D reflecting {blocks} on {ranks}, output {k}"));
            }
        } else {
            first = Some(run);
        }
    }
}
