//! Failed writes: a full disk (a small tmpfs) and an output folder that vanishes end the run
//! with exit 1 and a message; the outputs and checkpoints written before are intact and no
//! temporary file is left behind.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::*;

/// A tmpfs of `size` mounted on a fresh folder, unmounted when dropped.
struct SmallDisk {
    dir: tempfile::TempDir,
}

impl SmallDisk {
    fn new(size: &str) -> Option<SmallDisk> {
        let dir = tmp();
        let st = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(dir.path())
            .status()
            .ok()?;
        st.success().then_some(SmallDisk { dir })
    }
    fn path(&self) -> &Path {
        self.dir.path()
    }
}

impl Drop for SmallDisk {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(self.dir.path()).status();
    }
}

fn files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    v.sort();
    v
}

#[test]
fn a_full_disk_ends_the_run_with_exit_1_and_keeps_what_was_written() {
    let root = unsafe { libc_geteuid() } == 0;
    let Some(disk) = SmallDisk::new("2m") else {
        assert!(!root, "running as root, but a tmpfs could not be mounted");
        eprintln!("SKIPPED: mounting a tmpfs needs root");
        return;
    };
    let out = disk.path().join("out");
    // About 200 kB per output and checkpoint: the disk fills after a few of each.
    let o = run_raw(
        2,
        &problem("sod"),
        &[
            "domain.n=[4096]",
            "output.every=20",
            "output.checkpoint_dt=0.01",
            "time.t_end=0.2",
        ],
        &out,
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "stderr: {err}");
    assert!(err.contains("writing"), "names what it was writing: {err}");
    assert!(err.contains("the disk is full"), "{err}");
    let fs = files(&out);
    assert!(
        fs.iter()
            .all(|p| !p.file_name().unwrap().to_string_lossy().ends_with(".part")),
        "temporary file left: {fs:?}"
    );
    assert!(!out.join("summary.json").exists());
    // Every output and checkpoint under a final name is complete and readable.
    let outs = numbered_outputs(&out, "sod");
    assert!(outs.len() >= 2, "{fs:?}");
    for f in &outs {
        assert_eq!(field(f, "gas_density").len(), 4096, "{}", f.display());
    }
    let cks: Vec<&PathBuf> = fs
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "res"))
        .collect();
    assert!(!cks.is_empty(), "{fs:?}");
    for c in &cks {
        let h = hdf5::File::open(c).unwrap();
        assert_eq!(
            h.dataset("state/var_00").unwrap().read_raw::<f64>().unwrap().len(),
            4096
        );
    }
    // The last checkpoint continues the run (elsewhere) to its end.
    let cont = tmp();
    let mut c = mpirun(1);
    c.arg(problem("sod")).arg("-q").arg("-o").arg(cont.path());
    for s in [
        "domain.n=[4096]",
        "output.every=20",
        "output.checkpoint_dt=0.01",
        "time.t_end=0.2",
    ] {
        c.arg("--set").arg(s);
    }
    let o = c.arg("--restart").arg(cks.last().unwrap()).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn a_vanished_output_folder_ends_the_run_with_exit_1() {
    let d = tmp();
    let out = d.path().join("out");
    let mut c = mpirun(2);
    c.arg(problem("sedov")).arg("-q").arg("-o").arg(&out);
    for s in [
        "domain.n=[128,128]",
        "domain.lo=[-0.5,-0.5]",
        "domain.hi=[0.5,0.5]",
        "domain.boundary=[\"outflow\",\"outflow\"]",
        "time.t_end=0.08",
        "output.every=5",
    ] {
        c.arg("--set").arg(s);
    }
    let child = c
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while !out.join("sedov_0001.h5").exists() {
        assert!(t0.elapsed().as_secs() < 60, "the run did not start");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    // The folder vanishes at once (renamed away, then removed): removed file by file, it
    // would still exist, half emptied, when a write into it fails.
    let gone = d.path().join("gone");
    std::fs::rename(&out, &gone).unwrap();
    while let Err(e) = std::fs::remove_dir_all(&gone) {
        assert!(t0.elapsed().as_secs() < 60, "cannot remove the output folder: {e}");
    }
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "stderr: {err}");
    // The write that fails is the next output or, if the folder went between the two, the
    // XDMF index beside it; either is named.
    assert!(
        err.contains(".sedov_00") || err.contains("sedov.xdmf'"),
        "names the file: {err}"
    );
    assert!(err.contains("no longer exists"), "{err}");
}

/// A write that fails on one rank only (the output folder vanishing between the ranks'
/// opens does this) must not leave the other rank waiting inside HDF5 for ever: the rank
/// that failed waits a bounded time for the others, then aborts the job with exit 1.
#[test]
fn a_write_failing_on_one_rank_alone_ends_the_job() {
    let d = tmp();
    let t0 = std::time::Instant::now();
    let o = mpirun(2)
        .env("PIERNIK_MPI_FAULT", "write:1:2")
        .arg(problem("sedov"))
        .arg("-q")
        .arg("-o")
        .arg(d.path())
        .args(["--set", "domain.n=[64,64]", "--set", "domain.lo=[-0.5,-0.5]"])
        .args(["--set", "domain.hi=[0.5,0.5]", "--set", "output.every=5"])
        .args([
            "--set",
            "domain.boundary=[\"outflow\",\"outflow\"]",
            "--set",
            "time.t_end=0.05",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "stderr: {err}");
    assert!(t0.elapsed().as_secs() < 30, "took {:?}", t0.elapsed());
    assert!(
        err.contains("rank 1 could not write") && err.contains("sedov_0001.h5"),
        "{err}"
    );
    assert!(err.contains("aborting all ranks"), "{err}");
    // The output written before is complete.
    let f0 = d.path().join("sedov_0000.h5");
    assert_eq!(field(&f0, "gas_density").len(), 64 * 64);
    assert!(!d.path().join("sedov_0001.h5").exists());
}

extern "C" {
    #[link_name = "geteuid"]
    fn libc_geteuid() -> u32;
}
