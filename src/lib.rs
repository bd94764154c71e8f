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
pub mod control;
pub mod driver;
pub mod error;
pub mod exact;
pub mod exchange;
pub mod fluid;
pub mod mesh;
pub mod mhd;
pub mod output;
pub mod particles;
pub mod plot;
pub mod problems;
pub mod rtvd;
pub mod sweep;
