//! Taking an output folder for one run: only a new or empty folder, or one that a
//! previous run of this program wrote (it holds the [`MARKER`] file); never two runs
//! at once (an advisory `flock` on the marker, held for the whole run, with the
//! holder's pid written in it); and the previous run's outputs removed before the
//! new run starts, so that a folder never mixes two runs' files.
//!
//! Refusals (exit code 2) change nothing in the folder.

use super::known::clear_previous_run;
use formation_runtime::failure::{Failure, FailureKind};
use rustix::fs::{FlockOperation, flock};
use std::fs::{File, OpenOptions};
use std::io::{self, Read, Seek, Write};
use std::os::unix::fs::{MetadataExt, OpenOptionsExt};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// The file that marks a folder as a run's output folder and that is locked while
/// the run goes on; it holds the pid of the process that runs (or last ran) there.
pub const MARKER: &str = ".formation-run";

/// Why an output folder cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum OutDirError {
    #[error("--out {}: not a directory", path.display())]
    NotADirectory { path: PathBuf },
    #[error(
        "--out {}: the folder is not empty ({}) and is not the output folder of a previous \
         formation run (it has no {MARKER}); choose an empty or new folder",
        path.display(),
        entries.join(", ")
    )]
    NotEmpty { path: PathBuf, entries: Vec<String> },
    #[error(
        "--out {}: another formation run (pid {}) is using this folder; wait for it to end \
         or choose another folder",
        path.display(),
        pid.map_or_else(|| "unknown".to_string(), |p| p.to_string())
    )]
    Busy { path: PathBuf, pid: Option<u32> },
    #[error("--out {}: {what}: {source}", path.display())]
    Io {
        path: PathBuf,
        what: &'static str,
        #[source]
        source: io::Error,
    },
    #[error("the output folder {} was removed or replaced during the run", path.display())]
    Gone { path: PathBuf },
    /// A run folder to read (`export`, `replay`) that is not there.
    #[error("{}: not a run's output folder (no such folder)", path.display())]
    NoRunFolder { path: PathBuf },
    /// A folder to write into as a run's (`export`) that no run of this program
    /// wrote: it has no marker.
    #[error(
        "{}: not a run's output folder (it has no {MARKER}): `export` writes only into the \
         folder of a `simulate` or `launch` run",
        path.display()
    )]
    NotARun { path: PathBuf },
    /// A marker that is not a regular file (a FIFO, a device, a folder).
    #[error("{}: the marker {MARKER} is not a regular file", path.display())]
    MarkerNotAFile { path: PathBuf },
}

impl OutDirError {
    /// Whether this is the user's choice of folder (exit code 2) rather than a
    /// failure of the machine (3).
    pub fn is_bad_input(&self) -> bool {
        self.kind() == FailureKind::BadInput
    }
}

impl Failure for OutDirError {
    fn kind(&self) -> FailureKind {
        match self {
            OutDirError::NotADirectory { .. }
            | OutDirError::NotEmpty { .. }
            | OutDirError::Busy { .. }
            | OutDirError::NoRunFolder { .. }
            | OutDirError::NotARun { .. }
            | OutDirError::MarkerNotAFile { .. } => FailureKind::BadInput,
            OutDirError::Io { .. } | OutDirError::Gone { .. } => FailureKind::Runtime,
        }
    }
}
formation_runtime::register_failure!(OutDirError);

/// An output folder held by this run: locked until dropped.
#[derive(Debug)]
pub struct OutDir {
    path: PathBuf,
    /// The locked marker (opened close-on-exec: agents never hold the lock).
    lock: File,
}

impl OutDir {
    /// Takes `path` for a run (created if missing): see the module documentation.
    pub fn claim(path: &Path) -> Result<OutDir, OutDirError> {
        let io = |what| {
            move |source| OutDirError::Io {
                path: path.to_path_buf(),
                what,
                source,
            }
        };
        match std::fs::metadata(path) {
            Ok(m) if !m.is_dir() => {
                return Err(OutDirError::NotADirectory {
                    path: path.to_path_buf(),
                });
            }
            Ok(_) => {}
            Err(e) if e.kind() == io::ErrorKind::NotFound => {
                std::fs::create_dir_all(path).map_err(io("cannot create the folder"))?;
            }
            Err(e) => return Err(io("cannot inspect the folder")(e)),
        }
        let marker = path.join(MARKER);
        let mut lock = match open_marker(&marker, false) {
            Ok(file) => file,
            // A run that started at the same instant may have made it meanwhile: then
            // the folder is a run's, and the lock decides.
            Err(e) if e.kind() == io::ErrorKind::NotFound => match refuse_foreign(path) {
                Ok(()) => {
                    open_marker(&marker, true).map_err(io("cannot create the marker file"))?
                }
                Err(refused) => open_marker(&marker, false).map_err(|_| refused)?,
            },
            // O_NOFOLLOW: a marker that is a symbolic link is not this program's.
            Err(e) if e.raw_os_error() == Some(libc::ELOOP) => {
                return Err(OutDirError::MarkerNotAFile {
                    path: path.to_path_buf(),
                });
            }
            Err(e) => return Err(io("cannot open the marker file")(e)),
        };
        regular_marker(&lock, path)?;
        if let Err(e) = flock(&lock, FlockOperation::NonBlockingLockExclusive) {
            if e == rustix::io::Errno::WOULDBLOCK {
                return Err(OutDirError::Busy {
                    path: path.to_path_buf(),
                    pid: holder(&mut lock),
                });
            }
            return Err(io("cannot lock the marker file")(e.into()));
        }
        let pid = format!("{}\n", std::process::id());
        lock.set_len(0)
            .and_then(|()| lock.rewind())
            .and_then(|()| lock.write_all(pid.as_bytes()))
            .map_err(io("cannot write the marker file"))?;
        clear_previous_run(path).map_err(io("cannot clear the previous run"))?;
        Ok(OutDir {
            path: path.to_path_buf(),
            lock,
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// An error if the folder was removed (or replaced by another) since it was
    /// claimed: the run's outputs cannot be where they were meant to be.
    pub fn still_there(&self) -> Result<(), OutDirError> {
        let ours = self.lock.metadata().map(|m| (m.dev(), m.ino()));
        let now = std::fs::metadata(self.path.join(MARKER)).map(|m| (m.dev(), m.ino()));
        match (ours, now) {
            (Ok(a), Ok(b)) if a == b => Ok(()),
            _ => Err(OutDirError::Gone {
                path: self.path.clone(),
            }),
        }
    }
}

/// A previous run's folder held for reading its outputs (`formation export`): a
/// shared lock on its marker, so that no run starts there meanwhile.
#[derive(Debug)]
pub struct ReadLock {
    _lock: File,
}

impl ReadLock {
    /// Holds the run folder `path` to write into it (`export`): as [`ReadLock::hold`],
    /// and refused without a marker ([`OutDirError::NotARun`], exit code 2): a folder
    /// that no run of this program wrote is never written into.
    pub fn hold_run(path: &Path) -> Result<ReadLock, OutDirError> {
        ReadLock::hold(path)?.ok_or_else(|| OutDirError::NotARun {
            path: path.to_path_buf(),
        })
    }

    /// Holds `path` for reading: refused while a run goes on there ([`OutDirError::Busy`],
    /// exit code 2) and if it is not a folder ([`OutDirError::NoRunFolder`]). A folder
    /// without a marker (outputs copied elsewhere) is read without a lock (`None`).
    pub fn hold(path: &Path) -> Result<Option<ReadLock>, OutDirError> {
        if !path.is_dir() {
            return Err(OutDirError::NoRunFolder {
                path: path.to_path_buf(),
            });
        }
        let mut lock = match open_marker(&path.join(MARKER), false) {
            Ok(file) => file,
            Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(None),
            // O_NOFOLLOW: a marker that is a symbolic link is not this program's.
            Err(e) if e.raw_os_error() == Some(libc::ELOOP) => {
                return Err(OutDirError::MarkerNotAFile {
                    path: path.to_path_buf(),
                });
            }
            Err(source) => {
                return Err(OutDirError::Io {
                    path: path.to_path_buf(),
                    what: "cannot open the marker file",
                    source,
                });
            }
        };
        regular_marker(&lock, path)?;
        match flock(&lock, FlockOperation::NonBlockingLockShared) {
            Ok(()) => Ok(Some(ReadLock { _lock: lock })),
            Err(e) if e == rustix::io::Errno::WOULDBLOCK => Err(OutDirError::Busy {
                path: path.to_path_buf(),
                pid: holder(&mut lock),
            }),
            Err(e) => Err(OutDirError::Io {
                path: path.to_path_buf(),
                what: "cannot lock the marker file",
                source: e.into(),
            }),
        }
    }
}

fn open_marker(path: &Path, create: bool) -> io::Result<File> {
    OpenOptions::new()
        .read(true)
        .write(true)
        .create(create)
        .mode(0o600)
        // std opens every file close-on-exec already; said here because it matters:
        // an agent that inherited the descriptor would hold the lock after we exit.
        // Never through a symbolic link: the pid is written into the marker. Never
        // waiting on a FIFO put in its place (refused by `regular_marker`).
        .custom_flags(libc::O_CLOEXEC | libc::O_NOFOLLOW | libc::O_NONBLOCK)
        .open(path)
}

/// Refuses a marker that is not a regular file (its pid could not be read or written).
fn regular_marker(marker: &File, dir: &Path) -> Result<(), OutDirError> {
    match marker.metadata() {
        Ok(m) if m.is_file() => Ok(()),
        Ok(_) => Err(OutDirError::MarkerNotAFile {
            path: dir.to_path_buf(),
        }),
        Err(source) => Err(OutDirError::Io {
            path: dir.to_path_buf(),
            what: "cannot inspect the marker file",
            source,
        }),
    }
}

/// Refuses a folder that holds anything (it has no marker, so it is not ours).
fn refuse_foreign(path: &Path) -> Result<(), OutDirError> {
    let listing = std::fs::read_dir(path).map_err(|source| OutDirError::Io {
        path: path.to_path_buf(),
        what: "cannot list the folder",
        source,
    })?;
    let mut entries: Vec<String> = listing
        .filter_map(Result::ok)
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    if entries.is_empty() {
        return Ok(());
    }
    entries.sort();
    let more = entries.len().saturating_sub(3);
    entries.truncate(3);
    if more > 0 {
        entries.push(format!("and {more} more"));
    }
    Err(OutDirError::NotEmpty {
        path: path.to_path_buf(),
        entries,
    })
}

/// The most of a marker read for its pid (a pid and its newline are at most 11 bytes).
const MARKER_BYTES: u64 = 64;

/// The pid written in a locked marker (the holder may still be writing it).
fn holder(lock: &mut File) -> Option<u32> {
    for _ in 0..50 {
        let mut text = String::new();
        if lock.rewind().is_ok()
            && (&mut *lock)
                .take(MARKER_BYTES)
                .read_to_string(&mut text)
                .is_ok()
        {
            if let Ok(pid) = text.trim().parse() {
                return Some(pid);
            }
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_folder_in_use_cannot_be_read_and_one_being_read_cannot_be_claimed() {
        let dir = tempfile::tempdir().expect("temp dir");
        let out = dir.path().join("run");
        assert!(ReadLock::hold(dir.path()).expect("no marker").is_none());
        assert!(matches!(
            ReadLock::hold(&out),
            Err(OutDirError::NoRunFolder { .. })
        ));
        let held = OutDir::claim(&out).expect("a new folder");
        assert!(matches!(
            ReadLock::hold(&out),
            Err(OutDirError::Busy { pid: Some(_), .. })
        ));
        drop(held);
        let reading = ReadLock::hold(&out).expect("free").expect("a run's folder");
        assert!(matches!(OutDir::claim(&out), Err(OutDirError::Busy { .. })));
        drop(reading);
        drop(OutDir::claim(&out).expect("free again"));
    }

    #[test]
    fn only_a_folder_with_a_regular_marker_is_held_as_a_run_to_write_into() {
        let dir = tempfile::tempdir().expect("temp dir");
        let e = ReadLock::hold_run(dir.path()).expect_err("no marker");
        assert!(matches!(e, OutDirError::NotARun { .. }), "{e}");
        assert!(e.is_bad_input());
        assert!(e.to_string().contains("it has no .formation-run"), "{e}");
        let out = dir.path().join("run");
        drop(OutDir::claim(&out).expect("a new folder"));
        drop(ReadLock::hold_run(&out).expect("a run's folder"));
        // A marker that is a FIFO is refused, without waiting for a writer.
        std::fs::remove_file(out.join(MARKER)).expect("remove");
        let made = std::process::Command::new("mkfifo")
            .arg(out.join(MARKER))
            .status()
            .expect("mkfifo");
        assert!(made.success());
        let e = ReadLock::hold_run(&out).expect_err("a FIFO marker");
        assert!(matches!(e, OutDirError::MarkerNotAFile { .. }), "{e}");
        let e = OutDir::claim(&out).expect_err("a FIFO marker");
        assert!(matches!(e, OutDirError::MarkerNotAFile { .. }), "{e}");
        // A marker that is a symbolic link is not this program's.
        std::fs::remove_file(out.join(MARKER)).expect("remove");
        std::os::unix::fs::symlink("/dev/null", out.join(MARKER)).expect("symlink");
        let e = ReadLock::hold(&out).expect_err("a linked marker");
        assert!(matches!(e, OutDirError::MarkerNotAFile { .. }), "{e}");
        let e = OutDir::claim(&out).expect_err("a linked marker");
        assert!(matches!(e, OutDirError::MarkerNotAFile { .. }), "{e}");
    }

    #[test]
    fn a_claimed_folder_is_busy_until_released_then_reusable() {
        let dir = tempfile::tempdir().expect("temp dir");
        let out = dir.path().join("run");
        let held = OutDir::claim(&out).expect("a new folder");
        let marker = std::fs::read_to_string(out.join(MARKER)).expect("marker");
        assert_eq!(marker.trim(), std::process::id().to_string());
        std::fs::write(out.join("report.json"), "{}").expect("an output");
        // flock belongs to the open file: a second claim conflicts even in this process.
        match OutDir::claim(&out) {
            Err(OutDirError::Busy { pid, .. }) => assert_eq!(pid, Some(std::process::id())),
            other => panic!("expected Busy, got {other:?}"),
        }
        assert!(
            out.join("report.json").exists(),
            "a refused claim changes nothing"
        );
        held.still_there().expect("still there");
        drop(held);
        let again = OutDir::claim(&out).expect("free again");
        assert!(
            !out.join("report.json").exists(),
            "the previous run's outputs are cleared"
        );
        drop(again);
    }

    #[test]
    fn a_foreign_folder_is_refused_unchanged_and_a_removed_one_noticed() {
        let dir = tempfile::tempdir().expect("temp dir");
        std::fs::write(dir.path().join("thesis.tex"), "x").expect("a file");
        let e = OutDir::claim(dir.path()).expect_err("not ours");
        assert!(e.is_bad_input(), "{e}");
        assert!(e.to_string().contains("thesis.tex"), "{e}");
        assert!(!dir.path().join(MARKER).exists());
        let out = dir.path().join("run");
        let held = OutDir::claim(&out).expect("a new folder");
        std::fs::remove_dir_all(&out).expect("removing it");
        assert!(matches!(held.still_there(), Err(OutDirError::Gone { .. })));
    }
}
