//! Many mpirun jobs at the same moment, as when two test suites (or a suite and other MPI
//! jobs) run on one machine: every job has a session directory of its own (see
//! `common::mpirun`), so none fails in `orte_init` because another job removed the session
//! folder they would otherwise share; every run ends with its outputs, and the directories
//! are removed with their jobs.

mod common;
use common::*;
use std::time::{Duration, Instant};

/// Two suites' worth of runs and more: 12 runs of 2 ranks (24 rank processes and 12 mpirun
/// on the machine's cores), all started before any is waited for.
const RUNS: usize = 12;

#[test]
fn twelve_mpirun_jobs_at_once_all_succeed_each_in_its_own_session_directory() {
    let d = tmp();
    let steps = 40;
    let sets = [
        "domain.n=[256]".to_string(),
        format!("time.max_steps={steps}"),
        "time.t_end=1e9".to_string(),
        "output.dt=1e9".to_string(),
        "output.every=20".to_string(),
    ];
    let mut jobs = Vec::new();
    for k in 0..RUNS {
        let out = d.path().join(format!("run{k:02}"));
        let mut c = mpirun(2);
        c.arg(problem("sod")).arg("-q").arg("-o").arg(&out);
        for s in &sets {
            c.arg("--set").arg(s);
        }
        let session = c.session().to_path_buf();
        let child = c
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .expect("cannot start mpirun");
        jobs.push((out, session, child));
    }
    // Each job's OpenMPI session folder (`ompi.<host>.<uid>`) appears in the job's own
    // directory while it runs: poll until every job has been seen there or has ended.
    let mut seen = [false; RUNS];
    let t0 = Instant::now();
    while t0.elapsed() < Duration::from_secs(120) {
        for (k, (_, session, _)) in jobs.iter().enumerate() {
            if !seen[k] {
                seen[k] = std::fs::read_dir(session)
                    .map(|r| {
                        r.flatten()
                            .any(|e| e.file_name().to_string_lossy().starts_with("ompi."))
                    })
                    .unwrap_or(false);
            }
        }
        if seen.iter().all(|&s| s) || jobs.iter().all(|(out, _, _)| out.join("summary.json").exists()) {
            break;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let mut failures = Vec::new();
    for (k, (out, session, child)) in jobs.into_iter().enumerate() {
        let o = child.wait_with_output().expect("mpirun");
        assert!(!session.exists(), "run {k}: {} left behind", session.display());
        if !o.status.success() {
            failures.push(format!(
                "run {k}: {:?}\nstderr:\n{}",
                o.status,
                String::from_utf8_lossy(&o.stderr)
            ));
            continue;
        }
        let s = summary(&out);
        assert_eq!(s["steps"], steps, "run {k}: {s}");
        assert_eq!(s["ranks"], 2, "run {k}: {s}");
        let files = numbered_outputs(&out, "sod");
        assert_eq!(files.len(), 3, "run {k}: outputs {files:?}");
        assert_eq!(field(files.last().unwrap(), "gas_density").len(), 256, "run {k}");
        assert!(seen[k], "run {k}: no OpenMPI session folder in {}", session.display());
    }
    assert!(
        failures.is_empty(),
        "{} of {RUNS} runs failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}
