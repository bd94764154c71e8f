//! The fluid dust fronts (2-D, periodic): two fronts of density rho_front, each 0.2 x 0.4 of
//! the unit box, move at +2 v0 and -v0 toward each other, touch at t = 0.2 and merge (by
//! t ~ 0.47) into one dense front that moves on at the momentum-conserving v0 / 2.
//!
//! At 160^2 the fronts' edges fall on cell faces, so the grid holds exactly the fronts of the
//! problem and its momentum is rho_front w h (2 v0 - v0).

mod common;
use common::*;
use std::path::Path;

const N: usize = 160;
const V0: f64 = 0.5;
const RHO_FRONT: f64 = 1.0;
const RHO_BG: f64 = 1e-6;
/// Front width and height (fractions of the unit box, from run/dust_fronts/problem.toml).
const W: f64 = 0.2;
const H: f64 = 0.4;
/// The run file's density floor.
const FLOOR: f64 = 1e-16;

/// Initial total momentum (x): +2 v0 and -v0 fronts of equal mass.
fn p0() -> f64 {
    RHO_FRONT * W * H * (2.0 * V0 - V0)
}

/// Initial total mass: the fronts and the resting background.
fn m0() -> f64 {
    2.0 * RHO_FRONT * W * H + RHO_BG * (1.0 - 2.0 * W * H)
}

fn run(sets: &[&str]) -> tempfile::TempDir {
    let dir = tmp();
    let n = format!("domain.n=[{N},{N}]");
    let mut s = vec![n.as_str(), "output.dt=0.1"];
    s.extend_from_slice(sets);
    run_ok(2, &problem("dust_fronts"), &s, dir.path());
    dir
}

/// One output: time, density, x velocity (x fastest, N x N).
struct Snap {
    t: f64,
    rho: Vec<f64>,
    vx: Vec<f64>,
}

fn snap(dir: &Path, k: u32) -> Snap {
    let f = out_file(dir, "dust_fronts", k);
    Snap {
        t: time_of(&f),
        rho: field(&f, "dust_density"),
        vx: field(&f, "dust_velocity_x"),
    }
}

fn x_of(c: usize) -> f64 {
    ((c % N) as f64 + 0.5) / N as f64
}

/// Figures of the dense cells (density above `frac` of the peak): mass-weighted x velocity,
/// x centre of mass, fraction of all mass in them, and the x columns they occupy.
struct Dense {
    v: f64,
    xc: f64,
    mass_frac: f64,
    columns: Vec<usize>,
}

fn dense(s: &Snap, frac: f64) -> Dense {
    let peak = s.rho.iter().cloned().fold(0.0, f64::max);
    let (mut m, mut p, mut mx, mut mall) = (0.0, 0.0, 0.0, 0.0);
    let mut cols = [false; N];
    for (c, (&r, &v)) in s.rho.iter().zip(&s.vx).enumerate() {
        mall += r;
        if r > frac * peak {
            m += r;
            p += r * v;
            mx += r * x_of(c);
            cols[c % N] = true;
        }
    }
    Dense {
        v: p / m,
        xc: mx / m,
        mass_frac: m / mall,
        columns: (0..N).filter(|&i| cols[i]).collect(),
    }
}

/// Number of separate runs of occupied columns (periodic in x).
fn bands(cols: &[usize]) -> usize {
    let occ: Vec<bool> = (0..N).map(|i| cols.contains(&i)).collect();
    (0..N).filter(|&i| occ[i] && !occ[(i + N - 1) % N]).count()
}

#[test]
fn mass_and_momentum_conserved() {
    let dv = 1.0 / (N * N) as f64;
    // The grid holds exactly the problem's fronts: output 0 has momentum p0().
    let dir = run(&[]);
    let s0 = snap(dir.path(), 0);
    let pg: f64 = s0.rho.iter().zip(&s0.vx).map(|(r, v)| r * v).sum::<f64>() * dv;
    assert!(
        ((pg - p0()) / p0()).abs() < 1e-12,
        "initial momentum on the grid {pg} vs rho w h v0 = {}",
        p0()
    );
    let sm = summary(dir.path());
    let dm = sm["mass_rel_change"].as_f64().unwrap();
    let dp = sm["momentum_abs_change"].as_f64().unwrap();
    let floors = sm["floors"]["dust"][0].as_u64().unwrap();
    let vmax = sm["max_velocity"]["dust"].as_f64().unwrap();
    println!(
        "dust_fronts {N}^2, floor {FLOOR:e}: {} steps, {floors} density floors applied; mass_rel_change {dm:.3e}, momentum_abs_change {dp:.3e} = {:.3e} of P0 = {}",
        sm["steps"],
        dp / p0(),
        p0()
    );
    // The floor is not conservative: each use raises a cell from below the floor to it (at
    // most FLOOR dV of mass) and sets it at rest (at most FLOOR vmax dV of momentum, vmax
    // from the summary). A floor of 1e-12 was seen to add ~1e-12 of the totals over a run;
    // the run file's 1e-16 keeps that budget far below round-off, and the figures are
    // bounded by round-off plus the budget...
    let m_budget = floors as f64 * FLOOR * dv / m0();
    let p_budget = floors as f64 * FLOOR * vmax * dv / p0();
    println!("  floor budget: mass {m_budget:.3e} of M0, momentum {p_budget:.3e} of P0");
    assert!(floors > 0, "no floor applied: the emptied cells should reach it");
    assert!(dm.abs() < 1e-12 + m_budget, "mass_rel_change {dm:e}");
    assert!(dp / p0() < 1e-12 + p_budget, "momentum change {:e} of P0", dp / p0());

    // ...and with the floor far below round-off of the totals (still positive, so the emptied
    // cells stay valid) the scheme itself conserves both to round-off.
    let dir = run(&["fluids.dust.density_floor=1e-20"]);
    let sm = summary(dir.path());
    let dm = sm["mass_rel_change"].as_f64().unwrap();
    let dp = sm["momentum_abs_change"].as_f64().unwrap();
    println!(
        "dust_fronts {N}^2, floor 1e-20: {} steps, {} density floors; mass_rel_change {dm:.3e}, momentum_abs_change {dp:.3e} = {:.3e} of P0",
        sm["steps"],
        sm["floors"]["dust"][0],
        dp / p0()
    );
    assert!(dm.abs() < 1e-12, "mass_rel_change {dm:e}");
    assert!(dp / p0() < 1e-12, "momentum change {:e} of P0", dp / p0());
}

#[test]
fn merged_front_moves_at_half_v0() {
    let dir = run(&[]);
    let frac = 0.01;
    // Before the merger: two dense fronts.
    let s1 = snap(dir.path(), 1);
    let d1 = dense(&s1, frac);
    assert_eq!(bands(&d1.columns), 2, "t = {}: not two fronts", s1.t);
    // After it (t >= 0.6): one narrow front holding nearly all the mass.
    let (sa, sb) = (snap(dir.path(), 6), snap(dir.path(), 10));
    assert!((sa.t - 0.6).abs() < 1e-12 && (sb.t - 1.0).abs() < 1e-12);
    let (da, db) = (dense(&sa, frac), dense(&sb, frac));
    let v_com = (db.xc - da.xc) / (sb.t - sa.t);
    let target = 0.5 * V0;
    println!(
        "dust_fronts {N}^2, dense = rho > {frac} peak: t = {}: v = {:.5}, x_c = {:.5}, {} columns, {:.4} of the mass; t = {}: v = {:.5}, x_c = {:.5}, {} columns, {:.4} of the mass; centre-of-mass velocity {v_com:.5} (v0/2 = {target})",
        sa.t,
        da.v,
        da.xc,
        da.columns.len(),
        da.mass_frac,
        sb.t,
        db.v,
        db.xc,
        db.columns.len(),
        db.mass_frac
    );
    for (t, d) in [(sa.t, &da), (sb.t, &db)] {
        assert_eq!(bands(&d.columns), 1, "t = {t}: the fronts have not merged");
        assert!(
            d.columns.len() as f64 / (N as f64) < 0.1,
            "t = {t}: merged front too wide"
        );
        assert!(
            d.mass_frac > 0.99,
            "t = {t}: dense cells hold only {} of the mass",
            d.mass_frac
        );
        assert!(
            ((d.v - target) / target).abs() < 0.03,
            "t = {t}: mass-weighted velocity {} vs v0/2 = {target}",
            d.v
        );
    }
    assert!(
        ((v_com - target) / target).abs() < 0.03,
        "centre-of-mass velocity {v_com} vs v0/2 = {target}"
    );
    // Touching at x = 0.5 at t = 0.2, the merged front is at 0.5 + (t - 0.2) v0/2.
    let x_expect = 0.5 + (sb.t - 0.2) * target;
    assert!(
        (db.xc - x_expect).abs() < 0.01,
        "merged front at x = {} at t = {}, expected {x_expect}",
        db.xc,
        sb.t
    );
}
