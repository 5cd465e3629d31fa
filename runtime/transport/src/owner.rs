//! Which process owns a run, and which runs this user has on this machine.
//!
//! Every run of a user lives under the user's own base folder
//! ([`base_dir`](super::base_dir), mode 0700, checked to be the user's). The launcher
//! holds an advisory lock (`flock`) on `<base>/<run id>.owner` for its whole life:
//! a run is alive exactly while that lock is held, whatever PID namespace the
//! launcher lives in (a container sharing `/dev/shm` sees the same lock). The file
//! also says the launcher's pid and start time, for people, and (second line, once
//! the launcher knows it) the run's output folder, for tools that look for the
//! user's live runs (`formation top`).

use super::namespace::{SHM_DIR, base_dir};
use super::{RunNamespace, TransportError};
use rustix::fs::FlockOperation;
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::os::unix::fs::{MetadataExt, OpenOptionsExt};
use std::path::{Path, PathBuf};

/// The launcher's hold on its run: the locked owner record. Dropping it (or the
/// launcher's death) ends the run's claim.
#[derive(Debug)]
pub struct OwnerLock {
    file: File,
    path: PathBuf,
}

impl OwnerLock {
    /// Records the run's output folder (absolute) as the record's second line. A
    /// folder whose path is not UTF-8 or holds a line break is not recorded (tools
    /// then need to be told the folder).
    pub fn record_folder(&mut self, folder: &Path) -> Result<(), TransportError> {
        let Some(text) = folder.to_str().filter(|t| !t.contains('\n')) else {
            return Ok(());
        };
        writeln!(self.file, "{text}").map_err(|e| TransportError::Claim {
            run: self
                .path
                .file_stem()
                .map_or_else(String::new, |s| s.to_string_lossy().into_owned()),
            path: self.path.clone(),
            source: e,
        })
    }
}

/// Whether a run's launcher lives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Liveness {
    /// Its owner record is locked.
    Alive,
    /// It has an owner record nobody holds.
    Dead,
    /// It has no owner record (files of a run that never claimed one or already
    /// released it).
    NoOwner,
}

/// An entry that `clean` leaves alone and reports: not a regular file or folder,
/// a symbolic link, an unreadable or unparsable owner record, a base folder that
/// is not the user's own.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Oddity {
    pub path: PathBuf,
    pub why: String,
}

/// A run found on this machine: its namespace, or a reason to leave it alone.
pub type Candidate = Result<RunNamespace, Oddity>;

fn owner_file(run_id: &str) -> PathBuf {
    base_dir().join(format!("{run_id}.owner"))
}

/// A claim being made: the locked record before it is renamed into place.
fn claim_file(run_id: &str) -> PathBuf {
    base_dir().join(format!("{run_id}.claim"))
}

/// The kernel's start time of `pid` (field 22 of /proc/<pid>/stat), if it lives.
fn start_time(pid: u32) -> Option<u64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The command name (field 2) may hold spaces; fields after it follow the last ')'.
    let after = stat.rsplit_once(')')?.1;
    after.split_whitespace().nth(19)?.parse().ok()
}

fn me() -> u32 {
    rustix::process::geteuid().as_raw()
}

/// Why `path` cannot serve as this user's base folder, if it cannot: it must be a
/// real folder (not a symbolic link), owned by the caller, with no access for
/// group or others.
pub fn base_dir_problem(path: &Path) -> Option<String> {
    let meta = match path.symlink_metadata() {
        Ok(meta) => meta,
        Err(e) => return Some(format!("cannot inspect it: {e}")),
    };
    if meta.file_type().is_symlink() {
        return Some("it is a symbolic link".into());
    }
    if !meta.is_dir() {
        return Some("it is not a folder".into());
    }
    if meta.uid() != me() {
        return Some(format!(
            "it belongs to uid {}, not to you (uid {}); someone else created it",
            meta.uid(),
            me()
        ));
    }
    let mode = meta.mode() & 0o777;
    if mode & 0o077 != 0 {
        return Some(format!(
            "it has mode {mode:04o}: other users could enter it (it must be 0700)"
        ));
    }
    None
}

/// Creates this user's base folder (mode 0700) if needed and checks it.
pub fn ensure_base_dir() -> Result<PathBuf, TransportError> {
    let base = base_dir();
    match rustix::fs::mkdir(&base, rustix::fs::Mode::RWXU) {
        Ok(()) => {}
        Err(rustix::io::Errno::EXIST) => {}
        Err(e) => {
            return Err(TransportError::UnsafeBase {
                path: base,
                reason: format!("cannot create it: {e}"),
            });
        }
    }
    match base_dir_problem(&base) {
        None => Ok(base),
        Some(reason) => Err(TransportError::UnsafeBase { path: base, reason }),
    }
}

fn lock_error(run: &str, path: &Path, source: std::io::Error) -> TransportError {
    TransportError::Claim {
        run: run.to_string(),
        path: path.to_path_buf(),
        source,
    }
}

/// Opens a file of this user's without following a symbolic link.
fn open_own(path: &Path) -> Result<File, String> {
    let file = OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NOFOLLOW)
        .open(path)
        .map_err(|e| format!("cannot open it: {e}"))?;
    let meta = file
        .metadata()
        .map_err(|e| format!("cannot inspect it: {e}"))?;
    if !meta.is_file() {
        return Err("it is not a regular file".into());
    }
    if meta.uid() != me() {
        return Err(format!("it belongs to uid {}", meta.uid()));
    }
    Ok(file)
}

impl RunNamespace {
    /// Records this process as the run's owner and holds the record's lock until the
    /// returned [`OwnerLock`] is released. The record is locked under a temporary
    /// name and renamed into place, so no other process ever sees it unlocked.
    pub fn claim(&self) -> Result<OwnerLock, TransportError> {
        let pid = std::process::id();
        let started = start_time(pid).unwrap_or(0);
        let (claim, owner) = (claim_file(self.id()), owner_file(self.id()));
        let attempt = || -> Result<File, std::io::Error> {
            let mut file = OpenOptions::new()
                .write(true)
                .create_new(true)
                .mode(0o600)
                .custom_flags(libc::O_NOFOLLOW | libc::O_CLOEXEC)
                .open(&claim)?;
            rustix::fs::flock(&file, FlockOperation::NonBlockingLockExclusive)?;
            writeln!(file, "{pid} {started}")?;
            std::fs::rename(&claim, &owner)?;
            Ok(file)
        };
        let mut last = None;
        // Another run's release may remove the (then empty) base folder in between.
        for _ in 0..3 {
            ensure_base_dir()?;
            match attempt() {
                Ok(file) => {
                    return Ok(OwnerLock { file, path: owner });
                }
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => last = Some(e),
                Err(e) => {
                    let _ = std::fs::remove_file(&claim);
                    return Err(lock_error(self.id(), &owner, e));
                }
            }
        }
        let e = last.unwrap_or_else(|| std::io::Error::other("base folder vanished"));
        Err(lock_error(self.id(), &owner, e))
    }

    /// Ends the claim (after the run's files are wiped): removes the record while
    /// still holding its lock, then the base folder if no other run uses it.
    pub fn release(&self, lock: OwnerLock) {
        let _ = std::fs::remove_file(&lock.path);
        drop(lock);
        let _ = std::fs::remove_dir(base_dir());
    }

    /// Whether the run's launcher lives: its owner (or claim) record is locked.
    /// A record that is not this user's regular file, or whose content is not a
    /// launcher's, is an [`Oddity`].
    pub fn liveness(&self) -> Result<Liveness, Oddity> {
        let mut seen = false;
        for path in [owner_file(self.id()), claim_file(self.id())] {
            if path.symlink_metadata().is_err() {
                continue;
            }
            seen = true;
            let odd = |why: String| Oddity {
                path: path.clone(),
                why,
            };
            let file = open_own(&path).map_err(odd)?;
            match rustix::fs::flock(&file, FlockOperation::NonBlockingLockExclusive) {
                Ok(()) => {}
                Err(rustix::io::Errno::WOULDBLOCK) => return Ok(Liveness::Alive),
                Err(e) => return Err(odd(format!("cannot test its lock: {e}"))),
            }
            let text = std::fs::read_to_string(&path).unwrap_or_default();
            // The first line is `pid start`; a second one, the folder, may follow.
            let first = text.lines().next().unwrap_or_default();
            let words: Vec<Option<u64>> =
                first.split_whitespace().map(|w| w.parse().ok()).collect();
            let parsed = words.len() == 2 && words.iter().all(Option::is_some);
            // An empty claim is a launcher that died while claiming.
            let dead_claim = text.is_empty() && path.extension().is_some_and(|e| e == "claim");
            if !(parsed || dead_claim) {
                return Err(odd(format!("not an owner record: {:?}", text.trim())));
            }
        }
        Ok(if seen {
            Liveness::Dead
        } else {
            Liveness::NoOwner
        })
    }

    /// The run's output folder as its owner record says it, and when the record was
    /// last written (the launcher writes it at its start): `None` without a record or
    /// a folder in it.
    pub fn recorded_folder(&self) -> Option<(PathBuf, std::time::SystemTime)> {
        let path = owner_file(self.id());
        let file = open_own(&path).ok()?;
        let written = file.metadata().ok()?.modified().ok()?;
        let text = std::io::read_to_string(file).ok()?;
        let folder = text.lines().nth(1).filter(|l| !l.is_empty())?;
        Some((PathBuf::from(folder), written))
    }

    /// Removes the dead run's owner and claim records; what could not be removed.
    pub fn remove_records(&self) -> Vec<Oddity> {
        [owner_file(self.id()), claim_file(self.id())]
            .into_iter()
            .filter_map(|path| match std::fs::remove_file(&path) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => Some(Oddity {
                    path,
                    why: format!("cannot remove it: {e}"),
                }),
                _ => None,
            })
            .collect()
    }
}

/// Every run of this user that has anything on this machine (records and folders in
/// the base folder, this user's `fm<id>_` files in /dev/shm), and every entry that
/// is left alone, with the reason. Other users' files are not looked at.
pub fn runs_of_this_user() -> Vec<Candidate> {
    let mut ids: Vec<String> = Vec::new();
    let mut odd: Vec<Oddity> = Vec::new();
    let base = base_dir();
    if base.symlink_metadata().is_ok() {
        match base_dir_problem(&base) {
            Some(why) => odd.push(Oddity {
                path: base.clone(),
                why,
            }),
            None => scan_base(&base, &mut ids, &mut odd),
        }
    }
    scan_shm(&mut ids, &mut odd);
    ids.sort();
    ids.dedup();
    let mut found: Vec<Candidate> = ids
        .iter()
        .filter_map(|id| RunNamespace::new(id).ok())
        .map(Ok)
        .collect();
    found.extend(odd.into_iter().map(Err));
    found
}

fn scan_base(base: &Path, ids: &mut Vec<String>, odd: &mut Vec<Oddity>) {
    let Ok(entries) = std::fs::read_dir(base) else {
        return;
    };
    for e in entries.filter_map(Result::ok) {
        let path = e.path();
        let name = e.file_name().to_string_lossy().to_string();
        let Ok(meta) = path.symlink_metadata() else {
            continue;
        };
        let (id, want_dir) = match name
            .strip_suffix(".owner")
            .or_else(|| name.strip_suffix(".claim"))
        {
            Some(id) => (id, false),
            None => (name.as_str(), true),
        };
        let why = if RunNamespace::new(id).is_err() {
            Some("not a run of formation".to_string())
        } else if meta.file_type().is_symlink() {
            Some("it is a symbolic link".to_string())
        } else if meta.uid() != me() {
            Some(format!("it belongs to uid {}", meta.uid()))
        } else if want_dir && !meta.is_dir() {
            Some("a run's folder that is not a folder".to_string())
        } else if !want_dir && !meta.is_file() {
            Some("an owner record that is not a regular file".to_string())
        } else {
            None
        };
        match why {
            Some(why) => odd.push(Oddity { path, why }),
            None => ids.push(id.to_string()),
        }
    }
}

fn scan_shm(ids: &mut Vec<String>, odd: &mut Vec<Oddity>) {
    let Ok(entries) = std::fs::read_dir(SHM_DIR) else {
        return;
    };
    for e in entries.filter_map(Result::ok) {
        let name = e.file_name().to_string_lossy().to_string();
        let Some(id) = name
            .strip_prefix("fm")
            .and_then(|rest| rest.split_once('_'))
            .map(|(id, _)| id)
            .filter(|id| RunNamespace::new(id).is_ok())
        else {
            continue;
        };
        let path = e.path();
        let Ok(meta) = path.symlink_metadata() else {
            continue;
        };
        // Other users' files are theirs: not even looked at.
        if meta.uid() != me() {
            continue;
        }
        if !meta.file_type().is_file() {
            odd.push(Oddity {
                path,
                why: "named like a run's shared memory but not a regular file".into(),
            });
            continue;
        }
        ids.push(id.to_string());
    }
}
