//! Why a file of a run's folder (`trajectory.csv`, `inputs.csv`) cannot be read back.

use super::memory::MemoryError;
use formation_core::failure::{Failure, FailureKind};
use std::io;
use std::path::PathBuf;

/// A run file that cannot be read: its place and the problem.
#[derive(Debug, thiserror::Error)]
pub enum RunFileError {
    #[error("{}: cannot read {what}: {source}", path.display())]
    Unreadable {
        path: PathBuf,
        /// What the file holds ("the trajectory", "the run's inputs").
        what: &'static str,
        source: io::Error,
    },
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
            RunFileError::Unreadable { .. } | RunFileError::Invalid { .. } => FailureKind::BadInput,
            RunFileError::Memory(e) => e.kind(),
        }
    }
}
