//! Advection by the background shear flow: with velocities relative to −qΩx ŷ, every
//! conserved variable f of every fluid obeys, beside the sweeps and the frame's forces,
//! ∂f/∂t − qΩx ∂f/∂y = 0 (the relative kinetic energy included: its exchange with the shear
//! is the tidal and Coriolis work of [`super::source`]). Each radial column moves along y at
//! its own constant speed, which the conservative remap of [`crate::mesh::remap`] does exactly
//! for linear profiles and at second order otherwise; a shift of less than a cell per step
//! reads two ghost cells on each side.

use crate::fluid::Block;
use crate::mesh::remap::shifted_average;
use crate::mesh::Domain;

use super::Frame;

/// Ghost layers along y the advection reads.
pub const SHEAR_GHOSTS: usize = 2;

/// The shift along y, in cells, of the shear flow at radius `x` over `dt`.
#[inline]
pub fn shear_shift(frame: &Frame, dom: &Domain, x: f64, dt: f64) -> f64 {
    -frame.q * frame.omega * x * dt / dom.dx[1]
}

/// The largest rate |qΩx| / Δy of the shear flow over the domain: a step of `cfl` over it
/// moves no column by more than `cfl` cells.
pub fn shear_rate(frame: &Frame, dom: &Domain) -> f64 {
    let xc = [dom.lo[0] + 0.5 * dom.dx[0], dom.hi[0] - 0.5 * dom.dx[0]];
    frame.q * frame.omega * xc[0].abs().max(xc[1].abs()) / dom.dx[1]
}

/// Moves the interior cells of variables `vars` of block `b` with the shear flow over `dt`
/// (y ghosts current to [`SHEAR_GHOSTS`] layers; the shift below one cell). `col` is scratch.
pub fn advect(frame: &Frame, dom: &Domain, b: &mut Block, vars: std::ops::Range<usize>, dt: f64, col: &mut Vec<f64>) {
    let g = b.geom.clone();
    let (ng, n, sy) = (g.ng, g.n, g.nt[0]);
    let len = g.len;
    col.resize(n[1], 0.0);
    for v in vars {
        let u = &mut b.u[v * len..(v + 1) * len];
        for k in ng[2]..ng[2] + n[2] {
            for i in ng[0]..ng[0] + n[0] {
                let s = shear_shift(frame, dom, g.x_centre(dom, 0, i), dt);
                debug_assert!(s.abs() <= 1.0, "a shear shift of {s} cells");
                let base = g.idx(i, 0, k);
                let f = |j: isize| u[base + j as usize * sy];
                for (jj, c) in col.iter_mut().enumerate() {
                    // The new value at j is the old profile's average over the window at j − s.
                    *c = shifted_average(f, (ng[1] + jj) as isize, -s);
                }
                for (jj, &c) in col.iter().enumerate() {
                    u[base + (ng[1] + jj) * sy] = c;
                }
            }
        }
    }
}

/// The flux correction of shear-periodic faces after an x sweep of `dtdx` = Δt/Δx. `faces`
/// holds (block layout, variables `vars`) the flux of each row through the block's low x face
/// at its first interior cell and through the high face at its last, and in the ghost beyond
/// each the remap of the opposite face's flux; `at` tells which of the block's faces (low,
/// high) are the domain's. Each such face's flux becomes the mean of the two, so the mass and
/// momentum leaving through one face enter through the other.
pub fn correct_face_fluxes(b: &mut Block, faces: &[f64], vars: std::ops::Range<usize>, dtdx: f64, at: [bool; 2]) {
    let g = b.geom.clone();
    let (ng, n, len) = (g.ng, g.n, g.len);
    for v in vars {
        for k in ng[2]..ng[2] + n[2] {
            for j in ng[1]..ng[1] + n[1] {
                let r = v * len + g.idx(ng[0], j, k);
                if at[0] {
                    // u -= dtdx (F_right - F_low): the low flux raised by (F' - F)/2.
                    b.u[r] += dtdx * 0.5 * (faces[r - 1] - faces[r]);
                }
                if at[1] {
                    let c = r + n[0] - 1;
                    b.u[c] -= dtdx * 0.5 * (faces[c + 1] - faces[c]);
                }
            }
        }
    }
}
