//! Reading the `/particles` datasets of outputs, and comparing particle sets.

use std::path::{Path, PathBuf};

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

/// Reads `/particles/{id,mass,x,y,z,vx,vy,vz,monomers}` of `file` (any order on disk) and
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
    let (mass, monomers) = (fl("mass"), ul("monomers"));
    let x = ["x", "y", "z"].map(fl);
    let v = ["vx", "vy", "vz"].map(fl);
    let n = id.len();
    for (name, len) in [
        ("mass", mass.len()),
        ("monomers", monomers.len()),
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
