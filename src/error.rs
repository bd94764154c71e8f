//! Error kinds of a run and the exit codes they map to (SPEC.md: 2 bad input, 3 numerical
//! failure, 1 anything else).

use thiserror::Error;

/// A failure that ends a run. Each variant maps to one process exit code.
#[derive(Debug, Error)]
pub enum RunError {
    /// Bad input: command line, problem file, restart file. Nothing has been written.
    #[error("{0}")]
    Input(String),
    /// Numerical failure (NaN, non-positive density or pressure); a last dump was written.
    #[error("{0}")]
    Numerical(String),
    /// Anything else (I/O, MPI).
    #[error("{0}")]
    Other(String),
}

impl RunError {
    /// The process exit code of this error.
    pub fn exit_code(&self) -> i32 {
        match self {
            RunError::Input(_) => 2,
            RunError::Numerical(_) => 3,
            RunError::Other(_) => 1,
        }
    }
}

impl From<hdf5::Error> for RunError {
    fn from(e: hdf5::Error) -> Self {
        RunError::Other(format!("HDF5: {e}"))
    }
}

impl From<std::io::Error> for RunError {
    fn from(e: std::io::Error) -> Self {
        RunError::Other(format!("I/O: {e}"))
    }
}

/// Shorthand for a bad-input error.
pub fn input_err<T>(msg: impl Into<String>) -> Result<T, RunError> {
    Err(RunError::Input(msg.into()))
}
