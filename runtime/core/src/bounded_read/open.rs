//! Opening a file to read back: regular files only, looked up before they are opened
//! (a device is never opened, a FIFO never waited on) and checked again on the open
//! descriptor, with the size `fstat` gives checked against the file's bound.

use super::{Bound, ReadError};
use std::fs::{File, FileType, OpenOptions};
use std::io;
use std::os::unix::fs::{FileTypeExt, OpenOptionsExt};
use std::path::Path;

/// An open regular file and its size when opened.
pub(super) struct Opened {
    pub file: File,
    pub size: u64,
}

/// Opens the regular file at `path` (ordinary symbolic links followed), refusing
/// anything else and a size over `bound`.
pub(super) fn open(path: &Path, bound: &Bound) -> Result<Opened, ReadError> {
    let looked_up = std::fs::metadata(path).map_err(|e| failed(path, bound, e))?;
    regular(path, bound, looked_up.file_type())?;
    // O_NONBLOCK: what was a regular file a moment ago may be a FIFO by now, and an
    // open of a FIFO without a writer would wait for one.
    let file = OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)
        .map_err(|e| failed(path, bound, e))?;
    let opened = file.metadata().map_err(|e| failed(path, bound, e))?;
    regular(path, bound, opened.file_type())?;
    let size = opened.len();
    if size > bound.max_bytes {
        return Err(ReadError::TooLarge {
            path: path.to_path_buf(),
            what: bound.what,
            size,
            limit: bound.max_bytes,
        });
    }
    Ok(Opened { file, size })
}

/// The error of a failed look-up, open or read of `path`.
pub(super) fn failed(path: &Path, bound: &Bound, source: io::Error) -> ReadError {
    if source.raw_os_error() == Some(libc::ELOOP) {
        ReadError::SymlinkLoop {
            path: path.to_path_buf(),
            what: bound.what,
        }
    } else {
        ReadError::Unreadable {
            path: path.to_path_buf(),
            what: bound.what,
            source,
        }
    }
}

fn regular(path: &Path, bound: &Bound, kind: FileType) -> Result<(), ReadError> {
    if kind.is_file() {
        return Ok(());
    }
    Err(ReadError::NotAFile {
        path: path.to_path_buf(),
        what: bound.what,
        kind: describe(kind),
    })
}

fn describe(kind: FileType) -> &'static str {
    if kind.is_dir() {
        "a directory"
    } else if kind.is_fifo() {
        "a FIFO"
    } else if kind.is_socket() {
        "a socket"
    } else if kind.is_char_device() {
        "a character device"
    } else if kind.is_block_device() {
        "a block device"
    } else {
        "not a regular file"
    }
}
