//! The documented exit codes of `formation`, and which error maps to which.

use crate::out_dir::OutDirError;
use formation_runtime::record::RunFileError;
use formation_runtime::record::mcap::McapError;
use formation_runtime::record::memory::MemoryError;
use formation_runtime::scenario::ScenarioError;
use formation_runtime::sim::ReplayError;

/// 0 passed, 1 ran but a terminal error exceeds the tolerance, 2 bad input or usage,
/// 3 runtime failure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Exit {
    Passed = 0,
    ToleranceNotMet = 1,
    BadInput = 2,
    RuntimeFailure = 3,
}

impl Exit {
    pub fn from_passed(passed: bool) -> Exit {
        if passed {
            Exit::Passed
        } else {
            Exit::ToleranceNotMet
        }
    }

    /// The exit of a documented code (another host's verdict); anything else is a
    /// runtime failure.
    pub fn from_code(code: i32) -> Exit {
        match code {
            0 => Exit::Passed,
            1 => Exit::ToleranceNotMet,
            2 => Exit::BadInput,
            _ => Exit::RuntimeFailure,
        }
    }

    /// The exit code for a command that failed with `error`: bad input (a scenario
    /// or argument error, an output folder that cannot be used, a run too large for
    /// the memory it may use, a run folder whose outputs cannot be exported) is 2,
    /// anything else 3.
    pub fn for_error(error: &anyhow::Error) -> Exit {
        let bad_input = error.chain().any(|cause| {
            cause.is::<ScenarioError>()
                || cause.is::<BadInput>()
                || cause
                    .downcast_ref::<OutDirError>()
                    .is_some_and(OutDirError::is_bad_input)
                || cause
                    .downcast_ref::<MemoryError>()
                    .is_some_and(MemoryError::is_bad_input)
                || cause
                    .downcast_ref::<RunFileError>()
                    .is_some_and(RunFileError::is_bad_input)
                || cause
                    .downcast_ref::<ReplayError>()
                    .is_some_and(|e| match e {
                        ReplayError::Impossible { .. } => true,
                        ReplayError::Memory(m) => m.is_bad_input(),
                    })
                || cause
                    .downcast_ref::<McapError>()
                    .is_some_and(McapError::is_bad_input)
        });
        if bad_input {
            Exit::BadInput
        } else {
            Exit::RuntimeFailure
        }
    }
}

/// An argument that clap accepted but that makes no sense (exit code 2).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct BadInput(pub String);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::out_dir::OutDirError;
    use formation_runtime::record::memory::MemoryError;
    use std::path::PathBuf;

    fn exit_of(e: impl std::error::Error + Send + Sync + 'static) -> Exit {
        Exit::for_error(&anyhow::Error::new(e).context("while running"))
    }

    #[test]
    fn out_of_memory_is_a_runtime_failure_and_a_busy_folder_bad_input() {
        let oom = MemoryError::OutOfMemory {
            what: "the trajectory",
            bytes: 1 << 40,
        };
        assert_eq!(exit_of(oom), Exit::RuntimeFailure);
        let busy = OutDirError::Busy {
            path: PathBuf::from("out"),
            pid: Some(1),
        };
        assert_eq!(exit_of(busy), Exit::BadInput);
        let io = OutDirError::Io {
            path: PathBuf::from("out"),
            what: "cannot create the folder",
            source: std::io::Error::other("disk on fire"),
        };
        assert_eq!(exit_of(io), Exit::RuntimeFailure);
        assert_eq!(exit_of(BadInput("x".into())), Exit::BadInput);
    }
}
