//! Finding and removing a run's files in /dev/shm and in its iceoryx2 root path.
//! Only this user's regular files are touched, no symbolic link is followed, and one
//! file that cannot be removed never stops the removal of the others.

use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};

use super::TransportError;
use super::namespace::SHM_DIR;
use super::owner::Oddity;

/// What a wipe removed and what it could not.
#[derive(Debug, Default)]
pub struct Wiped {
    pub removed: usize,
    pub failed: Vec<Oddity>,
}

/// `/dev/shm/<prefix>*` (this user's regular files), then the root path and
/// everything below it (without following links).
pub(crate) fn leftovers(prefix: &str, root: &Path) -> Vec<PathBuf> {
    let mut found = shm_files(prefix);
    if let Ok(meta) = root.symlink_metadata() {
        found.push(root.to_path_buf());
        if meta.is_dir() {
            walk(root, &mut found);
        }
    }
    found
}

pub(crate) fn wipe(prefix: &str, root: &Path) -> Wiped {
    let mut done = Wiped::default();
    let mut fail = |path: PathBuf, e: std::io::Error| {
        done.failed.push(Oddity {
            path,
            why: format!("cannot remove it: {e}"),
        })
    };
    let mut removed = 0;
    for path in shm_files(prefix) {
        match std::fs::remove_file(&path) {
            Ok(()) => removed += 1,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => fail(path, e),
        }
    }
    match root.symlink_metadata() {
        Ok(meta) if meta.is_dir() => {
            let mut below = Vec::new();
            walk(root, &mut below);
            // remove_dir_all does not follow symbolic links inside the tree.
            match std::fs::remove_dir_all(root) {
                Ok(()) => removed += below.len() + 1,
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(e) => fail(root.to_path_buf(), e),
            }
        }
        Ok(_) => done.failed.push(Oddity {
            path: root.to_path_buf(),
            why: "a run's folder that is not a folder: left alone".into(),
        }),
        Err(_) => {}
    }
    done.removed = removed;
    done
}

/// The first failure of a wipe as an error, or the number of entries removed.
pub(crate) fn wiped_or_error(done: Wiped) -> Result<usize, TransportError> {
    match done.failed.into_iter().next() {
        None => Ok(done.removed),
        Some(odd) => Err(TransportError::Wipe {
            source: std::io::Error::other(odd.why),
            path: odd.path,
        }),
    }
}

/// This user's regular files in /dev/shm whose names start with `prefix`.
pub(crate) fn shm_files(prefix: &str) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(SHM_DIR) else {
        return Vec::new();
    };
    let me = rustix::process::geteuid().as_raw();
    let mut found: Vec<PathBuf> = entries
        .filter_map(Result::ok)
        .filter(|e| e.file_name().to_string_lossy().starts_with(prefix))
        .map(|e| e.path())
        .filter(|p| {
            p.symlink_metadata()
                .is_ok_and(|m| m.file_type().is_file() && m.uid() == me)
        })
        .collect();
    found.sort();
    found
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut paths: Vec<PathBuf> = entries.filter_map(Result::ok).map(|e| e.path()).collect();
    paths.sort();
    for path in paths {
        let is_dir = path.symlink_metadata().map(|m| m.is_dir()).unwrap_or(false);
        out.push(path.clone());
        if is_dir {
            walk(&path, out);
        }
    }
}
