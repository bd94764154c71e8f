//! piernik-mpi: an MPI-parallel, block-decomposed grid code for astrophysical gas and dust,
//! built on the Relaxing TVD (RTVD) conservative scheme of Pen, Arras & Wong (2003) and
//! Trac & Pen (2003), in the spirit of the Piernik MHD code.
//!
//! Data flows one way through a step: scene → blocks → sweeps (kernel) ↔ exchange → output.
//! Kernels ([`rtvd`]) never see MPI or files; [`exchange`] never sees physics; [`problems`]
//! never see MPI.

// Index loops over the three dimensions read better than iterator chains in this code.
#![allow(clippy::needless_range_loop, clippy::too_many_arguments)]

pub mod config;
pub mod disk;
pub mod driver;
pub mod error;
pub mod exact;
pub mod exchange;
pub mod fluid;
pub mod godunov;
pub mod mesh;
pub mod mhd;
pub mod numerics;
pub mod output;
pub mod particles;
pub mod plot;
pub mod problems;
pub mod rtvd;
pub mod scene;
pub mod sweep;

/// Makes this thread's floating-point arithmetic flush subnormal results to zero and read
/// subnormal operands as zero (x86-64: MXCSR FTZ and DAZ; elsewhere nothing).
///
/// Numbers below 2.2e-308 carry no physics here, but each operation on one costs a
/// microcode assist of ~100 cycles, and an explicit scheme makes them: a shock moving into
/// gas at rest leaves velocities and fluxes ahead of it that shrink geometrically cell by cell
/// down to the subnormal range before they reach zero. 3D Sedov at 64^3 ran 9.0 M cell
/// updates/s with them and 14 M without. The flush is deterministic, so results stay the
/// same on any decomposition. The binary calls this once the problem is read and checked
/// (so that the checks see the numbers as written: 5e-324 is refused, not read as zero),
/// before the scene is set up.
pub fn flush_subnormals() {
    #[cfg(target_arch = "x86_64")]
    {
        let mut csr: u32 = 0;
        // SAFETY: stmxcsr/ldmxcsr read and write the control/status register of this thread
        // through a valid, aligned u32; setting FTZ (bit 15) and DAZ (bit 6) only changes
        // how subnormal numbers are treated.
        unsafe {
            std::arch::asm!("stmxcsr [{}]", in(reg) &mut csr, options(nostack, preserves_flags));
            csr |= (1 << 15) | (1 << 6);
            std::arch::asm!("ldmxcsr [{}]", in(reg) &csr, options(nostack, preserves_flags, readonly));
        }
    }
}
