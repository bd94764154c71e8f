//! piernik-balance on a real output: the replay of a run's particles through the block
//! placement. Particles all in one quarter of the box load the ranks unevenly when every rank
//! takes as many blocks; placed by cost the imbalance drops; uniform particles are balanced
//! either way; bad input exits 2.

mod common;
use common::particles::write_file;
use common::*;

use std::process::{Command, Output};

fn balance(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_piernik-balance"))
        .args(args)
        .stdin(std::process::Stdio::null())
        .output()
        .expect("cannot start piernik-balance")
}

/// (imbalance, static imbalance, efficiency %, static efficiency %) of the row for `block`
/// and `ranks`.
fn row(out: &str, block: usize, ranks: usize) -> (f64, f64, f64, f64) {
    for line in out.lines() {
        let w: Vec<&str> = line.split_whitespace().collect();
        if w.len() == 11 && w[0] == block.to_string() && w[4] == ranks.to_string() {
            let pct = |s: &str| s.trim_end_matches('%').parse::<f64>().unwrap();
            return (w[6].parse().unwrap(), w[7].parse().unwrap(), pct(w[8]), pct(w[9]));
        }
    }
    panic!("no row for block {block}, {ranks} ranks in\n{out}");
}

#[test]
fn a_clumped_state_is_balanced_by_cost_and_a_uniform_one_either_way() {
    let d = tmp();
    // 4096 particles in the low-x, low-y quarter of a 64^2 box, and 4096 over all of it.
    for (name, hi) in [("clumped", "0.5"), ("uniform", "1.0")] {
        let f = write_file(
            d.path(),
            &format!("{name}.toml"),
            &format!(
                r#"[problem]
name = "dust_in_gas"
rho_gas = 1.0
v_gas = 0.0

[domain]
n = [64, 64]
lo = [0.0, 0.0]
hi = [1.0, 1.0]
boundary = ["periodic", "periodic"]

[time]
t_end = 1e-4

[fluids.gas]
kind = "isothermal"
sound_speed = 1.0

[particles]
drag = "constant"
stopping_time = 0.1

[particles.init]
kind = "random"
count = 4096
velocity_spread = 0.0
seed = 3
region_lo = [0.0, 0.0]
region_hi = [{hi}, {hi}]
"#
            ),
        );
        run_ok(1, &f, &[], &d.path().join(name));
    }
    let file = |name: &str| d.path().join(name).join("dust_in_gas_0000.h5").display().to_string();
    let args = [
        "--cell-s",
        "3e-8",
        "--particle-s",
        "4e-7",
        "--block",
        "8,16",
        "--ranks",
        "4,16",
    ];
    let clumped = balance(&[&[file("clumped").as_str()][..], &args[..]].concat());
    assert!(clumped.status.success(), "{}", String::from_utf8_lossy(&clumped.stderr));
    let out = String::from_utf8_lossy(&clumped.stdout).into_owned();
    println!("{out}");
    // 16 ranks on 8x8 blocks of 8 cells: a rank of the even placement holds a run of 4 blocks,
    // a quarter of them in the clump; placed by cost the clump's blocks spread.
    let (imb, imb_static, eff, eff_static) = row(&out, 8, 16);
    assert!(imb_static > 2.5, "the even placement: {imb_static}");
    assert!(
        imb < 0.6 * imb_static && eff > eff_static,
        "by cost: {imb} {eff} against {imb_static} {eff_static}"
    );
    let uniform = balance(&[&[file("uniform").as_str()][..], &args[..]].concat());
    let out = String::from_utf8_lossy(&uniform.stdout).into_owned();
    let (imb, imb_static, _, _) = row(&out, 16, 4);
    assert!(imb < 1.1 && imb_static < 1.1, "uniform: {imb} {imb_static}\n{out}");
    // Bad input: no such file, a block size that does not divide the grid.
    let o = balance(&["/nonexistent.h5", "--cell-s", "1e-8", "--particle-s", "1e-7"]);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    let o = balance(&[
        &file("uniform"),
        "--cell-s",
        "1e-8",
        "--particle-s",
        "1e-7",
        "--block",
        "24",
    ]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("24 does not divide"));
}
