//! The `--check` path: numbers, names and memory of a problem file refused with the key
//! named.

use std::path::Path;

use super::memory::{check_memory_against, memory_need};
use super::{validate_text, validate_text_with};
use crate::config::limits::parse_text;
use crate::config::Config;
use crate::error::RunError;

const BASE: &str = r#"
    [problem]
    name = "sod"
    [domain]
    n = [64]
    lo = [0.0]
    hi = [1.0]
    boundary = ["outflow"]
    [time]
    t_end = 0.2
    [fluids.gas]
    kind = "adiabatic"
    gamma = 1.4
"#;

/// `BASE` with `--set` overrides, one per line.
fn with(extra: &str) -> String {
    with_sets(&extra.lines().collect::<Vec<_>>())
}

fn with_sets(sets: &[&str]) -> String {
    let mut t: toml::Table = BASE.parse().unwrap();
    for kv in sets.iter().map(|s| s.trim()).filter(|l| !l.is_empty()) {
        crate::config::apply_override(&mut t, kv).unwrap();
    }
    toml::to_string(&t).unwrap()
}

fn err(extra: &str) -> String {
    match validate_text_with(&with_sets(&[extra]), 1, 1, Some(1e9), Path::new("")) {
        Ok(_) => panic!("{extra}: accepted"),
        Err(RunError::Input(m)) => m,
        Err(e) => panic!("{extra}: not an input error: {e}"),
    }
}

#[test]
fn base_is_valid() {
    validate_text_with(BASE, 1, 1, Some(1e9), Path::new("")).unwrap();
    validate_text(BASE, 2).unwrap();
}

#[test]
fn numbers_are_finite_and_bounded() {
    for (kv, frag) in [
        ("problem.v_l=nan", "problem.v_l = NaN: not a finite number"),
        ("problem.x0=inf", "problem.x0 = inf: not a finite number"),
        ("problem.v_r=-inf", "problem.v_r = -inf: not a finite number"),
        ("time.t_end=1e308", "time.t_end = 1e308: too large"),
        ("domain.lo=[-1e101]", "domain.lo[0] = -1e101: too large"),
        (
            "fluids.gas.density_floor=1e-300",
            "fluids.gas.density_floor = 1e-300: too small",
        ),
        ("output.dt=5e-324", "output.dt = 5e-324: too small"),
    ] {
        let e = err(kv);
        assert!(e.contains(frag), "{kv}: {e}");
    }
    // Zero and ordinary numbers pass.
    let ok = with("problem.v_l=0.0\nproblem.v_r=-1e99\nfluids.gas.density_floor=1e-99");
    validate_text_with(&ok, 1, 1, Some(1e9), Path::new("")).unwrap();
}

#[test]
fn names_stay_inside_the_output_folder() {
    for name in [
        "../x", "a/b", "a\\b", "a..b", ".hidden", "a\u{0}b", "a\nb", "a:b", "a<b", "",
    ] {
        let kv = format!("output.name={}", toml::Value::String(name.into()));
        let e = err(&kv);
        assert!(e.starts_with("output.name = "), "{name:?}: {e}");
    }
    let e = err(&format!("output.name=\"{}\"", "x".repeat(201)));
    assert!(e.contains("longer than 200 bytes"), "{e}");
    let e = err("problem.name=\"../sod\"");
    assert!(e.starts_with("problem.name = '../sod'"), "{e}");
    let e = err("output.dir=\"out\\u0000x\"");
    assert!(e.starts_with("output.dir = "), "{e}");
    // A literal '~' or '$HOME' folder is fine (taken as given).
    validate_text_with(
        &with("output.dir=\"~/$HOME/out\"\noutput.name=\"run-1.a_b\""),
        1,
        1,
        Some(1e9),
        Path::new(""),
    )
    .unwrap();
}

#[test]
fn memory_estimate_and_refusal() {
    let t = with("domain.n=[1024]\ndomain.blocks=[4]");
    let cfg = Config::from_tree(parse_text(&t, "t").unwrap()).unwrap();
    let need = memory_need(&cfg, 2, Path::new("")).unwrap();
    // 2 blocks of 256 + 8 ghost cells, 5 variables.
    assert_eq!(need.grid, 2.0 * 264.0 * 5.0 * 8.0);
    assert_eq!(need.nvar, 5);
    assert!(need.total > 2.0 * need.grid);
    let e = match check_memory_against(&cfg, 2, 2, Some(1e6), Path::new("")) {
        Err(RunError::Input(m)) => m,
        other => panic!("{other:?}"),
    };
    assert!(
        e.starts_with("domain.n = [1024]") && e.contains("per rank") && e.contains("in total on 2 ranks"),
        "{e}"
    );
    assert!(e.contains("which has 976.6 KiB"), "{e}");
    check_memory_against(&cfg, 2, 2, Some(1e9), Path::new("")).unwrap();
    // Particles: a random set too large for the memory.
    let text = r#"
        [problem]
        name = "dust_sine"
        [domain]
        n = [64]
        lo = [0.0]
        hi = [1.0]
        boundary = ["periodic"]
        [time]
        t_end = 0.2
        [particles.init]
        kind = "random"
        count = 100000000
    "#;
    let e = match validate_text_with(text, 1, 1, Some(4e9), Path::new("")) {
        Err(RunError::Input(m)) => m,
        Err(e) => panic!("{e}"),
        Ok(_) => panic!("accepted"),
    };
    assert!(e.starts_with("particles.init.count = 100000000"), "{e}");
}

#[test]
fn device_as_particle_file_is_refused() {
    let t = with("particles.init.kind=\"file\"\nparticles.init.file=\"/dev/zero\"");
    let cfg = Config::from_tree(parse_text(&t, "t").unwrap()).unwrap();
    let e = memory_need(&cfg, 1, Path::new("")).unwrap_err().to_string();
    assert!(
        e.contains("particles.init.file = '/dev/zero': not a regular file"),
        "{e}"
    );
}
