//! The XDMF index as ParaView reads it: 2-rank runs with and without particles, then
//! `tests/xdmf_check.py` opens the index with VTK's `vtkXdmfReader` (ParaView's XDMF
//! reader) and compares, at every time step, the mesh's cell data with the fields h5py
//! reads and the particle points and point data with `/particles`.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use common::{numbered_outputs, problem, run_ok, tmp};

/// The checker script beside this file.
fn script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests")
        .join("xdmf_check.py")
}

/// Fails with a clear message when python3 cannot import VTK's XDMF reader, h5py and numpy.
fn require_vtk() {
    let o = Command::new("python3")
        .args(["-c", "import vtkmodules.vtkIOXdmf2, h5py, numpy"])
        .output();
    match o {
        Ok(o) if o.status.success() => {}
        Ok(o) => panic!(
            "python3 cannot import vtk (vtkmodules.vtkIOXdmf2), h5py and numpy, which this test needs: run ci/setup\n{}",
            String::from_utf8_lossy(&o.stderr)
        ),
        Err(e) => panic!("cannot start python3 ({e}), which this test needs with vtk and h5py: run ci/setup"),
    }
}

/// Runs the checker on `index` and the outputs `files`.
fn run_check(index: &Path, files: &[PathBuf]) -> Output {
    require_vtk();
    let o = Command::new("python3")
        .arg(script())
        .arg(index)
        .args(files)
        .output()
        .expect("cannot start python3");
    assert_ne!(
        o.status.code(),
        Some(3),
        "vtk, h5py or numpy is missing: run ci/setup\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// The checker passes on the index `<base>.xdmf` of `dir` and its outputs; returns its report.
fn xdmf_check(dir: &Path, base: &str) -> String {
    let files = numbered_outputs(dir, base);
    assert!(files.len() >= 2, "outputs in {}: {files:?}", dir.display());
    let o = run_check(&dir.join(format!("{base}.xdmf")), &files);
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    let err = String::from_utf8_lossy(&o.stderr);
    println!("{out}");
    assert!(
        o.status.success(),
        "tests/xdmf_check.py failed ({:?}) on {}:\n{out}\n{err}",
        o.status,
        dir.display()
    );
    assert!(out.contains("xdmf_check: all checks passed"), "{out}\n{err}");
    assert_eq!(out.matches(" checked\n").count(), files.len(), "{out}");
    out
}

/// The particle count of an output.
fn particle_count(file: &Path) -> usize {
    let f = hdf5::File::open(file).unwrap();
    f.dataset("particles/x").unwrap().size()
}

/// A 2-D particle scene (gas, drag, hit-and-stick) on 2 ranks: small and short.
const DUST_IN_GAS: [&str; 5] = [
    "domain.n=[32,32]",
    "particles.init.count=200",
    "time.t_end=0.2",
    "output.dt=0.1",
    "domain.blocks=[2,2]",
];

#[test]
fn particles_2d_through_vtk_xdmf_reader() {
    let d = tmp();
    let out = d.path().join("out");
    run_ok(2, &problem("dust_in_gas"), &DUST_IN_GAS, &out);
    let report = xdmf_check(&out, "dust_in_gas");
    assert!(report.contains("t = 0.0, 5 fields, 200 particles checked"), "{report}");
    let last = numbered_outputs(&out, "dust_in_gas").pop().unwrap();
    let n = particle_count(&last);
    assert!(n > 0 && n < 200, "the particles should have stuck together: {n}");
    assert!(
        report.contains(&format!("t = 0.2, 5 fields, {n} particles checked")),
        "{report}"
    );
}

#[test]
fn particles_1d_through_vtk_xdmf_reader() {
    // No gas: a mesh without fields, and particles whose y and z are the middle of the
    // unused dimensions.
    let d = tmp();
    let out = d.path().join("out");
    run_ok(
        2,
        &problem("dust_sine_particles"),
        &["time.t_end=0.1", "output.dt=0.05"],
        &out,
    );
    let report = xdmf_check(&out, "dust_sine");
    assert!(report.contains("t = 0.0, 0 fields, 512 particles checked"), "{report}");
}

#[test]
fn fields_only_through_vtk_xdmf_reader() {
    // A non-square 2-D grid in 4 x 2 blocks (nx and ny cannot be confused) and a 1-D one;
    // without particles the index is as it always was, a uniform grid per output.
    for (name, base, sets) in [
        (
            "dust_fronts",
            "dust_fronts",
            &[
                "domain.n=[48,32]",
                "domain.blocks=[4,2]",
                "time.t_end=0.1",
                "output.dt=0.05",
            ][..],
        ),
        ("sod", "sod", &["domain.n=[100]", "time.t_end=0.1"][..]),
    ] {
        let d = tmp();
        let out = d.path().join("out");
        run_ok(2, &problem(name), sets, &out);
        let index = std::fs::read_to_string(out.join(format!("{base}.xdmf"))).unwrap();
        assert!(!index.contains("Collection\" CollectionType=\"Spatial"), "{index}");
        let report = xdmf_check(&out, base);
        assert!(!report.contains("particles"), "{report}");
    }
}

#[test]
fn outputs_without_particles_left_through_vtk_xdmf_reader() {
    // Particles near an outflow face, moving out: the first output has them, the later
    // ones have none (their index entries hold the mesh only).
    let d = tmp();
    let out = d.path().join("out");
    run_ok(
        2,
        &problem("dust_in_gas"),
        &[
            "domain.n=[16,16]",
            "domain.boundary=[\"periodic\",\"outflow\"]",
            "particles.init.count=50",
            "particles.init.region_lo=[0.0,0.9]",
            "particles.init.velocity=[0.0,4.0]",
            "particles.init.velocity_spread=0.0",
            "time.t_end=0.1",
            "output.dt=0.05",
        ],
        &out,
    );
    let files = numbered_outputs(&out, "dust_in_gas");
    assert_eq!(files.iter().map(|f| particle_count(f)).collect::<Vec<_>>(), [50, 0, 0]);
    let report = xdmf_check(&out, "dust_in_gas");
    assert!(report.contains("t = 0.0, 5 fields, 50 particles checked"), "{report}");
    assert_eq!(report.matches(", 0 particles checked").count(), 2, "{report}");
}

#[test]
fn a_continued_run_keeps_the_particles_of_the_earlier_outputs() {
    // The index of a run continued from a checkpoint lists the particles of the outputs
    // written before it (their counts come from the checkpoint).
    let d = tmp();
    let out = d.path().join("out");
    let mut sets: Vec<&str> = DUST_IN_GAS
        .iter()
        .copied()
        .filter(|s| !s.starts_with("output."))
        .collect();
    sets.extend(["output.dt=0.05", "output.checkpoint_dt=0.1"]);
    run_ok(2, &problem("dust_in_gas"), &sets, &out);
    let ck = out.join("dust_in_gas_0000.res");
    assert!(ck.is_file());
    let mut c = common::mpirun(2);
    c.arg(problem("dust_in_gas")).arg("-q").arg("-o").arg(&out);
    for s in &sets {
        c.arg("--set").arg(s);
    }
    let o = c.arg("--restart").arg(&ck).output().unwrap();
    assert!(
        o.status.success(),
        "restart failed\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(numbered_outputs(&out, "dust_in_gas").len(), 5);
    let report = xdmf_check(&out, "dust_in_gas");
    assert_eq!(report.matches(" particles checked").count(), 5, "{report}");
    assert!(!report.contains(", 0 particles"), "{report}");
}

#[test]
fn xdmf_checker_catches_a_wrong_dataset() {
    // The checker is not vacuous: an index whose mesh or particles point at another
    // dataset of the same file fails it.
    let d = tmp();
    let out = d.path().join("out");
    run_ok(2, &problem("dust_in_gas"), &DUST_IN_GAS, &out);
    let files = numbered_outputs(&out, "dust_in_gas");
    let good = std::fs::read_to_string(out.join("dust_in_gas.xdmf")).unwrap();
    for (from, to, complaint) in [
        (
            "/data/grid_0000000000/gas_velocity_y<",
            "/data/grid_0000000000/gas_velocity_x<",
            "cell data gas_velocity_y differs from h5py",
        ),
        ("/particles/y<", "/particles/x<", "particle 0 is at"),
        (
            "/particles/mass<",
            "/particles/gyration_radius<",
            "particle data mass differs from h5py",
        ),
        (
            "/particles/id<",
            "/particles/monomers<",
            "particle data id differs from h5py",
        ),
    ] {
        assert!(good.contains(from), "{from} not in the index");
        let bad = out.join("bad.xdmf");
        std::fs::write(&bad, good.replace(from, to)).unwrap();
        let o = run_check(&bad, &files);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{from} -> {to} passed the checker\n{err}");
        assert!(err.contains(complaint), "{from} -> {to}: {err}");
    }
}
