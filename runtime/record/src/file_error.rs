//! Why a file of a run's folder (`trajectory.csv`, `inputs.csv`) cannot be read back.

use super::memory::MemoryError;
use formation_core::bounded_read::ReadError;
use formation_core::failure::{Failure, FailureKind};
use std::path::PathBuf;

/// A run file that cannot be read: its place and the problem.
#[derive(Debug, thiserror::Error)]
pub enum RunFileError {
    /// Missing, not a regular file, over its bound, a line over its bound (see
    /// [`bounded_read`](formation_core::bounded_read)).
    #[error(transparent)]
    Read(#[from] ReadError),
    #[error("{}:{line}: {problem}", path.display())]
    Invalid {
        path: PathBuf,
        line: u64,
        problem: String,
    },
    #[error(transparent)]
    Memory(#[from] MemoryError),
}

impl RunFileError {
    /// Whether the file is at fault (exit code 2) rather than the machine (3).
    pub fn is_bad_input(&self) -> bool {
        self.kind() == FailureKind::BadInput
    }
}

impl Failure for RunFileError {
    fn kind(&self) -> FailureKind {
        match self {
            RunFileError::Read(e) => e.kind(),
            RunFileError::Invalid { .. } => FailureKind::BadInput,
            RunFileError::Memory(e) => e.kind(),
        }
    }
}
formation_core::register_failure!(RunFileError);
