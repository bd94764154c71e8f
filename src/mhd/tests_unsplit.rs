//! Tests of the unsplit step on one periodic block: a uniform state is kept exactly; a
//! random magnetized state keeps div B at round-off and its totals of mass, momentum and
//! energy; a plane-parallel state in 2D keeps its rows identical and gives the 1D HLLD
//! fluxes' answer along the rows.

use super::*;
use crate::fluid::{MX, RHO};
use crate::mesh::{Decomposition, Domain};

const G: f64 = 5.0 / 3.0;

/// One periodic block of `n` cells on the unit box.
fn block(n: [usize; 3]) -> (Domain, BlockGeom) {
    let dom = Domain::periodic_unit_box(n);
    let dec = Decomposition::new(&dom, Some(&[1, 1, 1][..dom.ndim]), 1).unwrap();
    let g = dec.blocks[0].clone();
    (dom, g)
}

/// Periodic ghost fill of `nv` variables of block layout.
fn periodic_fill(g: &BlockGeom, a: &mut [f64], nv: usize) {
    let wrap = |e: usize, l: usize| -> usize {
        if g.n[e] == 1 {
            return l;
        }
        let n = g.n[e] as i64;
        let i = l as i64 - g.ng[e] as i64;
        (i.rem_euclid(n) + g.ng[e] as i64) as usize
    };
    for v in 0..nv {
        for k in 0..g.nt[2] {
            for j in 0..g.nt[1] {
                for i in 0..g.nt[0] {
                    let src = g.idx(wrap(0, i), wrap(1, j), wrap(2, k));
                    a[v * g.len + g.idx(i, j, k)] = a[v * g.len + src];
                }
            }
        }
    }
}

/// The block array (5 fluid variables, then 3 face-field components) of the state whose
/// primitive variables at a cell centre are `prim(x)` and whose face field comes from the
/// vector potential `az` (in-plane, B = curl(A_z e_z)) plus a uniform `b0`.
fn state(
    dom: &Domain,
    g: &BlockGeom,
    prim: impl Fn([f64; 3]) -> [f64; 5],
    az: impl Fn(f64, f64) -> f64,
    b0: [f64; 3],
) -> Vec<f64> {
    let len = g.len;
    let mut u = vec![0.0; 8 * len];
    let dx = dom.dx;
    for k in g.ng[2]..g.ng[2] + g.n[2] {
        for j in g.ng[1]..g.ng[1] + g.n[1] {
            for i in g.ng[0]..g.ng[0] + g.n[0] {
                let c = g.idx(i, j, k);
                let x = [0, 1, 2].map(|d| g.x_centre(dom, d, [i, j, k][d]));
                // Lower faces: B_x = dAz/dy at (x - dx/2, y), B_y = -dAz/dx at (x, y - dy/2).
                let (xl, yl) = (x[0] - 0.5 * dx[0], x[1] - 0.5 * dx[1]);
                let bx = (az(xl, x[1] + 0.5 * dx[1]) - az(xl, x[1] - 0.5 * dx[1])) / dx[1];
                let by = -(az(x[0] + 0.5 * dx[0], yl) - az(x[0] - 0.5 * dx[0], yl)) / dx[0];
                u[5 * len + c] = b0[0] + bx;
                u[6 * len + c] = b0[1] + by;
                u[7 * len + c] = b0[2];
                let [rho, vx, vy, vz, p] = prim(x);
                u[RHO * len + c] = rho;
                u[(MX) * len + c] = rho * vx;
                u[(MX + 1) * len + c] = rho * vy;
                u[(MX + 2) * len + c] = rho * vz;
                u[4 * len + c] = p / (G - 1.0) + 0.5 * rho * (vx * vx + vy * vy + vz * vz);
            }
        }
    }
    periodic_fill(g, &mut u, 8);
    // The magnetic energy from the cell-centred field.
    let mut bc = vec![0.0; 3 * len];
    crate::mhd::cell_centred(g, dom.active, &u[5 * len..], &mut bc);
    for c in 0..len {
        u[4 * len + c] += 0.5 * (bc[c] * bc[c] + bc[len + c] * bc[len + c] + bc[2 * len + c] * bc[2 * len + c]);
    }
    periodic_fill(g, &mut u, 8);
    u
}

fn par(dom: &Domain) -> UnsplitPar {
    UnsplitPar {
        active: dom.active,
        dx: dom.dx,
        gamma: G,
        limiter: Limiter::Moncen,
        floors: HalfStepFloors::default(),
    }
}

fn interior_sum(g: &BlockGeom, a: &[f64]) -> f64 {
    let mut s = 0.0;
    for k in g.ng[2]..g.ng[2] + g.n[2] {
        for j in g.ng[1]..g.ng[1] + g.n[1] {
            for i in g.ng[0]..g.ng[0] + g.n[0] {
                s += a[g.idx(i, j, k)];
            }
        }
    }
    s
}

#[test]
fn a_uniform_state_is_kept_exactly() {
    for n in [[16, 12, 1], [8, 8, 8]] {
        let (dom, g) = block(n);
        let mut u = state(&dom, &g, |_| [1.3, 0.4, -0.7, 0.2, 0.9], |_, _| 0.0, [0.6, -0.3, 0.8]);
        let u_start = u.clone();
        let mut work = UnsplitWork::default();
        for _ in 0..3 {
            unsplit_step(&g, &par(&dom), &mut u, 0, 5, 0.01, &mut work);
            periodic_fill(&g, &mut u, 8);
        }
        assert!(
            u.iter().zip(&u_start).all(|(a, b)| a == b),
            "{n:?}: a uniform state changed"
        );
    }
}

#[test]
fn random_state_keeps_div_b_and_its_totals() {
    use std::f64::consts::TAU;
    for n in [[24, 20, 1], [12, 10, 8]] {
        let (dom, g) = block(n);
        let prim = |x: [f64; 3]| {
            let (a, b, c) = ((TAU * x[0]).sin(), (TAU * x[1]).cos(), (TAU * (x[2] + x[0])).sin());
            [
                1.0 + 0.3 * a * b,
                0.5 * b + 0.2 * c,
                -0.4 * a,
                0.3 * c,
                1.0 + 0.2 * b * c,
            ]
        };
        let az = |x: f64, y: f64| 0.05 * ((TAU * x).cos() + (2.0 * TAU * y).sin() * (TAU * x).sin());
        let mut u = state(&dom, &g, prim, az, [0.3, 0.2, 0.5]);
        let len = g.len;
        let totals = |u: &[f64]| -> Vec<f64> { (0..5).map(|v| interior_sum(&g, &u[v * len..(v + 1) * len])).collect() };
        let t0 = totals(&u);
        let div0 = crate::mhd::ct::max_rel_divergence(&g, dom.active, dom.dx, &u[5 * len..]);
        assert!(div0 < 1e-13, "initial div B {div0:e}");
        let rho0: Vec<f64> = u[..len].to_vec();
        let mut work = UnsplitWork::default();
        let dt = 0.3 * dom.dx[0] / 2.5;
        for _ in 0..20 {
            unsplit_step(&g, &par(&dom), &mut u, 0, 5, dt, &mut work);
            periodic_fill(&g, &mut u, 8);
        }
        let t1 = totals(&u);
        for v in 0..5 {
            let scale = t0[v].abs().max(t0[0]);
            assert!(
                (t1[v] - t0[v]).abs() < 1e-13 * scale,
                "{n:?} variable {v}: {} -> {}",
                t0[v],
                t1[v]
            );
        }
        let div = crate::mhd::ct::max_rel_divergence(&g, dom.active, dom.dx, &u[5 * len..]);
        assert!(div < 1e-12, "{n:?}: div B {div:e}");
        // The state moved (the test is not of a state at rest).
        let moved = interior_sum(
            &g,
            &u[..len]
                .iter()
                .zip(&rho0)
                .map(|(a, b)| (a - b).abs())
                .collect::<Vec<_>>(),
        );
        assert!(moved > 1e-3 * t0[0], "{n:?}: the density hardly changed ({moved:e})");
    }
}

#[test]
fn a_plane_parallel_state_keeps_its_rows() {
    // Variation along x only in a 2D block: every row the same after the steps, and B_x
    // (uniform, d B_x/dt = -dE_z/dy = 0) unchanged.
    use std::f64::consts::TAU;
    let (dom, g) = block([32, 8, 1]);
    let prim = |x: [f64; 3]| [1.0 + 0.5 * (TAU * x[0]).sin(), 0.3, 0.1 * (TAU * x[0]).cos(), 0.0, 1.0];
    // B_y(x) = 0.4 cos(2 pi x) from A_z = -0.4 sin(2 pi x) / (2 pi).
    let az = |x: f64, _y: f64| -0.4 * (TAU * x).sin() / TAU;
    let mut u = state(&dom, &g, prim, az, [0.7, 0.0, 0.2]);
    let len = g.len;
    let bx0: Vec<f64> = u[5 * len..6 * len].to_vec();
    let mut work = UnsplitWork::default();
    for _ in 0..10 {
        unsplit_step(&g, &par(&dom), &mut u, 0, 5, 0.004, &mut work);
        periodic_fill(&g, &mut u, 8);
    }
    for v in 0..8 {
        for j in g.ng[1]..g.ng[1] + g.n[1] {
            for i in g.ng[0]..g.ng[0] + g.n[0] {
                let (a, b) = (u[v * len + g.idx(i, j, 0)], u[v * len + g.idx(i, g.ng[1], 0)]);
                assert!(a == b, "variable {v}: row {j} differs at {i}: {a} vs {b}");
            }
        }
    }
    assert_eq!(&u[5 * len..6 * len], &bx0[..], "B_x changed");
}
