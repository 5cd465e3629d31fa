//! The documented exit codes of `formation`, and which error maps to which.

use formation_runtime::failure::{self, Failure, FailureKind};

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

    /// The exit of a failure of kind `kind`: 2 for bad input, 3 for a runtime failure.
    pub fn of_kind(kind: FailureKind) -> Exit {
        match kind {
            FailureKind::BadInput => Exit::BadInput,
            FailureKind::Runtime => Exit::RuntimeFailure,
        }
    }

    /// The exit code for a command that failed with `error`: 2 if any error in its
    /// chain says it is bad input ([`Failure::kind`]: a scenario or argument error,
    /// an output folder that cannot be used, a run too large for the memory it may
    /// use, a run folder whose outputs cannot be exported), else 3.
    pub fn for_error(error: &anyhow::Error) -> Exit {
        let bad_input = error
            .chain()
            .any(|cause| failure::kind_of(cause) == Some(FailureKind::BadInput));
        Exit::of_kind(if bad_input {
            FailureKind::BadInput
        } else {
            FailureKind::Runtime
        })
    }
}

/// The error and its causes, `effect: cause: ...`, leaving out a cause that the
/// message before it already ends with (an error that quotes its source): what both
/// executables print on stderr before they exit.
pub fn causes(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in e.chain() {
        let said = cause.to_string();
        if text.ends_with(&said) {
            continue;
        }
        if !text.is_empty() {
            text.push_str(": ");
        }
        text.push_str(&said);
    }
    text
}

/// The command line as `C` reads it, or the code to exit with once clap has printed
/// why not: 2 for bad usage, 0 for `--help` and `--version`.
pub fn parse_args<C: clap::Parser>() -> Result<C, u8> {
    C::try_parse().map_err(|e| {
        let _ = e.print();
        if e.use_stderr() {
            Exit::BadInput as u8
        } else {
            0
        }
    })
}

/// An argument that clap accepted but that makes no sense (exit code 2).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct BadInput(pub String);

impl Failure for BadInput {
    fn kind(&self) -> FailureKind {
        FailureKind::BadInput
    }
}
formation_runtime::register_failure!(BadInput);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::out_dir::OutDirError;
    use crate::tls::TlsError;
    use formation_runtime::record::memory::MemoryError;
    use std::path::PathBuf;

    /// The exit of `e` as a command's error chain holds it (under a context), checked
    /// to be the one of the kind `e` says of itself.
    fn exit_of(e: impl Failure + Send + Sync + 'static) -> Exit {
        let said = Exit::of_kind(e.kind());
        let exit = Exit::for_error(&anyhow::Error::new(e).context("while running"));
        assert_eq!(exit, said);
        exit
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
        let wrong_file = TlsError::BadFile {
            path: PathBuf::from("alpha.pem"),
            why: "not of host \"alpha\"".into(),
        };
        assert_eq!(exit_of(wrong_file), Exit::BadInput);
        let unwritable = TlsError::Io {
            what: "writing ca.pem".into(),
            source: std::io::Error::other("disk on fire"),
        };
        assert_eq!(exit_of(unwritable), Exit::RuntimeFailure);
        // A type of another crate (formation-record), registered in its own file.
        let bad_row = formation_runtime::record::RunFileError::Invalid {
            path: PathBuf::from("inputs.csv"),
            line: 3,
            problem: "4 fields, expected 9".into(),
        };
        assert_eq!(exit_of(bad_row), Exit::BadInput);
    }

    #[test]
    fn runtime_kind_types_are_found_too_though_their_exit_is_the_default() {
        // A runtime failure exits 3 found or not: ask the registry itself.
        let not_finite = formation_runtime::record::NotFinite::Unwritable("x".into());
        assert_eq!(
            failure::kind_of(&not_finite),
            Some(FailureKind::Runtime),
            "NotFinite is registered"
        );
        let oom = MemoryError::OutOfMemory {
            what: "the trajectory",
            bytes: 1,
        };
        assert_eq!(failure::kind_of(&oom), Some(FailureKind::Runtime));
        assert_eq!(failure::kind_of(&std::io::Error::other("x")), None);
    }

    #[test]
    fn an_error_that_says_no_kind_is_a_runtime_failure_and_a_bad_input_cause_counts() {
        let plain = anyhow::Error::new(std::io::Error::other("disk on fire"));
        assert_eq!(Exit::for_error(&plain), Exit::RuntimeFailure);
        // A kind is found anywhere in the chain, not only at its head.
        #[derive(Debug, thiserror::Error)]
        #[error("launching")]
        struct Outer(#[source] BadInput);
        let wrapped = anyhow::Error::new(Outer(BadInput("x".into())));
        assert_eq!(Exit::for_error(&wrapped), Exit::BadInput);
    }
}
