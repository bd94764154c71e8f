//! A numerical failure: two cold gas streams (p = 1e-6) colliding at +-1 (a strong shock
//! pair whose kinetic energy overshoots the tiny internal energy next to the cells that the
//! scheme's one-pass positivity guard corrects) drive the pressure at the centre negative
//! within a few steps. (Streams leaving each other at +-3, the scene used before the guard,
//! now stay positive.) The run must exit with code 3, name the step, block and cell
//! once, leave the state in `<name>_failed.h5` and keep the outputs written before intact,
//! with no temporary file left.

mod common;
use common::*;
use std::path::Path;

const NX: usize = 128;
const NY: usize = 8;
/// Output spacing.
const DT: f64 = 0.01;
const SETS: &[&str] = &[
    "domain.n=[128,8]",
    "domain.lo=[0.0,0.0]",
    "domain.hi=[1.0,0.0625]",
    "domain.boundary=[\"outflow\",\"periodic\"]",
    "problem.rho_r=1.0",
    "problem.p_l=1e-6",
    "problem.p_r=1e-6",
    "problem.v_l=1.0",
    "problem.v_r=-1.0",
    "output.dt=0.01",
    // The step is not redone (tests/restart.rs covers the redo that gives up).
    "time.max_retries=0",
];

/// What the failure message says.
#[derive(Debug, PartialEq)]
struct Failure {
    step: u64,
    block: usize,
    cell: [usize; 2],
    t: f64,
}

/// The text after `marker` in `s`, up to the first character in `end`.
fn after<'a>(s: &'a str, marker: &str, end: &[char]) -> &'a str {
    let i = s.find(marker).unwrap_or_else(|| panic!("no '{marker}' in: {s}")) + marker.len();
    let r = &s[i..];
    &r[..r.find(end).unwrap_or(r.len())]
}

fn parse_failure(line: &str) -> Failure {
    let cell: Vec<usize> = after(line, "at cell [", &[']'])
        .split(',')
        .map(|x| x.trim().parse().unwrap())
        .collect();
    assert_eq!(cell.len(), 2, "2-D cell expected: {line}");
    Failure {
        step: after(line, "after step ", &[':', ' ']).parse().unwrap(),
        block: after(line, "in block ", &[' ']).parse().unwrap(),
        cell: [cell[0], cell[1]],
        t: after(line, "(t = ", &[')']).parse().unwrap(),
    }
}

fn root_step(file: &Path) -> u64 {
    hdf5::File::open(file)
        .unwrap()
        .attr("step")
        .unwrap()
        .read_scalar::<u64>()
        .unwrap()
}

/// Runs the failing scene on `ranks` ranks with `blocks`; checks everything about the
/// failure and returns what the message says and the output folder.
fn failing_run(ranks: usize, blocks: [usize; 2]) -> (Failure, tempfile::TempDir) {
    let dir = tmp();
    let b = format!("domain.blocks=[{},{}]", blocks[0], blocks[1]);
    let mut sets = SETS.to_vec();
    sets.push(&b);
    let o = run_raw(ranks, &problem("sod"), &sets, dir.path());
    let (stdout, stderr) = (String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    let what = format!("{ranks} ranks, blocks {blocks:?}");
    assert_eq!(
        o.status.code(),
        Some(3),
        "{what}: exit status {:?}\nstdout:\n{stdout}\nstderr:\n{stderr}",
        o.status
    );
    // The message, once, on stderr (mpirun adds its own notice about the exit code).
    let lines: Vec<&str> = stderr.lines().filter(|l| l.contains("numerical failure")).collect();
    assert_eq!(
        lines.len(),
        1,
        "{what}: failure message not printed exactly once:\n{stderr}"
    );
    assert!(
        !stdout.contains("numerical failure"),
        "{what}: failure message on stdout:\n{stdout}"
    );
    let line = lines[0];
    assert!(
        line.contains("fluid 'gas'") && line.contains("negative pressure"),
        "{what}: {line}"
    );
    let f = parse_failure(line);
    println!("{what}: {line}");

    // The block named holds the cell named.
    let bs = [NX / blocks[0], NY / blocks[1]];
    assert_eq!(
        f.block,
        f.cell[0] / bs[0] + blocks[0] * (f.cell[1] / bs[1]),
        "{what}: cell {:?} is not in block {}",
        f.cell,
        f.block
    );

    // The last dump: readable, the failed state at the step and time named, with the bad
    // cell in it.
    let failed = dir.path().join("sod_failed.h5");
    assert!(failed.exists(), "{what}: no sod_failed.h5");
    assert!(
        line.contains(&failed.display().to_string()),
        "{what}: message does not name the dump"
    );
    assert_eq!(root_step(&failed), f.step, "{what}: step in the dump");
    assert_eq!(time_of(&failed), f.t, "{what}: time in the dump");
    let p = field(&failed, "gas_pressure");
    assert_eq!(p.len(), NX * NY);
    let bad = p[f.cell[0] + NX * f.cell[1]];
    assert!(bad < 0.0, "{what}: pressure at the cell named is {bad:e}");
    assert!(
        line.contains(&format!("{bad:e}")),
        "{what}: value named differs from the dump's {bad:e}"
    );

    // The outputs before the failure: every DT up to the failure time, complete.
    let outs = numbered_outputs(dir.path(), "sod");
    let expect = (f.t / DT).floor() as usize + 1;
    assert!(expect >= 3, "{what}: the failure should come after a few outputs");
    assert_eq!(outs.len(), expect, "{what}: {} outputs before t = {}", outs.len(), f.t);
    assert_eq!(field_names(&failed), field_names(&outs[0]), "{what}: dump fields");
    for (k, p) in outs.iter().enumerate() {
        assert!(
            (time_of(p) - DT * k as f64).abs() < 1e-12,
            "{what}: time of {}",
            p.display()
        );
        assert!(
            root_step(p) < f.step,
            "{what}: {} written after the failure",
            p.display()
        );
        for name in field_names(p) {
            let v = field(p, &name);
            assert_eq!(v.len(), NX * NY, "{what}: {name} in {}", p.display());
            assert!(v.iter().all(|x| x.is_finite()), "{what}: {name} in {}", p.display());
        }
        assert!(
            field(p, "gas_pressure").iter().all(|&r| r > 0.0),
            "{what}: non-positive pressure in {}",
            p.display()
        );
    }

    // No temporary file left.
    let left: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".part"))
        .collect();
    assert!(left.is_empty(), "{what}: temporary files left: {left:?}");
    (f, dir)
}

#[test]
fn negative_pressure_stops_the_run() {
    let (f4, d4) = failing_run(4, [4, 2]);
    let (f1, d1) = failing_run(1, [1, 1]);
    // The same failure whatever the decomposition: step, cell, time, and the dumps bit for bit.
    assert_eq!((f4.step, f4.cell, f4.t), (f1.step, f1.cell, f1.t));
    assert_eq!(f1.block, 0);
    assert_bitwise(
        &d4.path().join("sod_failed.h5"),
        &d1.path().join("sod_failed.h5"),
        "failed dumps, 4 ranks vs 1",
    );
    for (a, b) in numbered_outputs(d4.path(), "sod")
        .iter()
        .zip(&numbered_outputs(d1.path(), "sod"))
    {
        assert_bitwise(a, b, &format!("{}, 4 ranks vs 1", a.display()));
    }
}
