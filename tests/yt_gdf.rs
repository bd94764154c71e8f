//! The outputs as users read them: 2-rank runs in 1, 2 and 3 dimensions, then
//! `tests/yt_check.py` opens every output with `yt.load`, compares each field read through
//! yt with what h5py reads from the file, checks edges, dimensions and time against the
//! file's attributes, the analytic initial state where there is one, and the XDMF index.
//! `summary.json` must carry every key of SPEC.md.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::{problem, run_ok, summary, tmp};

/// The checker script beside this file.
fn script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests").join("yt_check.py")
}

/// Fails with a clear message when python3 cannot import yt, h5py and numpy.
fn require_yt() {
    let o = Command::new("python3").args(["-c", "import yt, h5py, numpy"]).output();
    match o {
        Ok(o) if o.status.success() => {}
        Ok(o) => panic!(
            "python3 cannot import yt, h5py and numpy, which this test needs: run ci/setup\n{}",
            String::from_utf8_lossy(&o.stderr)
        ),
        Err(e) => panic!("cannot start python3 ({e}), which this test needs with yt and h5py: run ci/setup"),
    }
}

/// The outputs `<base>_NNNN.h5` in `dir`, in order; no temporary file may be left.
fn outputs(dir: &Path, base: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "h5"))
        .collect();
    v.sort();
    let names: Vec<String> = v
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    let want: Vec<String> = (0..v.len()).map(|n| format!("{base}_{n:04}.h5")).collect();
    assert_eq!(names, want, "outputs in {}", dir.display());
    let leftovers: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left behind: {leftovers:?}");
    v
}

/// Runs the checker on `files` (with the XDMF index of `base`, and `--initial` if given).
fn yt_check(dir: &Path, base: &str, files: &[PathBuf], initial: Option<&str>) {
    require_yt();
    let mut c = Command::new("python3");
    c.arg(script()).arg("--xdmf").arg(dir.join(format!("{base}.xdmf")));
    if let Some(p) = initial {
        c.args(["--initial", p]);
    }
    c.args(files);
    let o = c.output().expect("cannot start python3");
    let out = String::from_utf8_lossy(&o.stdout);
    let err = String::from_utf8_lossy(&o.stderr);
    println!("{out}");
    assert!(
        o.status.success(),
        "tests/yt_check.py failed ({:?}) on {}:\n{out}\n{err}{}",
        o.status,
        dir.display(),
        if o.status.code() == Some(3) {
            "\nyt or h5py is missing: run ci/setup"
        } else {
            ""
        }
    );
    assert!(out.contains("yt_check: all checks passed"), "{out}\n{err}");
}

/// `summary.json` has every key SPEC.md lists, with sensible values.
fn check_summary(dir: &Path, problem: &str, blocks: u64, t_end: f64, ncells: f64, periodic: bool) {
    let s = summary(dir);
    for k in [
        "problem",
        "ranks",
        "blocks",
        "steps",
        "t",
        "wall_s",
        "cell_updates_per_s",
        "particle_updates_per_s",
        "mass_rel_change",
        "momentum_abs_change",
    ] {
        assert!(s.get(k).is_some(), "summary.json has no '{k}': {s}");
    }
    assert_eq!(s["problem"], problem, "{s}");
    assert_eq!(s["ranks"].as_u64(), Some(2), "{s}");
    assert_eq!(s["blocks"].as_u64(), Some(blocks), "{s}");
    let steps = s["steps"].as_u64().expect("steps is an integer");
    assert!(steps > 0, "{s}");
    assert_eq!(s["t"].as_f64(), Some(t_end), "{s}");
    let wall = s["wall_s"].as_f64().unwrap();
    assert!(wall > 0.0, "{s}");
    let rate = s["cell_updates_per_s"].as_f64().unwrap();
    let want = ncells * steps as f64 / wall;
    assert!(
        (rate - want).abs() <= 1e-9 * want,
        "cell_updates_per_s {rate} != cells x steps / wall_s = {want}"
    );
    assert_eq!(s["particle_updates_per_s"].as_f64(), Some(0.0), "{s}");
    let dm = s["mass_rel_change"].as_f64().unwrap();
    let dp = s["momentum_abs_change"].as_f64().unwrap();
    assert!(dm.is_finite() && dp.is_finite() && dp >= 0.0, "{s}");
    if periodic {
        assert!(dm.abs() < 1e-12 && dp < 1e-12, "a periodic run should conserve: {s}");
    }
}

#[test]
fn dust_fronts_2d_through_yt() {
    let d = tmp();
    let out = d.path().join("out");
    // A non-square grid cut into 4 x 2 blocks, 4 per rank: a transposed or misplaced
    // hyperslab shows as a wrong shape or as fronts in the wrong place.
    run_ok(
        2,
        &problem("dust_fronts"),
        &[
            "domain.n=[48,32]",
            "domain.blocks=[4,2]",
            "time.t_end=0.2",
            "output.dt=0.1",
        ],
        &out,
    );
    let files = outputs(&out, "dust_fronts");
    assert_eq!(files.len(), 3, "outputs at t = 0, 0.1, 0.2: {files:?}");
    yt_check(&out, "dust_fronts", &files, Some("dust_fronts"));
    check_summary(&out, "dust_fronts", 8, 0.2, 48.0 * 32.0, true);
}

#[test]
fn sod_1d_through_yt() {
    let d = tmp();
    let out = d.path().join("out");
    run_ok(2, &problem("sod"), &["domain.n=[100]", "time.t_end=0.1"], &out);
    let files = outputs(&out, "sod");
    assert_eq!(files.len(), 3, "outputs at t = 0, 0.05, 0.1: {files:?}");
    yt_check(&out, "sod", &files, Some("sod"));
    check_summary(&out, "sod", 2, 0.1, 100.0, false);
}

#[test]
fn sedov_3d_through_yt() {
    let d = tmp();
    let out = d.path().join("out");
    // Three different cell counts, so nx, ny and nz cannot be confused.
    run_ok(
        2,
        &problem("sedov"),
        &[
            "domain.n=[24,16,8]",
            "domain.lo=[-0.75,-0.5,-0.25]",
            "domain.hi=[0.75,0.5,0.25]",
            "domain.blocks=[2,2,1]",
            "problem.r_inj_cells=2.0",
            "time.t_end=0.01",
            "output.dt=0.005",
        ],
        &out,
    );
    let files = outputs(&out, "sedov");
    assert_eq!(files.len(), 3, "{files:?}");
    yt_check(&out, "sedov", &files, None);
    check_summary(&out, "sedov", 4, 0.01, 24.0 * 16.0 * 8.0, false);
}

#[test]
fn checker_catches_a_misplaced_field() {
    // The checker is not vacuous: an output whose density is mirrored in x fails it.
    let d = tmp();
    let out = d.path().join("out");
    run_ok(
        2,
        &problem("dust_fronts"),
        &["domain.n=[48,32]", "time.t_end=0.05", "output.every=1000"],
        &out,
    );
    let good = common::out_file(&out, "dust_fronts", 0);
    let bad = d.path().join("mirrored.h5");
    std::fs::copy(&good, &bad).unwrap();
    {
        let f = hdf5::File::open_rw(&bad).unwrap();
        let ds = f.dataset("data/grid_0000000000/dust_density").unwrap();
        let v: Vec<f64> = ds.read_raw().unwrap();
        let (nx, ny) = (48, 32);
        let mut m = vec![0.0; v.len()];
        for j in 0..ny {
            for i in 0..nx {
                m[j * nx + i] = v[j * nx + (nx - 1 - i)];
            }
        }
        ds.write_raw(&m).unwrap();
    }
    require_yt();
    let o = Command::new("python3")
        .arg(script())
        .args(["--initial", "dust_fronts"])
        .arg(&bad)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "the mirrored file passed the checker\n{err}");
    assert!(err.contains("dust_density is not 1 inside the fronts"), "{err}");
}

/// The example of docs/output.md that loads the particles into yt.
fn yt_particles_example() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/examples/yt_particles.py")
}

/// Runs the example on `file`; returns what it prints.
fn run_yt_particles(file: &Path) -> String {
    require_yt();
    let o = Command::new("python3")
        .arg(yt_particles_example())
        .arg(file)
        .output()
        .expect("cannot start python3");
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "docs/examples/yt_particles.py failed ({:?}) on {}:\n{out}\n{}",
        o.status,
        file.display(),
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

#[test]
fn particles_into_yt_with_the_example() {
    // yt's GDF reader has no particles; the example hands /particles to yt.load_particles.
    let d = tmp();
    let out = d.path().join("out");
    run_ok(
        2,
        &problem("dust_in_gas"),
        &[
            "domain.n=[32,32]",
            "particles.init.count=200",
            "time.t_end=0.2",
            "output.dt=0.1",
        ],
        &out,
    );
    let files = outputs(&out, "dust_in_gas");
    assert_eq!(files.len(), 3, "{files:?}");
    // The fields through yt, and the mesh part of the index (a spatial collection of mesh
    // and particles per output).
    yt_check(&out, "dust_in_gas", &files, None);
    for f in [&files[0], &files[2]] {
        let h = hdf5::File::open(f).unwrap();
        let mass: Vec<f64> = h.dataset("particles/mass").unwrap().read_raw().unwrap();
        let total: f64 = mass.iter().sum();
        let printed = run_yt_particles(f);
        let value = |key: &str| -> f64 {
            let line = printed.lines().find_map(|l| l.strip_prefix(key));
            line.unwrap_or_else(|| panic!("no '{key}' in\n{printed}"))
                .trim()
                .parse()
                .unwrap()
        };
        assert_eq!(value("particles:") as usize, mass.len(), "{printed}");
        let m = value("total mass:");
        assert!(
            (m - total).abs() <= 1e-12 * total,
            "yt's total mass {m}, h5py's {total}"
        );
    }
    // The particles stuck together, so the count changed and the mass did not.
    let n0 = hdf5::File::open(&files[0])
        .unwrap()
        .dataset("particles/x")
        .unwrap()
        .size();
    let n2 = hdf5::File::open(&files[2])
        .unwrap()
        .dataset("particles/x")
        .unwrap()
        .size();
    assert!(n0 == 200 && n2 < n0, "{n0} -> {n2}");
}
