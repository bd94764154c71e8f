//! Godunov-type sweeps of the gas fluids: `scheme.flux = "hllc"` in place of the RTVD
//! kernel for the adiabatic and isothermal gases.
//!
//! The RTVD relaxation splits every flux with one freezing speed, |v| + c_s, for all waves:
//! a Rusanov-class dissipation that smears contacts and shear layers as much as shocks.
//! The HLLC flux (Toro, Spruce & Speares 1994) resolves the contact and shear waves of the
//! Riemann problem at each face, so an isolated contact is held exactly at first order. The
//! sweep is one MUSCL–Hancock step, second order in space and time along the line; the
//! sweeps stay those of the split scheme (pencils, tiles, ghosts, floors), so blocks,
//! particles, drag and back-reaction, outputs and checkpoints are unchanged.
//!
//! Owns the HLLC fluxes of the gas fluids, the MUSCL–Hancock step of a set of lines and its
//! positivity guard. A kernel: slices in, slices out; no MPI, no files, no blocks. It
//! imports the RTVD kernel's description of a set of lines and its limiters (the two
//! kernels read the same lines and share the problem file's limiter).

mod muscl;
mod riemann;
#[cfg(test)]
mod tests;

pub use muscl::{godunov_lines, AdiabaticGas, Gas, GodunovWork, IsothermalGas};
pub use riemann::{hllc_adiabatic, hllc_isothermal};
