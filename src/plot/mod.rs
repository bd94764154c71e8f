//! Figures of the outputs (the `piernik-plot` binary): reading GDF files, aggregate
//! statistics and PNG figures drawn with plotters.
//!
//! Text is drawn with plotters' `ab_glyph` renderer from a TrueType file loaded at run time
//! ([`font::load_font`]), so building needs no system font libraries (no fontconfig or
//! freetype); at run time a font file must exist (DejaVu Sans on Debian: `fonts-dejavu-core`).
//!
//! Owns the figures (reading outputs, drawing PNGs) and the replay of a recorded state
//! through the block placement for large rank counts (`replay.rs`, the `piernik-balance`
//! binary); it runs after a run, alone, and is never called by a run.

pub mod data;
pub mod deposit;
pub mod figures;
pub mod font;
pub mod replay;
pub mod stats;

/// An error of the plotting command, with its exit code.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// Bad input: a missing file, field or dataset, or a file of the wrong dimensionality.
    #[error("{0}")]
    Input(String),
    /// Anything else (no font, drawing or writing the figure).
    #[error("{0}")]
    Other(String),
}

impl PlotError {
    /// The process exit code: 2 for bad input, 1 otherwise.
    pub fn exit_code(&self) -> u8 {
        match self {
            PlotError::Input(_) => 2,
            PlotError::Other(_) => 1,
        }
    }
}
