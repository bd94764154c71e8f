//! Shared helpers of the integration tests: launching the code under mpirun, reading its
//! outputs, and the exact solutions the runs are compared with.
#![allow(dead_code)]

pub mod exact;
pub mod mhd_exact;
pub mod particles;

use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::rc::Rc;

/// The problem file of a shipped problem.
pub fn problem(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("run")
        .join(name)
        .join("problem.toml")
}

/// The binary under test.
pub fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_piernik-mpi")
}

/// A fresh session directory for one mpirun, removed when the last of its holders (the
/// [`Mpirun`] and the [`MpiChild`] it started) is dropped. OpenMPI otherwise puts the
/// session directories of all jobs of a user into one folder, `/tmp/ompi.<host>.<uid>`,
/// which a job that ends removes when it is empty: a job starting at that moment finds the
/// folder gone between its `mkdir` ("File exists") and its `stat`, and `orte_init` fails.
/// The folder is directly under /tmp, so that the paths of the sockets OpenMPI and PMIx
/// create in it stay short of the ~100-byte limit of a socket path.
fn session_dir() -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix("ompi-")
        .tempdir_in("/tmp")
        .expect("cannot create a session directory for mpirun under /tmp")
}

/// An mpirun of the code, with a session directory of its own (see [`session_dir`]): the
/// runs of the tests, of two suites at once, or of other MPI jobs on the machine do not
/// share one. Built like a [`Command`]; [`Mpirun::output`] runs it to its end,
/// [`Mpirun::spawn`] starts it in the background (the [`MpiChild`] keeps the folder).
pub struct Mpirun {
    cmd: Command,
    session: Rc<tempfile::TempDir>,
}

impl Mpirun {
    pub fn arg<S: AsRef<OsStr>>(&mut self, a: S) -> &mut Self {
        self.cmd.arg(a);
        self
    }
    pub fn args<I: IntoIterator<Item = S>, S: AsRef<OsStr>>(&mut self, a: I) -> &mut Self {
        self.cmd.args(a);
        self
    }
    pub fn env<K: AsRef<OsStr>, V: AsRef<OsStr>>(&mut self, k: K, v: V) -> &mut Self {
        self.cmd.env(k, v);
        self
    }
    pub fn current_dir<P: AsRef<Path>>(&mut self, dir: P) -> &mut Self {
        self.cmd.current_dir(dir);
        self
    }
    pub fn stdout<T: Into<Stdio>>(&mut self, s: T) -> &mut Self {
        self.cmd.stdout(s);
        self
    }
    pub fn stderr<T: Into<Stdio>>(&mut self, s: T) -> &mut Self {
        self.cmd.stderr(s);
        self
    }
    /// The session directory of this run.
    pub fn session(&self) -> &Path {
        self.session.path()
    }
    /// Runs mpirun to its end and collects its output.
    pub fn output(&mut self) -> std::io::Result<Output> {
        self.cmd.output()
    }
    /// Starts mpirun in the background.
    pub fn spawn(&mut self) -> std::io::Result<MpiChild> {
        Ok(MpiChild {
            child: self.cmd.spawn()?,
            _session: Rc::clone(&self.session),
        })
    }
}

/// An mpirun started by [`Mpirun::spawn`]; holds its session directory until dropped.
pub struct MpiChild {
    child: Child,
    _session: Rc<tempfile::TempDir>,
}

impl MpiChild {
    /// The process id of mpirun.
    pub fn id(&self) -> u32 {
        self.child.id()
    }
    /// Waits for mpirun to end and collects its output.
    pub fn wait_with_output(self) -> std::io::Result<Output> {
        self.child.wait_with_output()
    }
}

/// An mpirun of the code on `ranks` ranks, in a session directory of its own (with a
/// time-out so a deadlock fails the test instead of hanging it).
pub fn mpirun(ranks: usize) -> Mpirun {
    let session = session_dir();
    let mut c = Command::new("mpirun");
    c.args(["--oversubscribe", "--timeout", "600", "-n", &ranks.to_string()])
        .args(["--mca", "mpi_yield_when_idle", "1"])
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .env("OMPI_MCA_pml", "ob1")
        .env("OMPI_MCA_btl", "self,vader")
        .env("OMPI_MCA_rmaps_base_oversubscribe", "1")
        // OpenMPI's session directories (orte_tmpdir_base), and PMIx's files (TMPDIR).
        .env("OMPI_MCA_orte_tmpdir_base", session.path())
        .env("TMPDIR", session.path())
        .stdin(Stdio::null())
        .arg(bin());
    Mpirun {
        cmd: c,
        session: Rc::new(session),
    }
}

/// The code started directly, as one rank (MPI's singleton start), with a session directory
/// of its own as [`mpirun`] gives: for the checks of bad input, which end before any step and
/// need no launcher (a start costs 0.1 s instead of 2 s).
pub fn singleton() -> Mpirun {
    let session = session_dir();
    let mut c = Command::new(bin());
    c.env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .env("OMPI_MCA_orte_tmpdir_base", session.path())
        .env("TMPDIR", session.path())
        .stdin(Stdio::null());
    Mpirun {
        cmd: c,
        session: Rc::new(session),
    }
}

/// Runs `problem` on `ranks` ranks with `sets` overrides into `out`; returns the process
/// output (any exit code).
pub fn run_raw(ranks: usize, problem: &Path, sets: &[&str], out: &Path) -> Output {
    run_raw_env(ranks, problem, sets, out, &[])
}

/// [`run_raw`] with the environment variables `env` set.
pub fn run_raw_env(ranks: usize, problem: &Path, sets: &[&str], out: &Path, env: &[(&str, &str)]) -> Output {
    let mut c = mpirun(ranks);
    c.arg(problem).arg("-q").arg("-o").arg(out);
    for s in sets {
        c.arg("--set").arg(s);
    }
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("cannot start mpirun")
}

/// Runs and requires success.
pub fn run_ok(ranks: usize, problem: &Path, sets: &[&str], out: &Path) -> Output {
    run_ok_env(ranks, problem, sets, out, &[])
}

/// [`run_ok`] with the environment variables `env` set.
pub fn run_ok_env(ranks: usize, problem: &Path, sets: &[&str], out: &Path, env: &[(&str, &str)]) -> Output {
    let o = run_raw_env(ranks, problem, sets, out, env);
    assert!(
        o.status.success(),
        "run of {} on {ranks} ranks with {sets:?} failed: {:?}\nstdout:\n{}\nstderr:\n{}",
        problem.display(),
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// Runs `problem` as one rank with the overrides `sets` into a new output folder and asserts
/// that it is refused: exit code 2, a message that names `key`, and no output folder made.
pub fn assert_refused(problem: &Path, sets: &[&str], key: &str) {
    let dir = tmp();
    let out = dir.path().join("out");
    let mut c = singleton();
    c.arg(problem).args(["-q", "-o"]).arg(&out);
    for s in sets {
        c.args(["--set", s]);
    }
    let o = c.output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(
        o.status.code(),
        Some(2),
        "--set {sets:?}: exit {:?}\n{err}",
        o.status.code()
    );
    assert!(
        err.contains(key),
        "--set {sets:?}: the message does not name {key}:\n{err}"
    );
    assert!(!out.exists(), "--set {sets:?}: the output folder was made");
}

/// A fresh temporary folder.
pub fn tmp() -> tempfile::TempDir {
    tempfile::Builder::new().prefix("piernik-test-").tempdir().unwrap()
}

/// The path of output number `n` of base name `base` in `dir`.
pub fn out_file(dir: &Path, base: &str, n: u32) -> PathBuf {
    dir.join(format!("{base}_{n:04}.h5"))
}

/// Reads a field of a GDF output as a flat vector (x fastest).
pub fn field(file: &Path, name: &str) -> Vec<f64> {
    let f = hdf5::File::open(file).unwrap_or_else(|e| panic!("open {}: {e}", file.display()));
    let ds = f
        .dataset(&format!("data/grid_0000000000/{name}"))
        .unwrap_or_else(|e| panic!("{name} in {}: {e}", file.display()));
    ds.read_raw::<f64>().unwrap()
}

/// The names of all fields of an output.
pub fn field_names(file: &Path) -> Vec<String> {
    let f = hdf5::File::open(file).unwrap();
    f.group("data/grid_0000000000").unwrap().member_names().unwrap()
}

/// `current_time` of an output.
pub fn time_of(file: &Path) -> f64 {
    let f = hdf5::File::open(file).unwrap();
    f.group("simulation_parameters")
        .unwrap()
        .attr("current_time")
        .unwrap()
        .read_scalar::<f64>()
        .unwrap()
}

/// The run summary as JSON.
pub fn summary(dir: &Path) -> serde_json::Value {
    let t = std::fs::read_to_string(dir.join("summary.json")).expect("summary.json");
    serde_json::from_str(&t).unwrap()
}

/// Mean absolute difference.
pub fn l1(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum::<f64>() / a.len() as f64
}

/// Asserts two field sets are identical to the last bit.
pub fn assert_bitwise(a: &Path, b: &Path, what: &str) {
    let na = field_names(a);
    assert_eq!(na, field_names(b), "{what}: field lists differ");
    for n in &na {
        let (x, y) = (field(a, n), field(b, n));
        assert_eq!(x.len(), y.len());
        let diff = x.iter().zip(&y).position(|(p, q)| p.to_bits() != q.to_bits());
        assert!(
            diff.is_none(),
            "{what}: field {n} differs at index {:?}: {} vs {}",
            diff,
            x[diff.unwrap()],
            y[diff.unwrap()]
        );
    }
}

/// The numbered outputs `<base>_NNNN.h5` in `dir`, in order.
pub fn numbered_outputs(dir: &Path, base: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("read {}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let n = p.file_name().unwrap().to_string_lossy();
            n.strip_prefix(base)
                .and_then(|r| r.strip_prefix('_'))
                .and_then(|r| r.strip_suffix(".h5"))
                .is_some_and(|num| num.len() == 4 && num.bytes().all(|c| c.is_ascii_digit()))
        })
        .collect();
    v.sort();
    v
}
