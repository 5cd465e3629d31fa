//! Finding and removing a run's files in /dev/shm and in its iceoryx2 root path.

use std::path::{Path, PathBuf};

use super::TransportError;
use super::namespace::SHM_DIR;

/// `/dev/shm/<prefix>*`, then the root path and everything below it.
pub(crate) fn leftovers(prefix: &str, root: &Path) -> Vec<PathBuf> {
    let mut found = shm_files(prefix);
    if root.symlink_metadata().is_ok() {
        found.push(root.to_path_buf());
        walk(root, &mut found);
    }
    found
}

pub(crate) fn wipe(prefix: &str, root: &Path) -> Result<usize, TransportError> {
    let mut removed = 0;
    for path in shm_files(prefix) {
        match std::fs::remove_file(&path) {
            Ok(()) => removed += 1,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(source) => return Err(TransportError::Wipe { path, source }),
        }
    }
    if root.symlink_metadata().is_ok() {
        let mut below = Vec::new();
        walk(root, &mut below);
        match std::fs::remove_dir_all(root) {
            Ok(()) => {
                removed += below.len() + 1;
                // The shared parent folder goes too once no run uses it.
                if let Some(parent) = root.parent() {
                    let _ = std::fs::remove_dir(parent);
                }
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(source) => {
                return Err(TransportError::Wipe {
                    path: root.to_path_buf(),
                    source,
                });
            }
        }
    }
    Ok(removed)
}

pub(crate) fn shm_files(prefix: &str) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(SHM_DIR) else {
        return Vec::new();
    };
    let mut found: Vec<PathBuf> = entries
        .filter_map(Result::ok)
        .filter(|e| e.file_name().to_string_lossy().starts_with(prefix))
        .map(|e| e.path())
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
