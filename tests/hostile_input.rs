//! Hostile numbers and names in the problem file, on 2 ranks: NaN, inf, 1e308, negative and
//! huge values in every table, a resolution or particle count that would not fit in memory,
//! and names that would write outside the output folder. Each is refused with exit code 2
//! and one message naming the key, and no file or folder is written.

mod common;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Output;

use common::{mpirun, problem, tmp};

/// A valid 1-D scene (Sod, 64 cells).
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

/// A 2-D scene with particles, drag and collisions.
const PARTICLES: &str = r#"
[problem]
name = "dust_in_gas"

[domain]
n = [32, 32]
lo = [0.0, 0.0]
hi = [1.0, 1.0]
boundary = ["periodic", "periodic"]

[time]
t_end = 0.01

[fluids.gas]
kind = "adiabatic"
gamma = 1.4

[particles]
drag = "constant"
stopping_time = 0.1

[particles.init]
kind = "random"
count = 100
velocity_spread = 1.0

[particles.sticking]
mode = "radius"
radius_cells = 1.0

[output]
dir = "out"
"#;

/// Every path under `dir`.
fn listing(dir: &Path) -> BTreeSet<PathBuf> {
    let mut s = BTreeSet::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p.clone());
            }
            s.insert(p);
        }
    }
    s
}

/// Runs `text` with the `--set` overrides on 2 ranks in a scratch folder (`-q`, output
/// folder `out` there unless the overrides say otherwise); returns the process output, the
/// scratch folder and whether the run wrote anything in it.
fn run(text: &str, sets: &[&str], with_o: bool) -> (Output, tempfile::TempDir, bool) {
    let dir = tmp();
    let file = dir.path().join("problem.toml");
    std::fs::write(&file, text).unwrap();
    let before = listing(dir.path());
    let mut c = mpirun(2);
    c.current_dir(dir.path()).arg(&file).arg("-q");
    if with_o {
        c.arg("-o").arg(dir.path().join("out"));
    }
    for s in sets {
        c.arg("--set").arg(s);
    }
    let o = c.output().expect("cannot start mpirun");
    let wrote = listing(dir.path()) != before;
    (o, dir, wrote)
}

/// Checks a refusal: exit code 2, one `error:` message on stderr naming every fragment, no
/// panic, nothing written (no output folder either).
fn refused(text: &str, sets: &[&str], fragments: &[&str]) -> String {
    let (o, dir, wrote) = run(text, sets, true);
    let stderr = String::from_utf8_lossy(&o.stderr);
    let ctx = format!(
        "{sets:?}\n--- stdout:\n{}\n--- stderr:\n{stderr}",
        String::from_utf8_lossy(&o.stdout)
    );
    assert_eq!(o.status.code(), Some(2), "{ctx}");
    assert_eq!(stderr.matches("error:").count(), 1, "one message: {ctx}");
    assert!(!stderr.contains("panicked"), "{ctx}");
    for f in fragments {
        assert!(stderr.contains(f), "the message should contain {f:?}: {ctx}");
    }
    assert!(!dir.path().join("out").exists(), "the output folder was created: {ctx}");
    assert!(!wrote, "files were written: {ctx}");
    let msg = stderr[stderr.find("error:").unwrap()..]
        .lines()
        .next()
        .unwrap()
        .to_string();
    println!("{sets:?}\n  {msg}");
    msg
}

#[test]
fn scenes_are_valid() {
    for text in [BASE, PARTICLES] {
        let (o, dir, _) = run(text, &[], true);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(dir.path().join("out").join("summary.json").exists());
    }
}

#[test]
fn non_finite_and_huge_numbers_in_every_table() {
    for (set, key) in [
        // [domain]
        ("domain.lo=[nan]", "domain.lo[0] = NaN"),
        ("domain.hi=[inf]", "domain.hi[0] = inf"),
        ("domain.hi=[1e308]", "domain.hi[0] = 1e308"),
        ("domain.lo=[-1e308]", "domain.lo[0] = -1e308"),
        // [time]
        ("time.t_end=inf", "time.t_end = inf"),
        ("time.t_end=1e308", "time.t_end = 1e308"),
        ("time.t_end=5e-324", "time.t_end = 5e-324"),
        ("time.cfl=nan", "time.cfl = NaN"),
        // [output]
        ("output.dt=-inf", "output.dt = -inf"),
        ("output.dt=1e308", "output.dt = 1e308"),
        ("output.checkpoint_dt=nan", "output.checkpoint_dt = NaN"),
        // [fluids.gas]
        ("fluids.gas.gamma=inf", "fluids.gas.gamma = inf"),
        ("fluids.gas.gamma=1e308", "fluids.gas.gamma = 1e308"),
        ("fluids.gas.density_floor=nan", "fluids.gas.density_floor = NaN"),
        ("fluids.gas.pressure_floor=1e308", "fluids.gas.pressure_floor = 1e308"),
        ("fluids.gas.freezing_smooth=-inf", "fluids.gas.freezing_smooth = -inf"),
        // The problem's own keys (checked whether or not the problem checks them).
        ("problem.rho_l=nan", "problem.rho_l = NaN"),
        ("problem.v_l=inf", "problem.v_l = inf"),
        ("problem.x0=1e308", "problem.x0 = 1e308"),
        ("problem.p_r=-1e300", "problem.p_r = -1e300"),
    ] {
        refused(BASE, &[set], &[key]);
    }
    for (set, key) in [
        ("particles.stopping_time=inf", "particles.stopping_time = inf"),
        ("particles.max_cell_fraction=nan", "particles.max_cell_fraction = NaN"),
        (
            "particles.acceleration=[0.0,1e308]",
            "particles.acceleration[1] = 1e308",
        ),
        (
            "particles.init.velocity_spread=nan",
            "particles.init.velocity_spread = NaN",
        ),
        (
            "particles.init.region_lo=[0.0,-inf]",
            "particles.init.region_lo[1] = -inf",
        ),
        (
            "particles.init.velocity=[1e308,0.0]",
            "particles.init.velocity[0] = 1e308",
        ),
        ("particles.init.mass=1e-320", "particles.init.mass = 1e-320"),
        (
            "particles.sticking.radius_cells=inf",
            "particles.sticking.radius_cells = inf",
        ),
        ("problem.v_gas=nan", "problem.v_gas = NaN"),
        ("problem.b_gas=[0.0,0.0,inf]", "problem.b_gas[2] = inf"),
    ] {
        refused(PARTICLES, &[set], &[key]);
    }
    let blast = std::fs::read_to_string(problem("mhd_blast")).unwrap();
    refused(&blast, &["problem.angle=inf"], &["problem.angle = inf"]);
    refused(&blast, &["problem.beta=1e308"], &["problem.beta = 1e308"]);
}

#[test]
fn negative_zero_and_huge_counts() {
    for (set, key) in [
        ("domain.n=[-64]", "domain.n[0] = -64"),
        ("domain.n=[0]", "domain.n[0] = 0"),
        ("domain.n=[2000000]", "domain.n[0] = 2000000"),
        ("domain.blocks=[-2]", "domain.blocks[0] = -2"),
        ("domain.blocks=[0]", "domain.blocks[0] = 0"),
        ("time.max_steps=-1", "time.max_steps = -1"),
        ("time.max_steps=0", "time.max_steps = 0"),
        ("output.every=-1", "output.every = -1"),
        ("output.every=0", "output.every = 0"),
        ("time.cfl=-1.0", "time.cfl = -1"),
        ("fluids.gas.gamma=-1.4", "fluids.gas.gamma = -1.4"),
        ("problem.rho_r=-1.0", "problem.rho_r = -1"),
    ] {
        refused(BASE, &[set], &[key]);
    }
    for (set, key) in [
        ("particles.init.count=-5", "particles.init.count = -5"),
        ("particles.init.count=300000000", "particles.init.count = 300000000"),
        ("particles.init.seed=-1", "particles.init.seed = -1"),
        ("particles.init.mass=-1.0", "particles.init.mass = -1"),
        ("particles.sticking.radius=-0.1", "particles.sticking.radius = -0.1"),
    ] {
        refused(PARTICLES, &[set], &[key]);
    }
}

/// The machine's memory as the message prints it.
fn mem_total() -> String {
    let text = std::fs::read_to_string("/proc/meminfo").unwrap();
    let kb: f64 = text
        .lines()
        .find(|l| l.starts_with("MemTotal:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .unwrap()
        .parse()
        .unwrap();
    piernik_mpi::scene::memory::bytes(kb * 1024.0)
}

#[test]
fn memory_is_checked_before_anything_is_allocated() {
    let have = format!("which has {} (MemTotal of /proc/meminfo)", mem_total());
    // 2700^3 cells of 5 variables: about 0.8 TB.
    let cube = [
        "domain.n=[2700,2700,2700]",
        "domain.lo=[0.0,0.0,0.0]",
        "domain.hi=[1.0,1.0,1.0]",
        r#"domain.boundary=["periodic","periodic","periodic"]"#,
    ];
    let msg = refused(
        BASE,
        &cube,
        &[
            "domain.n = [2700, 2700, 2700] (1.968e10 cells, 5 variables per cell)",
            "per rank (fields with ghost cells ",
            "in total on 2 ranks, all on this machine",
            &have,
            "reduce the resolution (domain.n)",
        ],
    );
    assert!(msg.contains("GiB per rank") || msg.contains("TiB per rank"), "{msg}");
    // Given blocks: the ghost cells of each block count (blocks of 4 cells: 27 times the
    // interior in 3D).
    let mut small_blocks = cube.to_vec();
    small_blocks[0] = "domain.n=[1024,1024,1024]";
    small_blocks.push("domain.blocks=[256,256,256]");
    let msg = refused(BASE, &small_blocks, &["domain.n = [1024, 1024, 1024]", "per rank"]);
    // 2^23 blocks of 12^3 cells with their ghosts on each rank, 5 variables: 540 GiB (27
    // times the 20 GiB of the interior cells).
    assert!(msg.contains("fields with ghost cells 540.0 GiB"), "{msg}");
    // Particles: a lattice of 64 x 64 per cell on 2048^2 cells (1.7e10 particles).
    refused(
        PARTICLES,
        &[
            "domain.n=[2048,2048]",
            r#"particles.init={kind="lattice",per_cell=[64,64]}"#,
        ],
        &[
            "particles.init.per_cell = [64, 64] on domain.n = [2048, 2048] (1.718e10 particles)",
            &have,
            "use fewer particles (particles.init.per_cell)",
        ],
    );
    // A device is not a particle file (it would be read forever).
    refused(
        PARTICLES,
        &[r#"particles.init={kind="file",file="/dev/zero"}"#],
        &["particles.init.file = '/dev/zero': not a regular file"],
    );
}

#[test]
fn names_cannot_write_outside_the_output_folder() {
    for (set, frag) in [
        (r#"output.name="../escaped""#, "output.name = '../escaped'"),
        (r#"output.name="sub/dir""#, "output.name = 'sub/dir'"),
        (r#"output.name="back\\slash""#, r"output.name = 'back\slash'"),
        (r#"output.name="a..b""#, "output.name = 'a..b'"),
        (r#"output.name="..""#, "output.name = '..'"),
        (r#"output.name=".hidden""#, "output.name = '.hidden'"),
        (r#"output.name="nul\u0000byte""#, r"output.name = 'nul\0byte'"),
        (r#"output.name="new\nline""#, r"output.name = 'new\nline'"),
        (r#"output.name="tab\tname""#, r"output.name = 'tab\tname'"),
        (r#"output.name="a:b""#, "output.name = 'a:b'"),
        (r#"output.name="""#, "output.name = ''"),
        (r#"problem.name="../sod""#, "problem.name = '../sod'"),
        (r#"output.dir="out\u0000x""#, r"output.dir = 'out\0x'"),
    ] {
        let (o, dir, wrote) = run(BASE, &[set], false);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{set}: {stderr}");
        assert!(
            stderr.contains(frag),
            "{set}: the message should contain {frag:?}: {stderr}"
        );
        assert_eq!(stderr.matches("error:").count(), 1, "{set}: {stderr}");
        assert!(!wrote, "{set}: files were written");
        assert!(!dir.path().join("out").exists(), "{set}");
        // Nothing beside the scratch folder either.
        assert!(!dir.path().parent().unwrap().join("escaped_0000.h5").exists(), "{set}");
        println!("{set}\n  {}", stderr.lines().next().unwrap_or(""));
    }
    refused(
        BASE,
        &[&format!("output.name=\"{}\"", "x".repeat(201))],
        &["longer than 200 bytes"],
    );
}

#[test]
fn output_dir_is_taken_literally() {
    // `~` and `$HOME` are folder names like any other, inside the folder the run starts in.
    let (o, dir, _) = run(BASE, &[r#"output.dir="~/$HOME""#], false);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = dir.path().join("~").join("$HOME");
    assert!(out.join("sod_0000.h5").exists(), "no outputs in {}", out.display());
    assert!(out.join("summary.json").exists());
}
