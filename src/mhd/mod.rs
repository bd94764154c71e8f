//! Magnetohydrodynamics: the face-centred magnetic field and its constrained transport.
//!
//! Owns the staggered field, the CT update, the HLLD sweep, the unsplit HLLD step of 2D
//! and 3D and the MHD wave solutions. A
//! kernel layer: no MPI, no files (ghost faces are filled by the exchange, which the driver
//! calls); it imports the mesh and the RTVD kernel's line sets and limiters, never the sweeps
//! or anything above.

pub mod ct;
pub mod hlld;
pub mod unsplit;
pub mod waves;

use crate::mesh::BlockGeom;

/// The output fields of the ionized gas `gas` that make the 1-D MHD state
/// (rho, v_x, v_y, v_z, p, B_y, B_z), in that order: what the tests and the
/// speed-against-error study compare.
pub const STATE_1D_FIELDS: [&str; 7] = [
    "gas_density",
    "gas_velocity_x",
    "gas_velocity_y",
    "gas_velocity_z",
    "gas_pressure",
    "magnetic_field_y",
    "magnetic_field_z",
];

/// The cell-centred field of a block from its face field `faces` (3 components of block
/// layout, each at the lower face of its cell): the average of the two faces of a cell along
/// an active dimension, the face value along an inactive one. The last layer of cells along
/// an active dimension, which lacks its upper face, gets its lower face.
pub fn cell_centred(g: &BlockGeom, active: [bool; 3], faces: &[f64], out: &mut [f64]) {
    let len = g.len;
    let st = g.strides();
    assert!(faces.len() >= 3 * len && out.len() >= 3 * len);
    for q in 0..3 {
        let (f, o) = (&faces[q * len..(q + 1) * len], &mut out[q * len..(q + 1) * len]);
        if !active[q] {
            o.copy_from_slice(f);
            continue;
        }
        let s = st[q];
        for c in 0..len - s {
            o[c] = 0.5 * (f[c] + f[c + s]);
        }
        o[len - s..].copy_from_slice(&f[len - s..]);
    }
}
