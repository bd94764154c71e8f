//! Reading the `/particles` datasets of outputs, and comparing particle sets.

use std::path::{Path, PathBuf};
use std::time::Instant;

/// The particles of one output, sorted by id.
#[derive(Debug, Clone)]
pub struct Parts {
    /// `current_time` of the output.
    pub t: f64,
    /// Ids (ascending).
    pub id: Vec<u64>,
    /// Masses.
    pub mass: Vec<f64>,
    /// Positions per component.
    pub x: [Vec<f64>; 3],
    /// Velocities per component.
    pub v: [Vec<f64>; 3],
    /// Monomer counts.
    pub monomers: Vec<u64>,
    /// Radii of gyration.
    pub rg: Vec<f64>,
    /// Grain masses of the swarms.
    pub grain_mass: Vec<f64>,
    /// Grain radii (NaN where the scene gives no material density).
    pub grain_size: Vec<f64>,
}

impl Parts {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.id.len()
    }

    /// Index of particle `id`, if present.
    pub fn find(&self, id: u64) -> Option<usize> {
        self.id.binary_search(&id).ok()
    }
}

/// Reads `/particles/{id,mass,x,y,z,vx,vy,vz,monomers,gyration_radius,grain_mass}` of `file` (any order on disk) and
/// sorts them by id; asserts the ids are unique.
pub fn read_parts(file: &Path) -> Parts {
    let f = hdf5::File::open(file).unwrap_or_else(|e| panic!("open {}: {e}", file.display()));
    let t = f
        .group("simulation_parameters")
        .unwrap()
        .attr("current_time")
        .unwrap()
        .read_scalar::<f64>()
        .unwrap();
    let g = f
        .group("particles")
        .unwrap_or_else(|e| panic!("/particles in {}: {e}", file.display()));
    let fl = |n: &str| -> Vec<f64> { g.dataset(n).unwrap().read_raw::<f64>().unwrap() };
    let ul = |n: &str| -> Vec<u64> { g.dataset(n).unwrap().read_raw::<u64>().unwrap() };
    let id = ul("id");
    let (mass, monomers, rg) = (fl("mass"), ul("monomers"), fl("gyration_radius"));
    let grain_mass = fl("grain_mass");
    let grain_size = fl("grain_size");
    let x = ["x", "y", "z"].map(fl);
    let v = ["vx", "vy", "vz"].map(fl);
    let n = id.len();
    for (name, len) in [
        ("mass", mass.len()),
        ("monomers", monomers.len()),
        ("gyration_radius", rg.len()),
        ("grain_mass", grain_mass.len()),
        ("grain_size", grain_size.len()),
        ("x", x[0].len()),
        ("y", x[1].len()),
        ("z", x[2].len()),
        ("vx", v[0].len()),
        ("vy", v[1].len()),
        ("vz", v[2].len()),
    ] {
        assert_eq!(
            len,
            n,
            "{}: /particles/{name} has {len} entries, id has {n}",
            file.display()
        );
    }
    let mut perm: Vec<usize> = (0..n).collect();
    perm.sort_by_key(|&i| id[i]);
    let pf = |a: &Vec<f64>| -> Vec<f64> { perm.iter().map(|&i| a[i]).collect() };
    let pu = |a: &Vec<u64>| -> Vec<u64> { perm.iter().map(|&i| a[i]).collect() };
    let p = Parts {
        t,
        id: pu(&id),
        mass: pf(&mass),
        x: [pf(&x[0]), pf(&x[1]), pf(&x[2])],
        v: [pf(&v[0]), pf(&v[1]), pf(&v[2])],
        monomers: pu(&monomers),
        rg: pf(&rg),
        grain_mass: pf(&grain_mass),
        grain_size: pf(&grain_size),
    };
    if let Some(w) = p.id.windows(2).find(|w| w[0] == w[1]) {
        panic!("{}: particle id {} appears twice", file.display(), w[0]);
    }
    p
}

/// Asserts two particle sets are identical to the last bit (ids, masses, monomers,
/// positions, velocities), both sorted by id.
pub fn assert_parts_bitwise(a: &Parts, b: &Parts, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: particle counts differ");
    assert!(a.id == b.id, "{what}: id sets differ");
    assert!(a.monomers == b.monomers, "{what}: monomer counts differ");
    assert_eq!(a.t.to_bits(), b.t.to_bits(), "{what}: times differ: {} vs {}", a.t, b.t);
    let cols = [
        ("mass", &a.mass, &b.mass),
        ("x", &a.x[0], &b.x[0]),
        ("y", &a.x[1], &b.x[1]),
        ("z", &a.x[2], &b.x[2]),
        ("vx", &a.v[0], &b.v[0]),
        ("vy", &a.v[1], &b.v[1]),
        ("vz", &a.v[2], &b.v[2]),
        ("gyration_radius", &a.rg, &b.rg),
        ("grain_mass", &a.grain_mass, &b.grain_mass),
    ];
    for (name, p, q) in cols {
        if let Some(i) = p.iter().zip(q.iter()).position(|(s, t)| s.to_bits() != t.to_bits()) {
            panic!(
                "{what}: {name} of particle id {} differs: {:e} vs {:e}",
                a.id[i], p[i], q[i]
            );
        }
    }
}

/// Writes `text` as `<dir>/<name>` and returns its path (scene files made by the tests).
pub fn write_file(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// `x` brought into `[lo, lo + l)` by whole periods `l`.
pub fn wrap(x: f64, lo: f64, l: f64) -> f64 {
    lo + (x - lo).rem_euclid(l)
}

/// The smallest distance between `a` and `b` on a circle of length `l`.
pub fn periodic_dist(a: f64, b: f64, l: f64) -> f64 {
    let d = (a - b).rem_euclid(l);
    d.min(l - d)
}

/// Straight-line motion from `x0` with `v0` for a time `t` between reflecting walls at `lo`
/// and `hi`: the position and the velocity (the unfolded path folded back into the box).
pub fn mirrored(x0: f64, v0: f64, t: f64, lo: f64, hi: f64) -> (f64, f64) {
    let l = hi - lo;
    let y = (x0 - lo + v0 * t).rem_euclid(2.0 * l);
    if y <= l {
        (lo + y, v0)
    } else {
        (lo + 2.0 * l - y, -v0)
    }
}

/// Runs `file` with `sets` on every (ranks, domain.blocks) layout of `layouts` and asserts
/// that every output holds the same particles (sorted by id) and grid fields, to the last
/// bit. Without collisions (`merging = false`) the particle count must stay constant.
/// Returns the reference run's summary.
pub fn matrix(
    label: &str,
    file: &Path,
    base: &str,
    sets: &[&str],
    layouts: &[(usize, &str)],
    merging: bool,
) -> serde_json::Value {
    matrix_env(label, file, base, sets, layouts, merging, &[]).0
}

/// [`matrix`] with the environment variables `env` set for every run; returns the summaries
/// of the reference run and of the others.
pub fn matrix_env(
    label: &str,
    file: &Path,
    base: &str,
    sets: &[&str],
    layouts: &[(usize, &str)],
    merging: bool,
    env: &[(&str, &str)],
) -> (serde_json::Value, Vec<serde_json::Value>) {
    let t0 = Instant::now();
    let run = |(ranks, blocks): (usize, &str)| {
        let dir = super::tmp();
        let b = format!("domain.blocks={blocks}");
        let mut s = sets.to_vec();
        s.push(&b);
        super::run_ok_env(ranks, file, &s, dir.path(), env);
        let files = super::numbered_outputs(dir.path(), base);
        let sm = super::summary(dir.path());
        (dir, files, sm)
    };
    let (ref_dir, ref_files, ref_sum) = run(layouts[0]);
    assert!(ref_files.len() >= 3, "{label}: {} outputs", ref_files.len());
    let ref_parts: Vec<Parts> = ref_files.iter().map(|f| read_parts(f)).collect();
    let n0 = ref_parts[0].len();
    assert!(n0 > 0);
    if !merging {
        for p in &ref_parts {
            assert_eq!(p.len(), n0, "{label}: particle count changed");
        }
    }
    let mut sums = Vec::new();
    for &l in &layouts[1..] {
        let (_dir, files, sm) = run(l);
        assert_eq!(files.len(), ref_files.len(), "{label} {l:?}: number of outputs");
        assert_eq!(sm["steps"], ref_sum["steps"], "{label} {l:?}: steps");
        assert_eq!(sm["particles"], ref_sum["particles"], "{label} {l:?}: particles");
        for (k, (a, f)) in ref_parts.iter().zip(&files).enumerate() {
            let what = format!("{label}: {l:?} vs {:?}, output {k}", layouts[0]);
            assert_parts_bitwise(a, &read_parts(f), &what);
            super::assert_bitwise(&ref_files[k], f, &what);
        }
        sums.push(sm);
    }
    drop(ref_dir);
    let n1 = ref_parts.last().unwrap().len();
    eprintln!(
        "{label}: {n0} -> {n1} particles, {} steps, {} outputs, {} layouts identical, {:.1} s",
        ref_sum["steps"],
        ref_files.len(),
        layouts.len(),
        t0.elapsed().as_secs_f64()
    );
    (ref_sum, sums)
}

/// Sum with Neumaier's compensation (so that a check of conservation over 1e5 particles
/// measures the code, not the check's own summation).
pub fn fsum<'a>(xs: impl IntoIterator<Item = &'a f64>) -> f64 {
    let (mut s, mut c) = (0.0f64, 0.0f64);
    for &x in xs {
        let t = s + x;
        c += if s.abs() >= x.abs() { (s - t) + x } else { (x - t) + s };
        s = t;
    }
    s + c
}
