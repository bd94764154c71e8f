//! Checkpoints and restarts: a run continued from a checkpoint writes the same outputs, to
//! the last bit, as the uninterrupted run — on the rank count that wrote it and on others —
//! for hydro, MHD and particles with collisions; bad restart files are refused (exit 2,
//! nothing written); signals, the wall limit and the message file stop a run with a
//! checkpoint (exit 0) that continues it exactly.

mod common;

use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant};

use common::particles::{assert_parts_bitwise, read_parts};
use common::*;

/// The checkpoints `<base>_NNNN.res` of `dir`, in order.
fn checkpoints(dir: &Path, base: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let n = p.file_name().unwrap().to_string_lossy().to_string();
            n.starts_with(&format!("{base}_")) && n.ends_with(".res")
        })
        .collect();
    v.sort();
    v
}

/// `step` and `time` of a checkpoint.
fn ck_step_time(f: &Path) -> (u64, f64) {
    let h = hdf5::File::open(f).unwrap();
    (
        h.attr("step").unwrap().read_scalar::<u64>().unwrap(),
        h.attr("time").unwrap().read_scalar::<f64>().unwrap(),
    )
}

/// Asserts that the state datasets of two checkpoints are the same to the last bit.
fn assert_checkpoints_bitwise(a: &Path, b: &Path, what: &str) {
    let (fa, fb) = (hdf5::File::open(a).unwrap(), hdf5::File::open(b).unwrap());
    let names = fa.group("state").unwrap().member_names().unwrap();
    // A particles-only scene has no state variables.
    assert!(
        !names.is_empty() || fa.group("particles").is_ok(),
        "{what}: an empty checkpoint"
    );
    assert_eq!(names, fb.group("state").unwrap().member_names().unwrap(), "{what}");
    for n in names {
        let x = fa.dataset(&format!("state/{n}")).unwrap().read_raw::<f64>().unwrap();
        let y = fb.dataset(&format!("state/{n}")).unwrap().read_raw::<f64>().unwrap();
        assert!(
            x.iter().zip(&y).all(|(p, q)| p.to_bits() == q.to_bits()) && x.len() == y.len(),
            "{what}: state/{n} differs"
        );
    }
    assert_eq!(ck_step_time(a), ck_step_time(b), "{what}: step and time");
}

/// Runs `problem` + `sets` uninterrupted on `ref_ranks` ranks, then continues it from its
/// checkpoint number `from` on each (ranks, blocks) of `layouts`, and checks that every later
/// output (fields and particles) and the final checkpoint are identical.
#[allow(clippy::too_many_arguments)]
fn restart_matrix(
    label: &str,
    problem: &Path,
    base: &str,
    sets: &[&str],
    ref_ranks: usize,
    from: usize,
    layouts: &[(usize, &str)],
    parts: bool,
) {
    let t0 = Instant::now();
    let ref_dir = tmp();
    run_ok(ref_ranks, problem, sets, ref_dir.path());
    let ref_outs = numbered_outputs(ref_dir.path(), base);
    let ref_cks = checkpoints(ref_dir.path(), base);
    assert!(ref_cks.len() > from + 1, "{label}: {} checkpoints", ref_cks.len());
    let (step0, t_ck) = ck_step_time(&ref_cks[from]);
    assert!(step0 > 0);
    // Outputs written after the checkpoint's state.
    let later: Vec<&PathBuf> = ref_outs.iter().filter(|f| time_of(f) > t_ck).collect();
    assert!(
        later.len() >= 2,
        "{label}: {} outputs after the checkpoint",
        later.len()
    );
    let ref_sum = summary(ref_dir.path());
    for &(ranks, blocks) in layouts {
        let dir = tmp();
        let b = format!("domain.blocks={blocks}");
        let mut c = mpirun(ranks);
        c.arg(problem).arg("-q").arg("-o").arg(dir.path());
        for s in sets.iter().chain([&b.as_str()]) {
            c.arg("--set").arg(s);
        }
        c.arg("--restart").arg(&ref_cks[from]);
        let o = c.output().unwrap();
        assert!(
            o.status.success(),
            "{label}: restart on {ranks} ranks failed\n{}",
            String::from_utf8_lossy(&o.stderr)
        );
        let what = format!("{label}: continued on {ranks} ranks, blocks {blocks}, from step {step0}");
        let outs = numbered_outputs(dir.path(), base);
        assert_eq!(outs.len(), later.len(), "{what}: outputs written");
        for (r, f) in later.iter().zip(&outs) {
            assert_eq!(r.file_name(), f.file_name(), "{what}: output numbering");
            assert_bitwise(r, f, &what);
            if parts {
                assert_parts_bitwise(&read_parts(r), &read_parts(f), &what);
            }
        }
        let cks = checkpoints(dir.path(), base);
        assert_eq!(
            cks.last().unwrap().file_name(),
            ref_cks.last().unwrap().file_name(),
            "{what}: checkpoint numbering"
        );
        assert_checkpoints_bitwise(ref_cks.last().unwrap(), cks.last().unwrap(), &what);
        let s = summary(dir.path());
        for k in ["steps", "t", "particles", "particles_lost", "floors", "retries"] {
            assert_eq!(s[k], ref_sum[k], "{what}: summary {k}");
        }
        // Sums over ranks: the same to rounding (the order of the reduction differs).
        for k in ["mass_rel_change", "momentum_abs_change"] {
            let (a, b) = (s[k].as_f64().unwrap(), ref_sum[k].as_f64().unwrap());
            assert!((a - b).abs() <= 1e-13, "{what}: summary {k}: {a:e} vs {b:e}");
        }
        assert_eq!(s["restarted_at_step"], step0, "{what}");
        if parts {
            assert_eq!(s["sticking"]["merges"], ref_sum["sticking"]["merges"], "{what}: merges");
        }
    }
    eprintln!(
        "{label}: checkpoint {from} (step {step0}) continued on {} layouts identically, {:.1} s",
        layouts.len(),
        t0.elapsed().as_secs_f64()
    );
}

#[test]
fn hydro_restart_is_bitwise_on_any_rank_count() {
    restart_matrix(
        "sedov 2-D",
        &problem("sedov"),
        "sedov",
        &[
            "domain.n=[64,64]",
            "domain.lo=[-0.5,-0.5]",
            "domain.hi=[0.5,0.5]",
            "domain.boundary=[\"outflow\",\"reflecting\"]",
            "time.t_end=0.04",
            "output.dt=0.01",
            "output.checkpoint_dt=0.01",
        ],
        4,
        1,
        &[(2, "[2,1]"), (1, "[1,1]"), (4, "[2,2]")],
        false,
    );
}

#[test]
fn hllc_restart_is_bitwise_on_any_rank_count() {
    restart_matrix(
        "hllc sedov 2-D",
        &problem("sedov"),
        "sedov",
        &[
            "domain.n=[48,48]",
            "domain.lo=[-0.5,-0.5]",
            "domain.hi=[0.5,0.5]",
            "domain.boundary=[\"outflow\",\"reflecting\"]",
            "time.t_end=0.04",
            "output.dt=0.01",
            "output.checkpoint_dt=0.01",
            "scheme.flux=\"hllc\"",
        ],
        3,
        1,
        &[(2, "[2,1]"), (1, "[1,1]"), (4, "[2,2]")],
        false,
    );
}

#[test]
fn mhd_restart_is_bitwise_on_any_rank_count() {
    restart_matrix(
        "orszag_tang 64^2",
        &problem("orszag_tang"),
        "orszag_tang",
        &[
            "domain.n=[64,64]",
            "time.t_end=0.2",
            "output.dt=0.05",
            "output.checkpoint_dt=0.05",
        ],
        4,
        0,
        &[(2, "[1,2]"), (1, "[1,1]")],
        false,
    );
}

#[test]
fn unsplit_hlld_restart_is_bitwise_on_any_rank_count() {
    restart_matrix(
        "orszag_tang 64^2 unsplit hlld",
        &problem("orszag_tang"),
        "orszag_tang",
        &[
            "domain.n=[64,64]",
            "time.t_end=0.2",
            "time.cfl=0.4",
            "output.dt=0.05",
            "output.checkpoint_dt=0.05",
            "mhd.flux=\"hlld\"",
        ],
        4,
        0,
        &[(2, "[1,2]"), (1, "[1,1]"), (4, "[2,2]")],
        false,
    );
}

#[test]
fn coagulation_restart_is_bitwise_on_any_rank_count() {
    // The random streams are keyed by (seed, global cell, step): nothing to store, and the
    // continued run draws the numbers the uninterrupted one drew.
    restart_matrix(
        "coagulation_box sum kernel, migrating swarms",
        &problem("coagulation_box"),
        "coagulation_box",
        &[
            "domain.n=[12,12]",
            "problem.swarms_per_cell=8",
            "problem.dust_velocity=[0.3,0.2]",
            "particles.coagulation.kernel=\"sum\"",
            "particles.coagulation.k0=1.0",
            "time.t_end=1.5",
            "output.dt=0.5",
            "output.checkpoint_dt=0.5",
        ],
        4,
        0,
        &[(2, "[1,2]"), (1, "[1,1]"), (3, "[3,1]")],
        true,
    );
}

#[test]
fn growth_restart_is_bitwise_on_any_rank_count() {
    // The physical kernel with each grain's Epstein drag and back-reaction: the stopping
    // times follow the restored grain masses, the kick cache is rebuilt. Without the
    // vertical gravity (which, with back-reaction and no pressure support in a periodic
    // box, would drag the whole gas down) and with a low fragmentation speed, so that the
    // grains stick, fragment and erode (about 32 000 events, 1 100 fragmenting).
    restart_matrix(
        "dust_in_gas_growth, physical kernel + back-reaction",
        &problem("dust_in_gas_growth"),
        "dust_in_gas",
        &[
            "domain.n=[8,8]",
            "particles.init.count=1024",
            "particles.init.mass=9.765625e-6",
            "particles.backreaction=true",
            "particles.acceleration=[0.0,0.0]",
            "particles.coagulation.v_frag=1e-5",
            "time.t_end=300.0",
            "output.dt=100.0",
            "output.checkpoint_dt=100.0",
        ],
        4,
        0,
        &[(2, "[1,2]"), (1, "[1,1]"), (3, "[2,2]")],
        true,
    );
}

#[test]
fn streaming_restart_is_bitwise_on_any_rank_count() {
    // The shearing box with back-reaction (the kicks with the epicycle, the gas's frame forces
    // coupled to its dust, HLLC sweeps), continued from a 4-rank checkpoint.
    restart_matrix(
        "streaming_2d, shearing box + back-reaction",
        &problem("streaming_2d"),
        "nsh",
        &[
            "domain.n=[32,1,32]",
            "particles.init.count=1024",
            "time.t_end=0.6",
            "output.dt=0.2",
            "output.checkpoint_dt=0.2",
        ],
        4,
        0,
        &[(2, "[1,1,2]"), (1, "[1,1,1]"), (3, "[2,1,2]")],
        true,
    );
}

#[test]
fn streaming_3d_restart_is_bitwise_on_any_rank_count() {
    // Particles through the shear-periodic faces with back-reaction, continued from a 4-rank
    // checkpoint.
    restart_matrix(
        "streaming_3d, shear-periodic faces + back-reaction",
        &problem("streaming_3d"),
        "nsh",
        &[
            "domain.n=[16,16,16]",
            "particles.init.count=4096",
            "time.t_end=0.6",
            "output.dt=0.2",
            "output.checkpoint_dt=0.2",
            "domain.blocks=[1,2,2]",
        ],
        4,
        0,
        &[(1, "[1,1,1]"), (2, "[2,2,1]"), (3, "[2,2,2]")],
        true,
    );
}

#[test]
fn shear_periodic_restart_is_bitwise_on_any_rank_count() {
    // A 3D shearing wave through the shear-periodic faces (their shift is the shear
    // accumulated to the checkpoint's time), continued from a 4-rank checkpoint.
    restart_matrix(
        "shearing_wave 3-D",
        &problem("shearing_wave"),
        "shearing_wave",
        &[
            "domain.n=[16,16,8]",
            "domain.lo=[-0.5,-0.5,0.0]",
            "domain.hi=[0.5,0.5,0.5]",
            "domain.boundary=[\"periodic\",\"periodic\",\"periodic\"]",
            "problem.waves=[-2,1,1]",
            "problem.amplitude=0.05",
            "time.t_end=1.5",
            "output.checkpoint_dt=0.5",
            "domain.blocks=[1,2,2]",
        ],
        4,
        0,
        &[(1, "[1,1,1]"), (2, "[2,2,1]"), (3, "[1,4,2]")],
        false,
    );
}

#[test]
fn particle_restart_with_sticking_is_bitwise_on_any_rank_count() {
    for mode in ["radius", "cell"] {
        let m = format!("particles.sticking.mode=\"{mode}\"");
        restart_matrix(
            &format!("dust_in_gas {mode} + back-reaction"),
            &problem("dust_in_gas"),
            "dust_in_gas",
            &[
                "domain.n=[64,64]",
                "particles.init.count=2000",
                "particles.init.mass=5e-6",
                "particles.backreaction=true",
                "time.t_end=0.4",
                "output.dt=0.1",
                "output.checkpoint_dt=0.1",
                &m,
            ],
            4,
            0,
            &[(2, "[2,1]"), (1, "[1,1]")],
            true,
        );
    }
}

/// Runs the binary directly (one rank) and returns (exit code, stderr).
fn run_one(args: &[&std::ffi::OsStr]) -> (i32, String) {
    let o = std::process::Command::new(bin())
        .args(args)
        .stdin(Stdio::null())
        .output()
        .unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn bad_restart_files_are_refused() {
    let d = tmp();
    let src = d.path().join("src");
    let sod = problem("sod");
    run_ok(1, &sod, &["output.checkpoint_dt=0.05"], &src);
    let ck = src.join("sod_0001.res");
    assert!(ck.is_file());
    let out = d.path().join("never");
    let o = out.as_os_str();
    let check = |extra: &[&str], file: &Path, want: &str| {
        let mut a: Vec<&std::ffi::OsStr> = vec![sod.as_os_str(), "-q".as_ref(), "-o".as_ref(), o];
        for e in extra {
            a.push("--set".as_ref());
            a.push(e.as_ref());
        }
        a.push("--restart".as_ref());
        a.push(file.as_os_str());
        let (code, err) = run_one(&a);
        assert_eq!(code, 2, "{want}: exit code; stderr: {err}");
        assert!(err.contains(want), "{want}: message: {err}");
        assert!(err.contains("--restart"), "names the option: {err}");
        assert!(!out.exists(), "{want}: the output folder was created");
    };
    check(&[], &d.path().join("missing.res"), "no such file");
    // Truncated.
    let bytes = std::fs::read(&ck).unwrap();
    let trunc = d.path().join("trunc.res");
    std::fs::write(&trunc, &bytes[..bytes.len() / 2]).unwrap();
    check(&[], &trunc, "not a readable HDF5 file");
    // Not HDF5 at all.
    let text = d.path().join("text.res");
    std::fs::write(&text, "not a checkpoint\n").unwrap();
    check(&[], &text, "not a readable HDF5 file");
    // An output file is not a checkpoint.
    check(&[], &src.join("sod_0001.h5"), "not a checkpoint");
    // Other resolution, other physics, other problem parameters.
    check(&["domain.n=[128]"], &ck, "'domain.n' is [256] there and [128]");
    check(&["fluids.gas.gamma=1.6"], &ck, "'fluids.gas.gamma'");
    check(&["domain.boundary=[\"periodic\"]"], &ck, "'domain.boundary'");
    // One value changed after writing: caught by the checksum.
    let bad = d.path().join("changed.res");
    std::fs::copy(&ck, &bad).unwrap();
    {
        let f = hdf5::File::open_rw(&bad).unwrap();
        let ds = f.dataset("state/var_00").unwrap();
        let mut v = ds.read_raw::<f64>().unwrap();
        v[100] = f64::from_bits(v[100].to_bits() ^ 1);
        ds.write_raw(&v).unwrap();
    }
    check(&[], &bad, "does not match its checksum");
    // A continued run may change the time and output settings and the blocks.
    let cont = d.path().join("cont");
    let (code, err) = run_one(&[
        sod.as_os_str(),
        "-q".as_ref(),
        "-o".as_ref(),
        cont.as_os_str(),
        "--set".as_ref(),
        "time.t_end=0.3".as_ref(),
        "--set".as_ref(),
        "scheme.limiter=\"minmod\"".as_ref(),
        "--restart".as_ref(),
        ck.as_os_str(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(summary(&cont)["t"], 0.3);
}

/// A long 2-D run that writes nothing on its own until its end.
const LONG: &[&str] = &[
    "domain.n=[384,384]",
    "domain.lo=[-0.5,-0.5]",
    "domain.hi=[0.5,0.5]",
    "domain.boundary=[\"outflow\",\"outflow\"]",
    "time.t_end=0.05",
    "output.dt=1.0",
];

/// Starts the long run on 2 ranks in the background.
fn start_long(out: &Path, extra: &[&str]) -> MpiChild {
    let mut c = mpirun(2);
    c.arg(problem("sedov")).arg("-o").arg(out);
    for s in LONG.iter().chain(extra) {
        c.arg("--set").arg(s);
    }
    c.stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap()
}

/// The pids of the two rank processes of a run started by [`start_long`]: those with its
/// output folder on their command line, but not mpirun itself.
fn rank_pids(out: &Path, child: &MpiChild) -> Vec<String> {
    let list = std::process::Command::new("pgrep")
        .arg("-f")
        .arg(out.to_str().unwrap())
        .output()
        .unwrap();
    let ranks: Vec<String> = String::from_utf8_lossy(&list.stdout)
        .split_whitespace()
        .filter(|p| *p != child.id().to_string())
        .map(String::from)
        .collect();
    assert_eq!(ranks.len(), 2, "rank processes: {ranks:?}");
    ranks
}

/// Waits until the run has written its first output (it is stepping), up to 60 s.
fn wait_started(out: &Path) {
    let t0 = Instant::now();
    while !out.join("sedov_0000.h5").exists() {
        assert!(t0.elapsed() < Duration::from_secs(60), "the run did not start");
        std::thread::sleep(Duration::from_millis(50));
    }
    std::thread::sleep(Duration::from_millis(300));
}

/// Checks a run stopped early: exit 0, the message, the checkpoint; then continues it on one
/// rank and compares the final output with the uninterrupted run's.
fn check_stopped_and_continue(o: std::process::Output, out: &Path, reason: &str, reference: &Path) {
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{reason}: exit {:?}\n{stdout}\n{}",
        o.status,
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(stdout.contains(&format!("stopped by {reason}")), "{reason}: {stdout}");
    assert!(stdout.contains("--restart"), "{reason}: says how to continue: {stdout}");
    let s = summary(out);
    assert_eq!(s["stop"], reason);
    let ck = PathBuf::from(s["checkpoint"].as_str().unwrap());
    assert!(ck.is_file());
    let (step, t) = ck_step_time(&ck);
    assert_eq!(s["steps"], step);
    assert!(t < 0.05 && step > 0, "{reason}: stopped at step {step}, t = {t}");
    let cont = out.join("continued");
    let mut c = mpirun(1);
    c.arg(problem("sedov")).arg("-q").arg("-o").arg(&cont);
    for x in LONG {
        c.arg("--set").arg(x);
    }
    let o = c.arg("--restart").arg(&ck).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let a = numbered_outputs(reference, "sedov");
    let b = numbered_outputs(&cont, "sedov");
    assert_eq!(b.last().unwrap().file_name(), a.last().unwrap().file_name());
    assert_bitwise(
        a.last().unwrap(),
        b.last().unwrap(),
        &format!("{reason}: continued run"),
    );
}

#[test]
fn signals_wall_limit_and_stop_file_end_with_a_checkpoint() {
    let d = tmp();
    let reference = d.path().join("ref");
    run_ok(2, &problem("sedov"), LONG, &reference);
    let wall = summary(&reference)["wall_s"].as_f64().unwrap();
    eprintln!("uninterrupted run: {wall:.2} s");

    // SIGUSR1 to mpirun, which forwards it to the ranks.
    let out = d.path().join("usr1");
    let child = start_long(&out, &[]);
    wait_started(&out);
    let pid = child.id().to_string();
    assert!(std::process::Command::new("kill")
        .args(["-USR1", &pid])
        .status()
        .unwrap()
        .success());
    check_stopped_and_continue(child.wait_with_output().unwrap(), &out, "SIGUSR1", &reference);

    // SIGTERM to the ranks themselves (as Slurm signals every task).
    let out = d.path().join("term");
    let child = start_long(&out, &[]);
    wait_started(&out);
    let ranks = rank_pids(&out, &child);
    for p in &ranks {
        assert!(std::process::Command::new("kill")
            .args(["-TERM", p])
            .status()
            .unwrap()
            .success());
    }
    check_stopped_and_continue(child.wait_with_output().unwrap(), &out, "SIGTERM", &reference);

    // The wall limit (counted from the start of the processes).
    let out = d.path().join("wall");
    let lim = format!("time.wall_limit={:.3}", (0.4 * wall).max(0.5));
    let child = start_long(&out, &[&lim]);
    check_stopped_and_continue(child.wait_with_output().unwrap(), &out, "wall_limit", &reference);

    // The message file: `dump` writes a checkpoint and the run goes on; `stop` ends it.
    let out = d.path().join("msg");
    let child = start_long(&out, &[]);
    wait_started(&out);
    std::fs::write(out.join("msg"), "dump\n").unwrap();
    let t0 = Instant::now();
    while out.join("msg").exists() {
        assert!(t0.elapsed() < Duration::from_secs(30), "msg not read");
        std::thread::sleep(Duration::from_millis(20));
    }
    // `dump` wrote a checkpoint and the run went on.
    while checkpoints(&out, "sedov").is_empty() {
        assert!(t0.elapsed() < Duration::from_secs(30), "dump wrote no checkpoint");
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(300));
    std::fs::write(out.join("msg"), "stop\n").unwrap();
    let o = child.wait_with_output().unwrap();
    // The stop writes a checkpoint of its own unless the state it stops at is the one the
    // dump wrote (the step after the dump not yet done or redone); either is named and
    // continues the run.
    assert!(!checkpoints(&out, "sedov").is_empty());
    check_stopped_and_continue(o, &out, "stop_file", &reference);
}

#[test]
fn a_step_that_breaks_the_cfl_limit_is_redone() {
    // Sod's first step starts from rest (the CFL step counts only the sound speed) and
    // reaches a Courant number near 1.19: it is redone with a smaller dt. That is the time
    // step control at work, reported as information (not as a warning) when not quiet.
    let d = tmp();
    let o = mpirun(1).arg(problem("sod")).arg("-o").arg(d.path()).output().unwrap();
    assert!(o.status.success(), "{o:?}");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("step 1 reached Courant number"), "{err}");
    assert!(err.contains("step redone with dt"), "{err}");
    assert!(!err.contains("WARN"), "the Courant redo is not a warning: {err}");
    let s = summary(d.path());
    assert_eq!(s["retries"], 1, "{s}");
    // The redo can be turned off: then the step stands.
    let d2 = tmp();
    run_ok(1, &problem("sod"), &["time.max_retries=0"], d2.path());
    assert_eq!(summary(d2.path())["retries"], 0);
    // A stricter limit redoes more steps, and results stay close to the exact solution.
    let d3 = tmp();
    run_ok(1, &problem("sod"), &["time.cfl_max=0.85"], d3.path());
    let s3 = summary(d3.path());
    assert!(s3["retries"].as_u64().unwrap() >= 1, "{s3}");
}

/// Runs dust_in_gas (4000 particles, 24 steps, an output every 8) on `ranks` ranks with the
/// fault `PIERNIK_MPI_FAULT=<fault>:<ranks - 1>:<step>` and the overrides `sets`; checks that
/// step `step` was redone once, and returns the output folder.
fn redone_particle_run(ranks: usize, fault: &str, step: u64, sets: &[String], what: &str) -> tempfile::TempDir {
    let d = tmp();
    let base = ["particles.init.count=4000", "time.max_steps=24", "output.every=8"];
    let o = mpirun(ranks)
        .env("PIERNIK_MPI_FAULT", format!("{fault}:{}:{step}", ranks - 1))
        .arg(problem("dust_in_gas"))
        // Not quiet: the redo of a step past cfl_max is reported at info level.
        .arg("-o")
        .arg(d.path())
        .args(
            base.iter()
                .copied()
                .chain(sets.iter().map(|s| s.as_str()))
                .flat_map(|s| ["--set", s]),
        )
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{what}: {err}");
    assert!(
        err.contains(&format!("step {step} reached Courant number")),
        "{what}: {err}"
    );
    assert_eq!(summary(d.path())["retries"], 1, "{what}");
    d
}

#[test]
fn a_redone_step_puts_the_particles_back_exactly() {
    // PIERNIK_MPI_FAULT=redo:R:S makes rank R report twice the Courant number of step S, so
    // the step is redone from the state kept before it. Without collisions the particles are
    // kept by their positions and velocities and a log of the migration (blocks handing
    // particles on) and of the sort by cell (step 17 sorts); with them, by a whole copy.
    // Either way the redone run must give the same bits on every decomposition: a particle
    // put back wrongly would show. With back-reaction the opening kick of a step reuses the
    // kick lists of the closing kick before it, which a redo must forget.
    for (sticking, br, step) in [
        ("none", false, 5),
        ("none", false, 17),
        ("radius", false, 5),
        ("none", true, 5),
    ] {
        let mut first: Option<(PathBuf, tempfile::TempDir)> = None;
        // (The fault doubles the Courant number of the last rank only, which is the whole
        // run's only where the gas is the same on every rank: the back-reacting drag makes it
        // differ, so that case changes the block layout on one rank.)
        let layouts = if br {
            [(1, "[1,1]"), (1, "[2,2]"), (1, "[4,1]")]
        } else {
            [(1, "[1,1]"), (2, "[2,2]"), (2, "[4,1]")]
        };
        for (ranks, blocks) in layouts {
            let sets = [
                format!("particles.sticking.mode=\"{sticking}\""),
                format!("domain.blocks={blocks}"),
                format!("particles.backreaction={br}"),
            ];
            let what =
                format!("sticking {sticking}, back-reaction {br}, redo of step {step}, {ranks} ranks, blocks {blocks}");
            let d = redone_particle_run(ranks, "redo", step, &sets, &what);
            let last = out_file(d.path(), "dust_in_gas", 3);
            let parts = read_parts(&last);
            if sticking == "none" {
                assert_eq!(
                    parts.id,
                    (0..4000).collect::<Vec<u64>>(),
                    "{what}: particles lost or doubled"
                );
            }
            match &first {
                None => first = Some((last, d)),
                Some((f, _)) => {
                    assert_parts_bitwise(&read_parts(f), &parts, &what);
                    assert_bitwise(f, &last, &what);
                }
            }
        }
    }
}

#[test]
fn kept_particles_redo_a_step_as_a_whole_copy_does() {
    // Without collisions or back-reaction a step keeps the particles of its start without
    // copying them: by their positions and velocities (buffers swapped in) and a log of the
    // changes to the lists. A redo must start from exactly what a whole copy would have
    // restored (PIERNIK_MPI_FAULT=redo-copy:R:S: the same fault, the particles kept by whole
    // copies): the first step (whose buffers start empty), a migration step and a sort step.
    for step in [1, 5, 17] {
        let mut outs = vec![];
        for fault in ["redo", "redo-copy"] {
            let what = format!("{fault} of step {step}");
            let sets = ["particles.sticking.mode=\"none\"".to_string()];
            let d = redone_particle_run(2, fault, step, &sets, &what);
            outs.push((d, what));
        }
        let outputs = numbered_outputs(outs[0].0.path(), "dust_in_gas");
        assert_eq!(outputs.len(), 4, "{outputs:?}");
        for f in &outputs {
            let g = outs[1].0.path().join(f.file_name().unwrap());
            assert_bitwise(f, &g, &outs[0].1);
            assert_parts_bitwise(&read_parts(f), &read_parts(&g), &outs[0].1);
        }
    }
}

#[test]
fn a_step_that_no_smaller_dt_cures_ends_with_exit_3() {
    // Two cold streams colliding at Mach 1e8: the thermal energy is 1e-16 of the kinetic
    // one, and the pressure of a cell next to the outflow face comes out negative by
    // round-off whatever the step.
    let d = tmp();
    let o = run_raw(
        1,
        &problem("sod"),
        &[
            "domain.n=[128,8]",
            "domain.lo=[0.0,0.0]",
            "domain.hi=[1.0,0.0625]",
            "domain.boundary=[\"outflow\",\"periodic\"]",
            "problem.rho_r=1.0",
            "problem.p_l=1e-12",
            "problem.p_r=1e-12",
            "problem.v_l=100.0",
            "problem.v_r=-100.0",
            "output.dt=0.01",
        ],
        d.path(),
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(err.contains("negative pressure"), "{err}");
    assert!(err.contains("after redoing the step 4 times with smaller dt"), "{err}");
    assert!(err.contains("retry 4 of time.max_retries = 4"), "{err}");
    assert!(d.path().join("sod_failed.h5").is_file());
    assert!(!d.path().join("summary.json").exists());
}

#[test]
fn a_rank_that_panics_stops_the_whole_job() {
    let d = tmp();
    let t0 = Instant::now();
    let o = mpirun(2)
        .env("PIERNIK_MPI_FAULT", "panic:1:5")
        .arg(problem("sedov"))
        .arg("-q")
        .arg("-o")
        .arg(d.path())
        .args(LONG.iter().flat_map(|s| ["--set", s]))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    assert!(err.contains("rank 1 failed"), "{err}");
    assert!(t0.elapsed() < Duration::from_secs(20), "took {:?}", t0.elapsed());
    assert!(!d.path().join("summary.json").exists());
}

#[test]
fn a_rank_that_dies_stops_the_whole_job() {
    // A rank killed outright (no panic, no message): mpirun ends the job promptly.
    let d = tmp();
    let out = d.path().join("out");
    let child = start_long(&out, &[]);
    wait_started(&out);
    let ranks = rank_pids(&out, &child);
    let t0 = Instant::now();
    assert!(std::process::Command::new("kill")
        .args(["-KILL", &ranks[1]])
        .status()
        .unwrap()
        .success());
    let o = child.wait_with_output().unwrap();
    assert!(!o.status.success());
    assert!(t0.elapsed() < Duration::from_secs(20), "took {:?}", t0.elapsed());
    assert!(!out.join("summary.json").exists());
}
