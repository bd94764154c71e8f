//! Blocks moved between ranks during the run give the particles and fields of the run that
//! never moves them, to the last bit: with a new random placement after every step
//! (`PIERNIK_MPI_BALANCE=shuffle`, balance.every = 1) on 2, 3 and 4 ranks, for clumped
//! particles with hit-and-stick collisions, with back-reaction, with Monte Carlo
//! coagulation and in the shearing box; while particles migrate across the blocks that move
//! (none lost or duplicated); across a restart from a checkpoint written after moves; and
//! with the placement the measured work asks for.

mod common;

use std::path::{Path, PathBuf};

use common::particles::{assert_parts_bitwise, matrix_env, read_parts};
use common::*;

const SHUFFLE: &[(&str, &str)] = &[("PIERNIK_MPI_BALANCE", "shuffle")];

/// Every layout's blocks were moved after (nearly) every step: the summary says so.
fn assert_moved(label: &str, sums: &[serde_json::Value]) {
    for s in sums {
        let b = &s["balance"];
        let steps = s["steps"].as_u64().unwrap();
        let (checks, moves, moved) = (
            b["checks"].as_u64().unwrap(),
            b["moves"].as_u64().unwrap(),
            b["blocks_moved"].as_u64().unwrap(),
        );
        assert_eq!(checks, steps, "{label}: a check after every step: {b}");
        // A random placement may repeat the one before (rarely, with few blocks).
        assert!(2 * moves >= steps && moved >= moves, "{label}: {b}");
        eprintln!(
            "{label}, {} ranks: {steps} steps, {moves} moves, {moved} blocks moved",
            s["ranks"]
        );
    }
}

/// The clumped dust-in-gas scene: the particles start in one quarter of the box.
fn corner(extra: &[&'static str]) -> Vec<&'static str> {
    let mut s = vec![
        "domain.n=[48,48]",
        "particles.init.region_lo=[0.0,0.0]",
        "particles.init.region_hi=[0.5,0.5]",
        "particles.init.count=600",
        "particles.init.mass=2.5e-5",
        "particles.init.velocity_spread=2.0",
        "time.t_end=0.3",
        "output.dt=0.1",
        "balance.every=1",
    ];
    s.extend_from_slice(extra);
    s
}

const LAYOUTS: &[(usize, &str)] = &[(1, "[4,4]"), (2, "[4,4]"), (3, "[4,4]"), (4, "[4,2]")];

#[test]
fn moving_blocks_every_step_with_sticking_is_bitwise() {
    let sets = corner(&[]);
    let (_, sums) = matrix_env(
        "dust_in_gas corner, sticking, shuffled every step",
        &problem("dust_in_gas"),
        "dust_in_gas",
        &sets,
        LAYOUTS,
        true,
        SHUFFLE,
    );
    assert_moved("sticking", &sums);
}

#[test]
fn moving_blocks_every_step_with_backreaction_is_bitwise() {
    // No collisions: the count must stay the same through the moves and the migration
    // (fast particles cross block edges every few steps).
    let sets = corner(&[
        "particles.sticking.mode=\"none\"",
        "particles.backreaction=true",
        "particles.init.velocity_spread=4.0",
    ]);
    let (_, sums) = matrix_env(
        "dust_in_gas corner, back-reaction, shuffled every step",
        &problem("dust_in_gas"),
        "dust_in_gas",
        &sets,
        LAYOUTS,
        false,
        SHUFFLE,
    );
    assert_moved("back-reaction", &sums);
}

#[test]
fn moving_blocks_every_step_with_drag_only_and_a_redone_step_is_bitwise() {
    // Drag without collisions or back-reaction: the step keeps the particles of its start in
    // the redo copy's buffers as it moves them (which after a move belonged to other
    // blocks); step 6 is redone on every layout (fault injection), after moves.
    // (The fluid's CFL step limits dt, so that the doubled Courant number makes the redo.)
    let sets = corner(&[
        "particles.sticking.mode=\"none\"",
        "particles.init.velocity_spread=1.0",
        "particles.max_cell_fraction=1.0",
    ]);
    let env = [("PIERNIK_MPI_BALANCE", "shuffle"), ("PIERNIK_MPI_FAULT", "redo:0:6")];
    let (r, sums) = matrix_env(
        "dust_in_gas corner, drag only, shuffled every step, step 6 redone",
        &problem("dust_in_gas"),
        "dust_in_gas",
        &sets,
        LAYOUTS,
        false,
        &env,
    );
    assert_eq!(r["retries"], 1, "the fault made no redo: {r}");
    for s in &sums {
        assert_eq!(s["retries"], 1);
    }
    assert_moved("drag only", &sums);
}

#[test]
fn moving_blocks_every_step_with_coagulation_is_bitwise() {
    let sets = [
        "domain.n=[12,12]",
        "problem.swarms_per_cell=8",
        "problem.dust_velocity=[0.3,0.2]",
        "particles.coagulation.kernel=\"sum\"",
        "particles.coagulation.k0=1.0",
        "time.t_end=1.0",
        "output.dt=0.25",
        "balance.every=1",
    ];
    let (_, sums) = matrix_env(
        "coagulation_box sum kernel, shuffled every step",
        &problem("coagulation_box"),
        "coagulation_box",
        &sets,
        &[(1, "[3,3]"), (2, "[3,3]"), (3, "[3,3]"), (4, "[3,3]")],
        true,
        SHUFFLE,
    );
    assert_moved("coagulation", &sums);
}

#[test]
fn moving_blocks_every_step_in_the_shearing_box_is_bitwise() {
    let sets = [
        "domain.n=[32,1,32]",
        "particles.init.count=1024",
        "time.t_end=0.3",
        "output.dt=0.1",
        "balance.every=1",
    ];
    let (_, sums) = matrix_env(
        "streaming_2d, shuffled every step",
        &problem("streaming_2d"),
        "nsh",
        &sets,
        &[(1, "[2,1,4]"), (2, "[2,1,4]"), (3, "[2,1,4]"), (4, "[4,1,2]")],
        false,
        SHUFFLE,
    );
    assert_moved("shearing box", &sums);
}

/// The checkpoints `<base>_NNNN.res` of `dir`, in order.
fn checkpoints(dir: &Path, base: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "res") && p.to_string_lossy().contains(base))
        .collect();
    v.sort();
    v
}

#[test]
fn a_checkpoint_written_after_moves_continues_on_any_rank_count() {
    let file = problem("dust_in_gas");
    let mut sets = corner(&["time.t_end=0.4", "output.checkpoint_dt=0.2"]);
    sets.push("domain.blocks=[4,4]");
    // The uninterrupted run on one rank, and one on three ranks whose blocks move every step.
    let ref_dir = tmp();
    run_ok(1, &file, &sets, ref_dir.path());
    let ref_outs = numbered_outputs(ref_dir.path(), "dust_in_gas");
    let moved = tmp();
    run_ok_env(3, &file, &sets, moved.path(), SHUFFLE);
    let cks = checkpoints(moved.path(), "dust_in_gas");
    assert!(!cks.is_empty(), "no checkpoint");
    let ck = &cks[0];
    let t_ck = hdf5::File::open(ck)
        .unwrap()
        .attr("time")
        .unwrap()
        .read_scalar::<f64>()
        .unwrap();
    assert!(summary(moved.path())["balance"]["moves"].as_u64().unwrap() > 0);
    let later: Vec<&PathBuf> = ref_outs.iter().filter(|f| time_of(f) > t_ck).collect();
    assert!(later.len() >= 2, "{} outputs after the checkpoint", later.len());
    for (ranks, env) in [(2, SHUFFLE), (4, SHUFFLE), (1, &[][..])] {
        let dir = tmp();
        let mut c = mpirun(ranks);
        c.arg(&file).arg("-q").arg("-o").arg(dir.path());
        for s in &sets {
            c.arg("--set").arg(s);
        }
        for (k, v) in env {
            c.env(k, v);
        }
        let o = c.arg("--restart").arg(ck).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let outs = numbered_outputs(dir.path(), "dust_in_gas");
        assert_eq!(outs.len(), later.len(), "{ranks} ranks: outputs after the restart");
        for (r, f) in later.iter().zip(&outs) {
            let what = format!("continued on {ranks} ranks from the 3-rank checkpoint at t = {t_ck}");
            assert_eq!(r.file_name(), f.file_name(), "{what}");
            assert_bitwise(r, f, &what);
            assert_parts_bitwise(&read_parts(r), &read_parts(f), &what);
        }
    }
}

#[test]
fn placement_by_measured_work_is_bitwise_and_reported() {
    // 8000 particles in one quarter of the box on two ranks: the particle work dominates,
    // and the ranks' measured work asks for the blocks to move (how often depends on the
    // host's timing, which no assertion here depends on).
    let sets = [
        "domain.n=[64,64]",
        "particles.init.region_lo=[0.0,0.0]",
        "particles.init.region_hi=[0.5,0.5]",
        "particles.init.count=8000",
        "particles.init.mass=2.5e-6",
        "particles.init.velocity_spread=1.0",
        "particles.sticking.mode=\"none\"",
        "particles.backreaction=true",
        "time.t_end=0.2",
        "output.dt=0.1",
        "balance.every=5",
        "balance.tolerance=0.05",
    ];
    let (_, sums) = matrix_env(
        "dust_in_gas corner, placement by measured work",
        &problem("dust_in_gas"),
        "dust_in_gas",
        &sets,
        &[(1, "[4,4]"), (2, "[4,4]"), (3, "[8,8]")],
        false,
        &[],
    );
    for s in &sums {
        let b = &s["balance"];
        let steps = s["steps"].as_u64().unwrap();
        // (The first check two steps into the run, then every fifth step.)
        assert_eq!(b["checks"].as_u64().unwrap(), 1 + steps / 5, "{b}");
        assert_eq!(b["every"], 5);
        for k in ["moves", "blocks_moved", "imbalance_first", "imbalance_last", "time_s"] {
            assert!(b[k].is_number(), "balance.{k} missing: {b}");
        }
        eprintln!(
            "measured placement, {} ranks: {steps} steps, {} moves, {} blocks moved, imbalance first {:.3} last {:.3}",
            s["ranks"], b["moves"], b["blocks_moved"], b["imbalance_first"], b["imbalance_last"]
        );
    }
}

#[test]
fn balance_keys_are_checked() {
    let file = problem("dust_in_gas");
    for (set, key) in [
        ("balance.tolerance=-0.1", "balance.tolerance"),
        ("balance.tolerance=nan", "balance.tolerance"),
        ("balance.every=-1", "balance.every"),
        ("balance.every=1.5", "balance.every"),
        ("balance.often=3", "often"),
    ] {
        assert_refused(&file, &[set], key);
    }
}

#[test]
fn check_shows_the_placement_and_its_load() {
    let dir = tmp();
    let out = dir.path().join("out");
    let mut c = mpirun(2);
    c.arg(problem("dust_in_gas")).arg("--check").arg("-o").arg(&out);
    for s in corner(&["domain.blocks=[2,2]", "balance.every=7", "balance.tolerance=0.2"]) {
        c.arg("--set").arg(s);
    }
    let o = c.output().unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{text}");
    // 2 x 2 blocks along the curve: rank 0 holds the two at low x, and with them the corner
    // [0, 0.5]^2 where all 600 particles start.
    for f in [
        "rank 0     blocks 0, 2 (2), 1152 cells, 600 particles",
        "rank 1     blocks 1, 3 (2), 1152 cells, 0 particles",
        "load       slowest rank over mean: cells 1.000, initial particles 2.000; balance checked every 7 steps, blocks move above 1.200",
    ] {
        assert!(text.contains(f), "--check does not print '{f}':\n{text}");
    }
    assert!(!out.exists(), "--check wrote the output folder");
}
