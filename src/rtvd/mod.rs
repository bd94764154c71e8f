//! The one-dimensional Relaxing TVD kernel (Jin & Xin 1995 relaxation; Pen, Arras & Wong
//! 2003; Trac & Pen 2003), as used by Piernik.
//!
//! For a conservation law u_t + F(u)_x = 0 and a per-cell freezing speed c >= |dF/du|, the
//! flux is split into a right-moving part F_R = (c u + F)/2 and a left-moving part
//! F_L = (c u - F)/2 (F = F_R - F_L). Each is upwinded: F_R from the cell on the left of a
//! face, F_L from the cell on the right. One step is
//!
//! 1. a first-order half step: u^{n+1/2} = u^n - dt/(2 dx) (F_{i+1/2} - F_{i-1/2}) with
//!    F_{i+1/2} = F_R,i - F_L,i+1;
//! 2. a full step from u^n with fluxes of u^{n+1/2}, corrected to second order by a flux
//!    limiter: F_R at face i+1/2 is F_R,i + lim(ΔF_R,i+1/2, ΔF_R,i-1/2)/2, and F_L at the
//!    face is F_L,i+1 - lim(ΔF_L,i+1/2, ΔF_L,i+3/2)/2 (with ΔF_L taken toward its upwind side).
//!
//! No division by c appears, so c = 0 (dust at rest) is allowed.
//!
//! The kernel works on a set of [`Lines`] of a block array: `lanes` independent lines side by
//! side (contiguous in memory), `stride` apart along the line. It reads the lines in place
//! and keeps its intermediate results (split fluxes of the initial and of the half-step
//! state, face fluxes) in packed scratch arrays (line-major, lanes fastest), so that every
//! inner loop runs over contiguous memory with the neighbour `lanes` away and vectorises;
//! the last pass writes the advanced lines. The half-step state itself is never stored: its
//! split fluxes are computed as it is. An x sweep passes a few rows of a plane as one long
//! line of unit stride (the stencil is 3 cells wide and blocks have 4 ghost cells, so
//! interior cells never see the next row); y and z sweeps pass tiles of the interior x
//! cells of a plane or row as lanes. The sweeps size the sets so that the scratch arrays
//! stay in the core's L2 cache (the `sweep` module, which calls this kernel).
//!
//! Owns the one-dimensional RTVD step, its limiters, freezing speeds, positivity guard and
//! scratch. A kernel: slices in, slices out; no MPI, no files, no blocks; it imports only the
//! configuration (the limiter and fluid vocabulary).

mod flux;
mod kernel;
mod limiter;
#[cfg(test)]
mod tests;

pub use flux::{freezing, Adiabatic, Dust, Ionized, Isothermal, LineFlux};
pub(crate) use kernel::each_cell;
pub use kernel::{rtvd_lines, Workspace};
pub use limiter::Limiter;
pub(crate) use limiter::{Lim, MinmodL, MoncenL, SuperbeeL, VanLeerL};

/// Where the kernel's lines lie in a block array: lane `q` of line `l` is element
/// `base + l * stride + q` of every variable (variables `vstride` apart). Lines `l0 .. l1`
/// are advanced; the kernel reads three more lines on each side.
#[derive(Debug, Clone, Copy)]
pub struct Lines {
    /// Element of lane 0 of line 0.
    pub base: usize,
    /// Distance between neighbouring cells along a line.
    pub stride: usize,
    /// Number of independent lines side by side (contiguous in memory).
    pub lanes: usize,
    /// First line advanced.
    pub l0: usize,
    /// One past the last line advanced.
    pub l1: usize,
}
