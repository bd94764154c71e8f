//! Fuzz target of the problem-file parser and validator: the path `piernik-mpi --check`
//! takes (parse, `Config::from_tree`, the memory check, `Setup::new`), without MPI.
//!
//! Two kinds of input:
//! - valid UTF-8: the text of a problem file, as given;
//! - a first byte 0xFF (never valid UTF-8): a mutation program applied to one of the shipped
//!   problems (`run/*/problem.toml`): replace, insert or delete keys with hostile values
//!   (NaN, inf, 1e308, -1, 0, huge counts, empty arrays, wrong types, path-like strings) and
//!   with valid ones of the schema, so that the fuzzer reaches the checks behind the first.
//!
//! Whatever the input: no panic, and every rejection is bad input (exit code 2) with a
//! message.

#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use piernik_mpi::scene;
use piernik_mpi::error::RunError;

/// The memory the checks are told the machine has, so that nothing the fuzzer asks for can
/// make the set-up allocate more than this process may use.
const MEMORY: f64 = 256.0 * 1024.0 * 1024.0;

/// Relative file names (particles.init.file) resolve in a folder that does not exist.
const BASE_DIR: &str = "/nonexistent/piernik-fuzz";

const SEEDS: &[&str] = &[
    include_str!("../../run/brio_wu/problem.toml"),
    include_str!("../../run/cpaw/problem.toml"),
    include_str!("../../run/dust_fronts/problem.toml"),
    include_str!("../../run/dust_fronts_particles/problem.toml"),
    include_str!("../../run/dust_in_gas/problem.toml"),
    include_str!("../../run/dust_sine/problem.toml"),
    include_str!("../../run/dust_sine_particles/problem.toml"),
    include_str!("../../run/dustybox/problem.toml"),
    include_str!("../../run/field_loop/problem.toml"),
    include_str!("../../run/mhd_blast/problem.toml"),
    include_str!("../../run/mhd_linear_wave/problem.toml"),
    include_str!("../../run/orszag_tang/problem.toml"),
    include_str!("../../run/rj2a/problem.toml"),
    include_str!("../../run/sedov/problem.toml"),
    include_str!("../../run/sod/problem.toml"),
    include_str!("../../run/sound_wave/problem.toml"),
];

/// Keys of the schema (and of the problems) that a mutation may add.
const KEYS: &[&str] = &[
    "problem.name",
    "problem.direction",
    "problem.amplitude",
    "problem.x0",
    "problem.rho0",
    "problem.radius",
    "problem.beta",
    "problem.angle",
    "problem.left",
    "problem.right",
    "problem.v_gas",
    "problem.b_gas",
    "problem.wave",
    "domain.n",
    "domain.lo",
    "domain.hi",
    "domain.boundary",
    "domain.blocks",
    "time.t_end",
    "time.cfl",
    "time.max_steps",
    "scheme.limiter",
    "fluids.gas.kind",
    "fluids.gas.gamma",
    "fluids.gas.sound_speed",
    "fluids.gas.density_floor",
    "fluids.gas.pressure_floor",
    "fluids.gas.freezing_smooth",
    "fluids.dust.kind",
    "mhd",
    "mhd.flux",
    "output.dir",
    "output.name",
    "output.dt",
    "output.every",
    "output.checkpoint_dt",
    "particles.kernel",
    "particles.drag",
    "particles.stopping_time",
    "particles.grain_size",
    "particles.grain_density",
    "particles.gas",
    "particles.backreaction",
    "particles.acceleration",
    "particles.max_cell_fraction",
    "particles.init.kind",
    "particles.init.per_cell",
    "particles.init.count",
    "particles.init.region_lo",
    "particles.init.region_hi",
    "particles.init.velocity",
    "particles.init.velocity_spread",
    "particles.init.mass",
    "particles.init.seed",
    "particles.init.file",
    "particles.sticking.mode",
    "particles.sticking.radius",
    "particles.sticking.radius_cells",
];

/// Words of the schema's string values besides the problem names
/// (`piernik_mpi::problems::NAMES`, which the value list takes first).
const WORDS: &[&str] = &[
    "periodic",
    "outflow",
    "reflecting",
    "adiabatic",
    "isothermal",
    "dust",
    "ionized",
    "vanleer",
    "minmod",
    "superbee",
    "none",
    "cell",
    "radius",
    "ngp",
    "cic",
    "tsc",
    "constant",
    "epstein",
    "lattice",
    "random",
    "file",
    "gas",
    "x",
    "y",
    "z",
    "diagonal",
    "fast",
    "alfven",
    "slow",
    "entropy",
    "left",
    "right",
    "",
    "..",
    "../x",
    "a/b",
    "a\\b",
    "~",
    "$HOME",
    "a\0b",
    "a\nb",
    ".hidden",
    "a:b",
];

/// A hostile or valid value, chosen by `k`.
fn value(k: u8) -> toml::Value {
    use toml::Value::*;
    let floats = [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        1e308,
        -1e308,
        5e-324,
        1e-300,
        0.0,
        -0.0,
        -1.0,
        1e100,
        1e-100,
        0.5,
        1.0,
        2.0,
        1.4,
        1e6,
        0.25,
    ];
    let ints = [
        0,
        -1,
        1,
        2,
        3,
        4,
        8,
        64,
        65,
        1 << 20,
        (1 << 20) + 1,
        1 << 31,
        200_000_000,
        200_000_001,
        i64::MAX,
        i64::MIN,
    ];
    let nf = floats.len();
    let ni = ints.len();
    let names = piernik_mpi::problems::NAMES;
    let nw = names.len() + WORDS.len();
    let k = k as usize;
    if k < nf {
        Float(floats[k])
    } else if k < nf + ni {
        Integer(ints[k - nf])
    } else if k < nf + ni + nw {
        let w = k - nf - ni;
        String(
            names
                .get(w)
                .copied()
                .unwrap_or_else(|| WORDS[w - names.len()])
                .to_string(),
        )
    } else {
        match (k - nf - ni - nw) % 12 {
            0 => Array(vec![]),
            1 => Array(vec![Integer(0)]),
            2 => Array(vec![Integer(64), Integer(64)]),
            3 => Array(vec![Integer(1 << 20), Integer(1 << 20), Integer(1 << 20)]),
            4 => Array(vec![Integer(1), Integer(1), Integer(1), Integer(1)]),
            5 => Array(vec![Float(0.0), Float(1.0)]),
            6 => Array(vec![Float(f64::NAN), Float(1e308), Float(-1.0)]),
            7 => Array(vec![String("periodic".into()), String("outflow".into())]),
            8 => Boolean(true),
            9 => Table(toml::Table::new()),
            10 => Array(vec![Table(toml::Table::new())]),
            _ => Array(vec![Array(vec![Integer(1)])]),
        }
    }
}

/// The dotted paths of every value in `t` (arrays as their index).
fn leaves(t: &toml::Table, prefix: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
    for (k, v) in t {
        prefix.push(k.clone());
        out.push(prefix.clone());
        match v {
            toml::Value::Table(s) => leaves(s, prefix, out),
            toml::Value::Array(a) => {
                for i in 0..a.len() {
                    prefix.push(format!("#{i}"));
                    out.push(prefix.clone());
                    prefix.pop();
                }
            }
            _ => {}
        }
        prefix.pop();
    }
}

/// The value at `path` in `t`, made when missing (tables along the way).
fn slot<'a>(t: &'a mut toml::Table, path: &[String]) -> Option<&'a mut toml::Value> {
    let (first, rest) = path.split_first()?;
    let mut v = t.entry(first.clone()).or_insert(toml::Value::Boolean(false));
    for seg in rest {
        v = if let Some(i) = seg.strip_prefix('#') {
            let i: usize = i.parse().ok()?;
            v.as_array_mut()?.get_mut(i)?
        } else {
            if !v.is_table() {
                *v = toml::Value::Table(toml::Table::new());
            }
            v.as_table_mut()?
                .entry(seg.clone())
                .or_insert(toml::Value::Boolean(false))
        };
    }
    Some(v)
}

fn remove(t: &mut toml::Table, path: &[String]) {
    let Some((last, head)) = path.split_last() else { return };
    if head.is_empty() {
        t.remove(last);
        return;
    }
    if let Some(v) = slot(t, head) {
        match (v, last.strip_prefix('#')) {
            (toml::Value::Array(a), Some(i)) => {
                if let Ok(i) = i.parse::<usize>() {
                    if i < a.len() {
                        a.remove(i);
                    }
                }
            }
            (toml::Value::Table(s), None) => {
                s.remove(last);
            }
            _ => {}
        }
    }
}

/// Applies the mutation program `prog` to a shipped problem; returns the tree and the rank
/// count.
fn mutate(prog: &[u8]) -> Option<(toml::Table, usize)> {
    let (&seed, rest) = prog.split_first()?;
    let (&ranks, ops) = rest.split_first().unwrap_or((&0, &[]));
    let mut tree: toml::Table = SEEDS[seed as usize % SEEDS.len()].parse().ok()?;
    for op in ops.chunks(3).take(16) {
        let [o, a, b] = [op[0], *op.get(1).unwrap_or(&0), *op.get(2).unwrap_or(&0)];
        let mut paths = Vec::new();
        leaves(&tree, &mut Vec::new(), &mut paths);
        match o % 4 {
            // Replace an existing value.
            0 | 1 if !paths.is_empty() => {
                let p = paths[a as usize % paths.len()].clone();
                if let Some(v) = slot(&mut tree, &p) {
                    *v = value(b);
                }
            }
            // Delete one.
            2 if !paths.is_empty() => {
                let p = paths[a as usize % paths.len()].clone();
                remove(&mut tree, &p);
            }
            // Add (or set) a key of the schema.
            _ => {
                let p: Vec<String> = KEYS[a as usize % KEYS.len()].split('.').map(String::from).collect();
                if let Some(v) = slot(&mut tree, &p) {
                    *v = value(b);
                }
            }
        }
    }
    Some((tree, 1 + ranks as usize % 4))
}

fn check(r: Result<piernik_mpi::scene::Setup, RunError>) {
    match r {
        Ok(setup) => {
            // --check prints the resolved set-up.
            let _ = setup.describe();
        }
        Err(RunError::Input(m)) => assert!(!m.trim().is_empty(), "an input error without a message"),
        Err(e) => panic!("a rejection that is not bad input (exit {}): {e}", e.exit_code()),
    }
}

fuzz_target!(|data: &[u8]| {
    let base = Path::new(BASE_DIR);
    if let Some(prog) = data.strip_prefix(&[0xff]) {
        if let Some((tree, nranks)) = mutate(prog) {
            check(scene::validate_tree_with(tree, nranks, nranks, Some(MEMORY), base));
        }
    } else if let Ok(text) = std::str::from_utf8(data) {
        for nranks in [1, 2] {
            check(scene::validate_text_with(text, nranks, nranks, Some(MEMORY), base));
        }
    }
});
