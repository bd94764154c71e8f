//! Bad input (problem file, `--set`, command line, output folder) on 2 ranks: exit code 2,
//! one clear message on stderr naming the key, file or value and what is allowed, and not a
//! single file or folder written.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Output;
use std::time::{Duration, SystemTime};

use common::{mpirun, problem, tmp};

/// A valid 1-D scene (Sod, 64 cells) that the cases break one key at a time.
const BASE: &str = r#"
[problem]
name = "sod"

[domain]
n = [64]
lo = [0.0]
hi = [1.0]
boundary = ["outflow"]

[time]
t_end = 0.05

[fluids.gas]
kind = "adiabatic"
gamma = 1.4

[output]
dir = "out"
dt = 0.01
"#;

/// Every file and folder under `dir`: path -> (is a folder, size, mtime).
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, (bool, u64, SystemTime)> {
    let mut m = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let e = e.unwrap();
            let md = e.metadata().unwrap();
            if md.is_dir() {
                stack.push(e.path());
            }
            m.insert(e.path(), (md.is_dir(), md.len(), md.modified().unwrap()));
        }
    }
    m
}

/// A scratch folder holding `problem.toml` with `text`; the runs start in it, so a default
/// (relative) output folder would appear there.
struct Case {
    dir: tempfile::TempDir,
}

impl Case {
    fn new(text: &str) -> Case {
        let dir = tmp();
        std::fs::write(dir.path().join("problem.toml"), text).unwrap();
        Case { dir }
    }
    fn path(&self) -> &Path {
        self.dir.path()
    }
    fn problem(&self) -> PathBuf {
        self.path().join("problem.toml")
    }
    fn out(&self) -> PathBuf {
        self.path().join("out")
    }
    /// Runs the code on 2 ranks in the scratch folder with `args` (nothing added).
    fn run(&self, args: &[&str]) -> Output {
        let mut c = mpirun(2);
        c.current_dir(self.path()).args(args);
        c.output().expect("cannot start mpirun")
    }
    /// Runs the scene with `-q -o out` and the `--set` overrides.
    fn run_sets(&self, sets: &[&str]) -> Output {
        let mut args: Vec<String> = vec![
            self.problem().display().to_string(),
            "-q".into(),
            "-o".into(),
            self.out().display().to_string(),
        ];
        for s in sets {
            args.push("--set".into());
            args.push(s.to_string());
        }
        let args: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
        self.run(&args)
    }
}

/// The message the code printed: the stderr lines from the first `error:` on, up to the
/// first line of mpirun's own report (a line of dashes).
fn message(stderr: &str) -> String {
    let start = stderr.find("error:").unwrap_or(0);
    stderr[start..]
        .lines()
        .take_while(|l| !l.starts_with("-----"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Checks a rejected run: exit code 2, exactly one `error:` message on stderr containing
/// every fragment (each once), nothing on stdout, no panic; prints the message.
fn expect_rejected(what: &str, o: &Output, fragments: &[&str]) -> String {
    let stdout = String::from_utf8_lossy(&o.stdout);
    let stderr = String::from_utf8_lossy(&o.stderr);
    let ctx = format!("{what}\n--- stdout:\n{stdout}\n--- stderr:\n{stderr}");
    assert_eq!(
        o.status.code(),
        Some(2),
        "{what}: exit code {:?}, want 2\n{ctx}",
        o.status
    );
    assert_eq!(
        stderr.matches("error:").count(),
        1,
        "{what}: the error must be printed exactly once (once in all, not once per rank)\n{ctx}"
    );
    assert!(!stderr.contains("panicked"), "{what}: panicked\n{ctx}");
    assert!(
        !stdout.contains("error"),
        "{what}: the error belongs on stderr only\n{ctx}"
    );
    let msg = message(&stderr);
    for f in fragments {
        assert_eq!(
            msg.matches(f).count(),
            1,
            "{what}: the message should contain {f:?} once\n{ctx}"
        );
    }
    println!("{what}:\n  {}", msg.replace('\n', "\n  "));
    msg
}

/// Runs `BASE` with `sets` and checks the rejection and that nothing was written.
fn reject_sets(what: &str, sets: &[&str], fragments: &[&str]) -> String {
    let c = Case::new(BASE);
    let before = snapshot(c.path());
    let o = c.run_sets(sets);
    let msg = expect_rejected(what, &o, fragments);
    assert!(!c.out().exists(), "{what}: the output folder was created");
    assert_eq!(snapshot(c.path()), before, "{what}: files were written");
    msg
}

/// Runs the problem file `text` (with `-o out`) and checks the rejection.
fn reject_file(what: &str, text: &str, fragments: &[&str]) -> String {
    reject_file_sets(what, text, &[], fragments)
}

fn reject_file_sets(what: &str, text: &str, sets: &[&str], fragments: &[&str]) -> String {
    let c = Case::new(text);
    let before = snapshot(c.path());
    let o = c.run_sets(sets);
    let msg = expect_rejected(what, &o, fragments);
    assert!(!c.out().exists(), "{what}: the output folder was created");
    assert_eq!(snapshot(c.path()), before, "{what}: files were written");
    msg
}

#[test]
fn base_scene_is_valid() {
    // The cases below are rejected for the one key they break, not for the rest.
    let c = Case::new(BASE);
    let p = c.problem().display().to_string();
    let o = c.run(&[&p, "--check", "-q"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn toml_syntax_error_names_file_line_and_column() {
    let text = BASE.replace("[domain]", "[domain");
    let line = text.lines().position(|l| l == "[domain").unwrap() + 1;
    reject_file(
        "TOML syntax error",
        &text,
        &["problem.toml' is not valid TOML", &format!("line {line}, column")],
    );
}

#[test]
fn unknown_top_level_table() {
    let text = BASE.replace("[output]", "[outptu]");
    reject_file(
        "unknown top-level table",
        &text,
        &[
            "unknown table 'outptu'",
            "did you mean [output]?",
            "valid: problem, domain",
        ],
    );
}

#[test]
fn unknown_domain_key_suggests_the_right_one() {
    let text = BASE.replace("n = [64]", "n = [64]\nbocks = [2]");
    reject_file(
        "unknown key in [domain]",
        &text,
        &["unknown key 'bocks' in [domain]", "did you mean 'blocks'?"],
    );
}

#[test]
fn wrong_type() {
    reject_sets(
        "wrong type (domain.n = \"abc\")",
        &[r#"domain.n="abc""#],
        &[r#"domain.n = "abc""#, "wrong type", "expected an array"],
    );
    reject_sets(
        "wrong type (time.t_end = \"abc\")",
        &[r#"time.t_end="abc""#],
        &[r#"time.t_end = "abc""#, "expected a number"],
    );
}

#[test]
fn zero_cells() {
    reject_sets(
        "domain.n = [0]",
        &["domain.n=[0]"],
        &["domain.n[0] = 0", "must be >= 1"],
    );
}

#[test]
fn lo_not_below_hi() {
    reject_sets(
        "lo >= hi",
        &["domain.lo=[1.0]"],
        &["domain.lo[0] = 1 is not below domain.hi[0] = 1", "lo must be < hi"],
    );
}

#[test]
fn cfl_out_of_range() {
    reject_sets("cfl = 1.5", &["time.cfl=1.5"], &["time.cfl = 1.5", "must be in (0, 1]"]);
    reject_sets("cfl = 0", &["time.cfl=0"], &["time.cfl = 0", "must be in (0, 1]"]);
}

#[test]
fn t_end_not_positive() {
    reject_sets(
        "t_end = nan",
        &["time.t_end=nan"],
        &["time.t_end = NaN", "must be a finite number > 0"],
    );
    reject_sets(
        "t_end negative",
        &["time.t_end=-0.5"],
        &["time.t_end = -0.5", "must be a finite number > 0"],
    );
}

#[test]
fn unknown_fluid_kind() {
    reject_sets(
        "fluid kind \"plasma\"",
        &[r#"fluids.gas.kind="plasma""#],
        &["fluids.gas.kind = 'plasma'", "use one of: adiabatic, isothermal, dust"],
    );
}

#[test]
fn missing_gamma() {
    let text = BASE.replace("gamma = 1.4\n", "");
    reject_file(
        "missing gamma",
        &text,
        &[
            "fluids.gas.gamma is missing",
            "kind = \"adiabatic\"",
            "add e.g. gamma = 1.4",
        ],
    );
}

#[test]
fn missing_required_key_and_table() {
    let text = BASE.replace("t_end = 0.05\n", "cfl = 0.5\n");
    reject_file(
        "missing t_end",
        &text,
        &["the required key 'time.t_end' is missing", "add t_end = ... to [time]"],
    );
    let text = BASE.replace("[time]\nt_end = 0.05\n", "");
    reject_file("missing [time]", &text, &["the table [time] is missing"]);
}

#[test]
fn bad_boundary() {
    reject_sets(
        "boundary \"open\"",
        &[r#"domain.boundary=["open"]"#],
        &[
            r#"domain.boundary[0] = "open""#,
            r#""periodic", "outflow", "reflecting""#,
        ],
    );
}

#[test]
fn blocks_not_dividing_n() {
    reject_sets(
        "blocks not dividing n",
        &["domain.blocks=[3]"],
        &[
            "domain.blocks[0] = 3",
            "must divide domain.n[0] = 64",
            "use one of 1, 2, 4, 8, 16",
        ],
    );
}

#[test]
fn more_ranks_than_blocks() {
    reject_sets(
        "blocks = [1] on 2 ranks",
        &["domain.blocks=[1]"],
        &[
            "domain.blocks = [1]",
            "for 2 ranks",
            "give at least 2 blocks or run on fewer ranks",
        ],
    );
}

#[test]
fn unknown_problem_name() {
    reject_sets(
        "unknown problem",
        &["problem.name=sood"],
        &[
            "problem.name = 'sood' is not a registered problem",
            "did you mean 'sod'?",
            "registered: sod",
        ],
    );
}

#[test]
fn unknown_problem_parameter() {
    reject_sets(
        "unknown problem parameter",
        &["problem.rho_ll=1.0"],
        &[
            "unknown key 'rho_ll' in [problem]",
            "did you mean 'rho_l'?",
            "valid keys: direction",
        ],
    );
}

#[test]
fn problem_needs_its_fluid() {
    reject_sets(
        "problem without its fluid",
        &[
            "problem.name=dust_fronts",
            "domain.n=[32,32]",
            "domain.lo=[0.0,0.0]",
            "domain.hi=[1.0,1.0]",
            r#"domain.boundary=["periodic","periodic"]"#,
        ],
        &["problem 'dust_fronts' needs a fluid [fluids.dust]"],
    );
}

#[test]
fn missing_problem_file() {
    let c = Case::new(BASE);
    let before = snapshot(c.path());
    let missing = c.path().join("no_such_problem.toml");
    let o = c.run(&[&missing.display().to_string(), "-o", &c.out().display().to_string()]);
    expect_rejected(
        "missing problem file",
        &o,
        &["cannot read the problem file", "no_such_problem.toml", "No such file"],
    );
    assert!(!c.out().exists());
    assert_eq!(snapshot(c.path()), before);
}

#[test]
fn set_with_malformed_value() {
    reject_sets(
        "--set with a malformed value",
        &["time.t_end=[1,"],
        &["--set time.t_end: '[1,' is not a TOML value", "strings need quotes"],
    );
    reject_sets(
        "--set without '='",
        &["time.t_end"],
        &["--set 'time.t_end': expected KEY=VALUE"],
    );
}

#[test]
fn set_of_unknown_key() {
    reject_sets(
        "--set of an unknown key",
        &["time.tend=1.0"],
        &["unknown key 'tend' in [time]", "did you mean 't_end'?"],
    );
}

#[test]
fn output_folder_under_proc() {
    let c = Case::new(BASE);
    let p = c.problem().display().to_string();
    let o = c.run(&[&p, "-q", "-o", "/proc/piernik-test"]);
    expect_rejected(
        "-o /proc/piernik-test",
        &o,
        &[
            "cannot create the output folder '/proc/piernik-test'",
            "choose a writable folder (-o DIR)",
        ],
    );
    assert!(!Path::new("/proc/piernik-test").exists());
}

#[test]
fn output_folder_under_a_regular_file() {
    let c = Case::new(BASE);
    std::fs::write(c.path().join("plain_file"), b"x").unwrap();
    let before = snapshot(c.path());
    let p = c.problem().display().to_string();
    let bad = c.path().join("plain_file").join("out");
    let o = c.run(&[&p, "-q", "-o", &bad.display().to_string()]);
    expect_rejected(
        "output folder whose parent is a regular file",
        &o,
        &[
            "cannot create the output folder",
            "plain_file/out",
            "Not a directory",
            "choose a writable folder",
        ],
    );
    assert_eq!(snapshot(c.path()), before);
    // The folder itself a regular file.
    let o = c.run(&[&p, "-q", "-o", &c.path().join("plain_file").display().to_string()]);
    expect_rejected(
        "output folder that is a regular file",
        &o,
        &["plain_file' exists and is not a folder", "choose another output folder"],
    );
    assert_eq!(snapshot(c.path()), before);
}

#[test]
fn failed_output_folder_leaves_no_parents() {
    // The parent folders are created, then the last component (too long a name) fails:
    // the folders created on the way are removed again.
    let c = Case::new(BASE);
    let before = snapshot(c.path());
    let p = c.problem().display().to_string();
    let bad = c.path().join("new").join("sub").join("x".repeat(300));
    let o = c.run(&[&p, "-q", "-o", &bad.display().to_string()]);
    expect_rejected(
        "output folder that cannot be created",
        &o,
        &["cannot create the output folder", "choose a writable folder"],
    );
    assert!(
        !c.path().join("new").exists(),
        "the parents of the output folder were left behind"
    );
    assert_eq!(snapshot(c.path()), before);
}

#[test]
fn restart_from_a_missing_file_is_refused() {
    let c = Case::new(BASE);
    let before = snapshot(c.path());
    let p = c.problem().display().to_string();
    let o = c.run(&[&p, "-q", "-o", "out", "--restart", "out/sod_0000.res"]);
    expect_rejected(
        "--restart",
        &o,
        &["--restart out/sod_0000.res: no such file", "give a checkpoint"],
    );
    assert!(!c.out().exists());
    assert_eq!(snapshot(c.path()), before);
}

#[test]
fn unknown_cli_flag() {
    let c = Case::new(BASE);
    let before = snapshot(c.path());
    let p = c.problem().display().to_string();
    let o = c.run(&[&p, "--bogus", "-o", "out"]);
    expect_rejected("unknown CLI flag", &o, &["unexpected argument '--bogus'", "--help"]);
    assert!(!c.out().exists());
    assert_eq!(snapshot(c.path()), before);
    // No problem file at all.
    let o = c.run(&["-q"]);
    expect_rejected("no problem file given", &o, &["required arguments were not provided"]);
    assert_eq!(snapshot(c.path()), before);
}

#[test]
fn existing_output_folder_is_left_untouched() {
    let c = Case::new(BASE);
    let out = c.out();
    std::fs::create_dir(&out).unwrap();
    let old = out.join("sod_0000.h5");
    let content: Vec<u8> = (0..4096u32).map(|i| (i * 7 % 251) as u8).collect();
    std::fs::write(&old, &content).unwrap();
    let past = SystemTime::now() - Duration::from_secs(3600);
    std::fs::File::options()
        .write(true)
        .open(&old)
        .unwrap()
        .set_modified(past)
        .unwrap();
    let mtime = std::fs::metadata(&old).unwrap().modified().unwrap();
    let before = snapshot(c.path());
    let p = c.problem().display().to_string();
    // Through -o and through output.dir of the file (the run starts in the scratch folder).
    let runs: [(&str, Vec<&str>, &[&str]); 3] = [
        (
            "cfl = 1.5 into an existing folder",
            vec![p.as_str(), "-q", "-o", "out", "--set", "time.cfl=1.5"],
            &["time.cfl = 1.5"],
        ),
        (
            "unknown key into an existing folder",
            vec![p.as_str(), "-q", "--set", "domain.bocks=[2]"],
            &["'bocks'"],
        ),
        (
            "--restart into an existing folder",
            vec![p.as_str(), "-q", "--restart", "out/sod_0000.h5"],
            &["--restart out/sod_0000.h5: not a readable HDF5 file"],
        ),
    ];
    for (what, args, frags) in runs {
        let o = c.run(&args);
        expect_rejected(what, &o, frags);
        assert_eq!(
            std::fs::read(&old).unwrap(),
            content,
            "{what}: the earlier output changed"
        );
        assert_eq!(
            std::fs::metadata(&old).unwrap().modified().unwrap(),
            mtime,
            "{what}: the earlier output was touched"
        );
        assert_eq!(snapshot(c.path()), before, "{what}: files were written");
    }
}

#[test]
fn check_prints_the_setup_and_writes_nothing() {
    let c = Case::new(BASE);
    let before = snapshot(c.path());
    let p = problem("dust_fronts").display().to_string();
    let o = c.run(&[
        &p,
        "--check",
        "-o",
        "out",
        "--set",
        "domain.n=[64,32]",
        "--set",
        "domain.blocks=[4,2]",
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "--check failed\n{stdout}\n{stderr}");
    println!("{stdout}");
    for f in [
        "problem      dust_fronts",
        "domain       n = [64, 32], lo = [0.0, 0.0], hi = [1.0, 1.0]",
        "blocks       [4, 2] of [16, 16] cells (8 blocks",
        "rank 0     blocks 0..=1, 4..=5 (4)",
        "rank 1     blocks 2..=3, 6..=7 (4)",
        "fluid        dust (Dust",
        "output       dir = out",
        "check: the problem is valid (2 ranks)",
    ] {
        assert_eq!(
            stdout.matches(f).count(),
            1,
            "--check should print {f:?} once\n{stdout}"
        );
    }
    assert!(!stderr.contains("error"), "{stderr}");
    assert!(!c.out().exists(), "--check created the output folder");
    assert_eq!(snapshot(c.path()), before, "--check wrote files");

    // The decomposition chosen from the rank count is printed too.
    let o = c.run(&[&p, "--check", "-o", "out"]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{stdout}");
    assert!(stdout.contains("rank 0 ") && stdout.contains("rank 1 "), "{stdout}");
    assert!(!c.out().exists());
}

/// A particles-only scene with collisions (2-D, 64^2, periodic).
const STICKY: &str = r#"
[problem]
name = "dust_in_gas"

[domain]
n = [64, 64]
lo = [0.0, 0.0]
hi = [1.0, 1.0]
boundary = ["periodic", "periodic"]

[time]
t_end = 0.05

[particles.init]
kind = "random"
count = 100
velocity_spread = 1.0

[particles.sticking]
mode = "radius"
radius_cells = 1.0

[output]
dir = "out"
dt = 0.01
"#;

#[test]
fn sticky_scene_is_valid() {
    let c = Case::new(STICKY);
    let o = c.run_sets(&[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn sticking_radius_needs_wide_enough_blocks() {
    reject_file_sets(
        "radius of 4 cells on blocks of 8 cells",
        STICKY,
        &["domain.blocks=[8,8]", "particles.sticking.radius_cells=4.0"],
        &[
            "particles.sticking.radius = 0.0625",
            "at least 9 cells wide",
            "use fewer blocks",
        ],
    );
}

#[test]
fn sticking_radius_bad_values() {
    reject_file_sets(
        "negative sticking radius",
        STICKY,
        &["particles.sticking.radius_cells=-1.0"],
        &["particles.sticking.radius_cells = -1", "must be a finite number > 0"],
    );
    reject_file_sets(
        "radius and radius_cells",
        STICKY,
        &["particles.sticking.radius=0.01"],
        &["either radius", "or radius_cells", "not both"],
    );
    reject_file_sets(
        "radius of a quarter of the box",
        STICKY,
        &["particles.sticking.radius_cells=16.0", "domain.blocks=[1,1]"],
        &["particles.sticking.radius = 0.25", "quarter of the domain length"],
    );
    reject_file_sets(
        "unknown sticking mode",
        STICKY,
        &["particles.sticking.mode=\"glue\""],
        &["particles.sticking.mode", "glue"],
    );
}

/// A particles-only coagulation scene (2-D, 8^2 cells, 10 swarms per cell).
const COAG: &str = r#"
[problem]
name = "coagulation_box"
swarms_per_cell = 10
grain_mass = 1e-8
dust_density = 1.0

[domain]
n = [8, 8]
lo = [0.0, 0.0]
hi = [1.0, 1.0]
boundary = ["periodic", "periodic"]

[time]
t_end = 1.0

[particles]
drag = "none"

[particles.coagulation]
mode = "monte_carlo"
kernel = "constant"
k0 = 1e-8

[output]
dir = "out"
dt = 0.5
"#;

#[test]
fn coagulation_scene_is_valid_and_bad_values_are_refused() {
    let c = Case::new(COAG);
    let o = c.run_sets(&[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    reject_file_sets(
        "coagulation with hit-and-stick",
        COAG,
        &["particles.sticking.mode=\"cell\""],
        &[
            "particles.sticking.mode",
            "particles.coagulation.mode",
            "exclude each other",
        ],
    );
    reject_file_sets(
        "coagulation without a kernel",
        COAG,
        &["particles.coagulation={mode=\"monte_carlo\",k0=1.0}"],
        &[
            "particles.coagulation.kernel: missing",
            "\"constant\", \"sum\" or \"product\"",
        ],
    );
    reject_file_sets(
        "coagulation with k0 <= 0",
        COAG,
        &["particles.coagulation.k0=-2.0"],
        &["particles.coagulation.k0 = -2", "finite number > 0"],
    );
    reject_file_sets(
        "a kernel without the Monte Carlo mode",
        COAG,
        &["particles.coagulation.mode=\"none\""],
        &[
            "kernel, k0 belong to the Monte Carlo coagulation",
            "set particles.coagulation.mode = \"monte_carlo\"",
        ],
    );
    reject_file_sets(
        "an unknown kernel",
        COAG,
        &["particles.coagulation.kernel=\"ballistic\""],
        &["particles.coagulation.kernel", "ballistic"],
    );
    reject_file_sets(
        "no swarms",
        COAG,
        &["problem.swarms_per_cell=0"],
        &["problem.swarms_per_cell = 0", "between 1 and 100000"],
    );
    reject_file_sets(
        "a negative grain mass",
        COAG,
        &["problem.grain_mass=-1.0"],
        &["problem.grain_mass = -1", "finite number > 0"],
    );
}

/// The physical coagulation kernel's scene (`run/fragmentation_box`, 1D, 4 cells).
const FRAG: &str = include_str!("../run/fragmentation_box/problem.toml");

#[test]
fn physical_kernel_scene_is_valid_and_bad_values_are_refused() {
    let c = Case::new(FRAG);
    let p = c.problem().display().to_string();
    let o = c.run(&[&p, "--check"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // --check reports the units and the coagulation.
    let text = String::from_utf8_lossy(&o.stdout);
    for frag in [
        "units        length 1.495978707e13 cm, mass 3.347928975810749e30 g, time 5e6 s, mu = 2.34",
        "velocity 2.991957414e6 cm/s",
        "coagulation  Monte Carlo, kernel = physical",
        "v_frag = 3.342293561134223e-4, alpha = 0.001",
    ] {
        assert!(text.contains(frag), "--check does not print '{frag}':\n{text}");
    }
    let no_units = FRAG.replace("[units]", "").replace("length_cm", "# length_cm");
    let no_units = no_units
        .replace("mass_g =", "# mass_g =")
        .replace("time_s =", "# time_s =")
        .replace("mu = 2.34", "# mu");
    reject_file_sets(
        "the physical kernel without units",
        &no_units,
        &[],
        &["kernel = \"physical\" needs the code's units", "[units]"],
    );
    let no_omega = FRAG.replace("omega = 1.0", "");
    reject_file_sets(
        "turbulence without omega",
        &no_omega,
        &[],
        &["particles.coagulation.omega: missing", "alpha > 0"],
    );
    for (what, set, frags) in [
        (
            "the physical kernel without the Epstein drag",
            "particles.drag=\"none\"",
            &["needs particles.drag = \"epstein\""][..],
        ),
        (
            "k0 with the physical kernel",
            "particles.coagulation.k0=1.0",
            &["particles.coagulation.k0 is the coefficient of the test kernels"][..],
        ),
        (
            "two monomers",
            "particles.coagulation.monomer_mass=1e-40",
            &["give monomer_mass or monomer_size, not both"][..],
        ),
        (
            "a negative fragmentation speed",
            "particles.coagulation.v_frag=-1.0",
            &["particles.coagulation.v_frag = -1", "finite number > 0"][..],
        ),
        (
            "a grouping above 1",
            "particles.coagulation.dm_max=2.0",
            &["particles.coagulation.dm_max = 2", "(0, 1]"][..],
        ),
        (
            "an erosion ratio below 1",
            "particles.coagulation.erosion_mass_ratio=0.5",
            &["particles.coagulation.erosion_mass_ratio = 0.5", "> 1"][..],
        ),
        (
            "a negative alpha",
            "particles.coagulation.alpha=-0.1",
            &["particles.coagulation.alpha = -0.1", ">= 0"][..],
        ),
        (
            "a negative mass unit",
            "units.mass_g=-1.0",
            &["units.mass_g = -1", "finite number > 0"][..],
        ),
        ("an unknown unit", "units.energy_erg=1.0", &["energy_erg"][..]),
        (
            "one grain size for growing grains",
            "particles.grain_size=1e-17",
            &[
                "particles.grain_size: with the Monte Carlo coagulation",
                "material_density",
            ][..],
        ),
    ] {
        reject_file_sets(what, FRAG, &[set], frags);
    }
    reject_file_sets(
        "the physical kernel's keys with a test kernel",
        FRAG,
        &[
            "particles.coagulation.kernel=\"constant\"",
            "particles.coagulation.k0=1.0",
        ],
        &["v_frag, alpha, omega, monomer_size belong to kernel = \"physical\""],
    );
    reject_file_sets(
        "coagulation keys without the Monte Carlo mode",
        FRAG,
        &["particles.coagulation.mode=\"none\"", "particles.drag=\"none\""],
        &[
            "dm_max, material_density, v_frag",
            "set particles.coagulation.mode = \"monte_carlo\"",
        ],
    );
}

/// A valid MHD scene (Brio–Wu, 64 cells).
const MHD: &str = r#"
[problem]
name = "brio_wu"

[domain]
n = [64]
lo = [0.0]
hi = [1.0]
boundary = ["outflow"]

[time]
t_end = 0.01

[fluids.gas]
kind = "ionized"
gamma = 2.0

[mhd]

[output]
dir = "out"
dt = 0.01
"#;

#[test]
fn mhd_scene_is_valid() {
    let c = Case::new(MHD);
    let o = c.run_sets(&[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn mhd_tables_and_fluids_must_match() {
    reject_file(
        "ionized fluid without [mhd]",
        &MHD.replace("[mhd]\n", ""),
        &["[fluids.gas] is of kind \"ionized\"", "add an [mhd] table"],
    );
    reject_file(
        "[mhd] without an ionized fluid",
        &MHD.replace("kind = \"ionized\"", "kind = \"adiabatic\""),
        &["[mhd] needs a fluid of kind = \"ionized\""],
    );
    reject_file_sets("unknown key in [mhd]", MHD, &["mhd.resistivity=1.0"], &["resistivity"]);
    reject_file_sets(
        "reflecting faces with [mhd]",
        MHD,
        &["domain.boundary=[\"reflecting\"]"],
        &["reflecting faces are not available with [mhd]"],
    );
    reject_file_sets(
        "unsplit HLLD beyond its Courant limit",
        MHD,
        &[
            "domain.n=[16,16]",
            "domain.lo=[0,0]",
            "domain.hi=[1,1]",
            "domain.boundary=[\"periodic\",\"periodic\"]",
            "mhd.flux=\"hlld\"",
            "time.cfl=0.8",
        ],
        &["time.cfl = 0.8", "unsplit step", "time.cfl <= 0.5"],
    );
    reject_file_sets(
        "unknown [mhd] flux",
        MHD,
        &["mhd.flux=\"roe\""],
        &["mhd.flux", "rtvd, hlld"],
    );
    reject_file_sets(
        "ionized fluid without gamma",
        &MHD.replace("gamma = 2.0\n", ""),
        &[],
        &["fluids.gas.gamma is missing", "kind = \"ionized\""],
    );
}

/// The multidimensional MHD problems check their parameters and dimensions.
#[test]
fn mhd_problem_parameters_are_checked() {
    let text = |name: &str| std::fs::read_to_string(problem(name)).unwrap();
    let blast = text("mhd_blast");
    reject_file_sets(
        "negative beta",
        &blast,
        &["problem.beta=-1.0"],
        &["problem.beta = -1", "positive"],
    );
    reject_file_sets(
        "blast larger than the box",
        &blast,
        &["problem.radius=0.6"],
        &["problem.radius = 0.6", "half the smallest box side"],
    );
    reject_file_sets(
        "1D blast",
        &blast,
        &[
            "domain.n=[64]",
            "domain.lo=[0.0]",
            "domain.hi=[1.0]",
            "domain.boundary=[\"periodic\"]",
        ],
        &["'mhd_blast' is 2D or 3D"],
    );
    reject_file_sets("unknown blast key", &blast, &["problem.b0=3.0"], &["b0"]);
    let cpaw = text("cpaw");
    reject_file_sets(
        "3D cpaw",
        &cpaw,
        &[
            "domain.n=[8,8,8]",
            "domain.lo=[0.0,0.0,0.0]",
            "domain.hi=[1.0,1.0,1.0]",
            "domain.boundary=[\"periodic\",\"periodic\",\"periodic\"]",
        ],
        &["'cpaw' runs along x (1D) or the x-y diagonal (2D)"],
    );
    reject_file_sets(
        "zero cpaw amplitude",
        &cpaw,
        &["problem.b_perp=0.0"],
        &["problem.b_perp = 0", "(0, 10]"],
    );
    reject_file_sets(
        "3D linear wave",
        &text("mhd_linear_wave"),
        &[
            "domain.n=[8,8,8]",
            "domain.lo=[0.0,0.0,0.0]",
            "domain.hi=[1.0,1.0,1.0]",
            "domain.boundary=[\"periodic\",\"periodic\",\"periodic\"]",
        ],
        &["'mhd_linear_wave' runs along x (1D) or the x-y diagonal (2D)"],
    );
}
