//! Why a file could not be read back: its place and the problem.

use crate::failure::{Failure, FailureKind};
use std::io;
use std::path::PathBuf;

/// A file that could not be read (see the [module](super) for each refusal). Every
/// variant names the file; all are bad input but [`ReadError::OutOfMemory`].
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// Missing, not permitted, or an error of the file system.
    #[error("{}: cannot read {what}: {source}", path.display())]
    Unreadable {
        path: PathBuf,
        what: &'static str,
        source: io::Error,
    },
    /// Symbolic links that lead back to themselves (ELOOP).
    #[error(
        "{}: a loop of symbolic links (or too many in a row); {what} must be a regular file",
        path.display()
    )]
    SymlinkLoop { path: PathBuf, what: &'static str },
    /// A directory, FIFO, socket or device: refused before anything is read.
    #[error("{}: not a regular file ({kind}); {what} must be a regular file", path.display())]
    NotAFile {
        path: PathBuf,
        what: &'static str,
        kind: &'static str,
    },
    /// Larger than its kind's bound, as `fstat` tells.
    #[error(
        "{}: {size} bytes, larger than the limit of {limit} bytes for {what}",
        path.display()
    )]
    TooLarge {
        path: PathBuf,
        what: &'static str,
        size: u64,
        limit: u64,
    },
    /// More bytes than its bound came while it was read (a file that grows, or whose
    /// size says nothing).
    #[error(
        "{}: more than the limit of {limit} bytes for {what} (the file grew while it was read)",
        path.display()
    )]
    Grew {
        path: PathBuf,
        what: &'static str,
        limit: u64,
    },
    /// A line of a CSV longer than its bound.
    #[error(
        "{}:{line}: a line longer than the limit of {limit} bytes for a line of {what}",
        path.display()
    )]
    LineTooLong {
        path: PathBuf,
        what: &'static str,
        line: u64,
        limit: usize,
    },
    /// Text that is not UTF-8 (`line` 0: somewhere in a file read whole).
    #[error("{}{}: {what} is not valid UTF-8 text", path.display(), at_line(*line))]
    NotUtf8 {
        path: PathBuf,
        what: &'static str,
        line: u64,
    },
    /// The memory to hold it could not be had.
    #[error("{}: cannot allocate {bytes} bytes to read {what}", path.display())]
    OutOfMemory {
        path: PathBuf,
        what: &'static str,
        bytes: u64,
    },
}

fn at_line(line: u64) -> String {
    if line == 0 {
        String::new()
    } else {
        format!(":{line}")
    }
}

impl ReadError {
    /// The file the error is about.
    pub fn path(&self) -> &std::path::Path {
        match self {
            ReadError::Unreadable { path, .. }
            | ReadError::SymlinkLoop { path, .. }
            | ReadError::NotAFile { path, .. }
            | ReadError::TooLarge { path, .. }
            | ReadError::Grew { path, .. }
            | ReadError::LineTooLong { path, .. }
            | ReadError::NotUtf8 { path, .. }
            | ReadError::OutOfMemory { path, .. } => path,
        }
    }
}

impl Failure for ReadError {
    fn kind(&self) -> FailureKind {
        match self {
            ReadError::Unreadable { .. }
            | ReadError::SymlinkLoop { .. }
            | ReadError::NotAFile { .. }
            | ReadError::TooLarge { .. }
            | ReadError::Grew { .. }
            | ReadError::LineTooLong { .. }
            | ReadError::NotUtf8 { .. } => FailureKind::BadInput,
            ReadError::OutOfMemory { .. } => FailureKind::Runtime,
        }
    }
}
crate::register_failure!(ReadError);
