//! Initial particle sets read from files: CSV and the /particles group of an HDF5 output.

mod common;
use common::*;
use std::path::Path;

fn read(file: &Path, name: &str) -> Vec<f64> {
    let f = hdf5::File::open(file).unwrap();
    f.dataset(&format!("particles/{name}"))
        .unwrap()
        .read_raw::<f64>()
        .unwrap()
}

fn ids(file: &Path) -> Vec<u64> {
    let f = hdf5::File::open(file).unwrap();
    f.dataset("particles/id").unwrap().read_raw::<u64>().unwrap()
}

/// A particles-only periodic 2-D scene with particles from `file` (no gas, no drag).
fn scene(dir: &Path, file: &str) -> std::path::PathBuf {
    let p = dir.join("problem.toml");
    std::fs::write(
        &p,
        format!(
            r#"
[problem]
name = "dust_in_gas"
[domain]
n = [16, 16]
lo = [0.0, 0.0]
hi = [1.0, 1.0]
boundary = ["periodic", "periodic"]
[time]
t_end = 0.1
[fluids.gas]
kind = "isothermal"
sound_speed = 1.0
[particles]
[particles.init]
kind = "file"
file = "{file}"
[output]
dt = 0.05
"#
        ),
    )
    .unwrap();
    p
}

#[test]
fn csv_and_hdf5_initial_sets() {
    let dir = tmp();
    std::fs::write(
        dir.path().join("p.csv"),
        "# three grains\nx,y,vx,vy,mass\n0.1,0.2,1.0,0.0,0.5\n0.9,0.95,0.0,-1.0,0.25\n0.5,0.5,0.5,0.5,1.0\n",
    )
    .unwrap();
    let out = dir.path().join("out");
    run_ok(2, &scene(dir.path(), "p.csv"), &[], &out);
    let f0 = out_file(&out, "dust_in_gas", 0);
    let mut rec: Vec<(u64, f64, f64, f64)> = ids(&f0)
        .into_iter()
        .zip(read(&f0, "x"))
        .zip(read(&f0, "y"))
        .zip(read(&f0, "mass"))
        .map(|(((i, x), y), m)| (i, x, y, m))
        .collect();
    rec.sort_by_key(|r| r.0);
    assert_eq!(rec, vec![(0, 0.1, 0.2, 0.5), (1, 0.9, 0.95, 0.25), (2, 0.5, 0.5, 1.0)]);
    // Free motion without drag: after t = 0.1 particle 0 moved by (0.1, 0) exactly up to
    // round-off, particle 1 by (0, -0.1).
    let f2 = out_file(&out, "dust_in_gas", 2);
    let mut last: Vec<(u64, f64, f64)> = ids(&f2)
        .into_iter()
        .zip(read(&f2, "x"))
        .zip(read(&f2, "y"))
        .map(|((i, x), y)| (i, x, y))
        .collect();
    last.sort_by_key(|r| r.0);
    assert!(
        (last[0].1 - 0.2).abs() < 1e-14 && (last[0].2 - 0.2).abs() < 1e-14,
        "{:?}",
        last[0]
    );
    assert!(
        (last[1].1 - 0.9).abs() < 1e-14 && (last[1].2 - 0.85).abs() < 1e-14,
        "{:?}",
        last[1]
    );

    // An output as the initial set of another run: the same particles.
    std::fs::copy(&f2, dir.path().join("seed.h5")).unwrap();
    let out2 = dir.path().join("out2");
    run_ok(1, &scene(dir.path(), "seed.h5"), &[], &out2);
    let g0 = out_file(&out2, "dust_in_gas", 0);
    let mut a: Vec<(f64, f64)> = read(&f2, "x").into_iter().zip(read(&f2, "y")).collect();
    let mut b: Vec<(f64, f64)> = read(&g0, "x").into_iter().zip(read(&g0, "y")).collect();
    a.sort_by(|p, q| p.partial_cmp(q).unwrap());
    b.sort_by(|p, q| p.partial_cmp(q).unwrap());
    assert_eq!(a, b);
}

#[test]
fn bad_particle_files_are_refused() {
    let dir = tmp();
    std::fs::write(dir.path().join("nomass.csv"), "x,y\n0.1,0.2\n").unwrap();
    std::fs::write(dir.path().join("outside.csv"), "x,y,mass\n1.5,0.2,1.0\n").unwrap();
    for (file, frag) in [
        ("nomass.csv", "'mass' column"),
        ("outside.csv", "outside the domain"),
        ("missing.csv", "cannot read"),
    ] {
        let out = dir.path().join(format!("out-{file}"));
        let o = run_raw(2, &scene(dir.path(), file), &[], &out);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{file}: {err}");
        assert!(
            err.contains(frag) && err.contains("particles.init.file"),
            "{file}: {err}"
        );
        assert!(!out.exists(), "{file}: output folder created");
    }
}
