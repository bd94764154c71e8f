//! A smooth sound wave crossing the periodic box once: the final state should equal the
//! initial one; the L1 error must fall at second order.

mod common;
use common::*;

fn wave_err(n: usize, extra: &[&str]) -> (f64, serde_json::Value) {
    let dir = tmp();
    let ns = format!("domain.n=[{n}]");
    let mut sets = vec![ns.as_str(), "output.dt=1e9"];
    sets.extend_from_slice(extra);
    run_ok(2, &problem("sound_wave"), &sets, dir.path());
    let a = field(&out_file(dir.path(), "sound_wave", 0), "gas_density");
    let b = field(&out_file(dir.path(), "sound_wave", 1), "gas_density");
    (l1(&a, &b), summary(dir.path()))
}

fn orders(extra: &[&str]) -> (Vec<f64>, f64) {
    let ns = [64usize, 128, 256, 512];
    let e: Vec<f64> = ns.iter().map(|&n| wave_err(n, extra).0).collect();
    let order = (e[0] / e[3]).log2() / 3.0;
    (e, order)
}

#[test]
fn sound_wave_second_order() {
    let (e, order) = orders(&[]);
    println!("sound wave L1(rho), N = 64..512: {e:?}; mean order {order:.3}");
    assert!(order >= 1.9, "convergence order {order} < 1.9 (errors {e:?})");
    assert!(e[0] < 1e-8, "error at N=64 too large: {:e}", e[0]);
    for w in e.windows(2) {
        assert!(
            w[1] < w[0] / 3.0,
            "error not falling at second order between resolutions: {e:?}"
        );
    }
}

#[test]
fn unsmoothed_freezing_speed_loses_order() {
    // Piernik's plain c = |v| + c_s has a kink where v changes sign; this documents why the
    // default smooths it.
    let (e, order) = orders(&["fluids.gas.freezing_smooth=0.0"]);
    println!("sound wave with c = |v| + c_s: {e:?}; mean order {order:.3}");
    let (_, smooth_order) = orders(&[]);
    assert!(
        order < smooth_order,
        "smoothing should raise the order: {order} vs {smooth_order}"
    );
}

#[test]
fn sound_wave_conserves() {
    let (_, s) = wave_err(128, &[]);
    let dm = s["mass_rel_change"].as_f64().unwrap();
    let de = s["energy_rel_change"].as_f64().unwrap();
    let dp = s["momentum_abs_change"].as_f64().unwrap();
    assert!(
        dm.abs() < 1e-12 && de.abs() < 1e-12 && dp < 1e-12,
        "mass {dm:e}, energy {de:e}, momentum {dp:e}"
    );
}

#[test]
fn isothermal_sound_wave_second_order() {
    let sets = ["fluids.gas.kind=\"isothermal\"", "fluids.gas.sound_speed=1.0"];
    // gamma must go: an isothermal gas has none.
    let e: Vec<f64> = [64usize, 128, 256]
        .iter()
        .map(|&n| {
            let dir = tmp();
            let ns = format!("domain.n=[{n}]");
            let file = dir.path().join("p.toml");
            let text = std::fs::read_to_string(problem("sound_wave"))
                .unwrap()
                .replace("gamma = 1.6666666666666667", "");
            std::fs::write(&file, text).unwrap();
            let mut s = vec![ns.as_str(), "output.dt=1e9"];
            s.extend_from_slice(&sets);
            let out = dir.path().join("out");
            run_ok(2, &file, &s, &out);
            l1(
                &field(&out_file(&out, "sound_wave", 0), "gas_density"),
                &field(&out_file(&out, "sound_wave", 1), "gas_density"),
            )
        })
        .collect();
    let order = (e[0] / e[2]).log2() / 2.0;
    println!("isothermal sound wave L1: {e:?}, order {order:.3}");
    assert!(order >= 1.9, "isothermal order {order}");
}
