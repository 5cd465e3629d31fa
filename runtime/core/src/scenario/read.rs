//! Reading a scenario file's bytes, bounded: only regular files, and at most
//! [`MAX_SCENARIO_BYTES`], whatever the file's metadata claims.
//!
//! The file is opened with `O_NONBLOCK` so that a FIFO without a writer cannot block
//! the open; its type is then checked on the open descriptor (no race with a file
//! swapped in between), and the read is capped with [`Read::take`] so that a file
//! that grows, or lies about its size (`/proc`, devices), cannot exhaust memory.

use super::error::ScenarioError;
use std::fs::{File, OpenOptions};
use std::io::Read;
use std::os::unix::fs::{FileTypeExt, OpenOptionsExt};
use std::path::Path;

/// The largest scenario file accepted: 16 MiB (a generated 10,000-vehicle scenario is
/// about 1.6 MB).
pub const MAX_SCENARIO_BYTES: u64 = 16 * 1024 * 1024;

/// The bytes of the regular file at `path`, refused when over [`MAX_SCENARIO_BYTES`].
pub fn read_bounded(path: &Path) -> Result<Vec<u8>, ScenarioError> {
    read_at_most(path, MAX_SCENARIO_BYTES)
}

fn read_at_most(path: &Path, limit: u64) -> Result<Vec<u8>, ScenarioError> {
    let unreadable = |source| ScenarioError::Unreadable {
        path: path.to_path_buf(),
        source,
    };
    let file = OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)
        .map_err(unreadable)?;
    let kind = file.metadata().map_err(unreadable)?.file_type();
    if !kind.is_file() {
        return Err(ScenarioError::NotAFile {
            path: path.to_path_buf(),
            kind: describe(kind),
        });
    }
    let mut bytes = Vec::new();
    take(file, limit)
        .read_to_end(&mut bytes)
        .map_err(unreadable)?;
    if bytes.len() as u64 > limit {
        return Err(ScenarioError::TooLarge {
            path: path.to_path_buf(),
            limit,
        });
    }
    Ok(bytes)
}

/// One byte more than the limit, so that a file over it is told from one at it.
fn take(file: File, limit: u64) -> std::io::Take<File> {
    file.take(limit.saturating_add(1))
}

fn describe(kind: std::fs::FileType) -> &'static str {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_at_the_limit_is_read_and_one_byte_more_is_refused() {
        let path = std::env::temp_dir().join(format!("formation-read-{}.toml", std::process::id()));
        std::fs::write(&path, b"0123456789").expect("write");
        let at = read_at_most(&path, 10).map(|b| b.len());
        let over = read_at_most(&path, 9);
        let _ = std::fs::remove_file(&path);
        assert_eq!(at.expect("at the limit"), 10);
        let e = over.expect_err("over the limit");
        assert!(matches!(e, ScenarioError::TooLarge { limit: 9, .. }), "{e}");
        assert!(e.to_string().contains("formation-read-"), "{e}");
    }

    #[test]
    fn devices_and_directories_are_refused_by_type() {
        let e = read_bounded(Path::new("/dev/zero")).expect_err("/dev/zero");
        assert!(e.to_string().contains("a character device"), "{e}");
        let e = read_bounded(&std::env::temp_dir()).expect_err("a directory");
        assert!(e.to_string().contains("a directory"), "{e}");
    }
}
