//! Where a run's outputs go: `--out DIR`, or a fresh folder under `runs/`.

use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

/// `dir` if given, else `runs/<scenario>-<unix seconds>-<pid>` (unique per process).
pub fn resolve(dir: Option<&Path>, scenario_name: &str) -> PathBuf {
    match dir {
        Some(d) => d.to_path_buf(),
        None => {
            let secs = SystemTime::now()
                .duration_since(UNIX_EPOCH)
                .map_or(0, |d| d.as_secs());
            let safe = safe_name(scenario_name);
            PathBuf::from("runs").join(format!("{safe}-{secs}-{}", std::process::id()))
        }
    }
}

mod claim;
mod known;

pub use claim::{MARKER, OutDir, OutDirError, ReadLock};

/// A scenario's name with every character but `[A-Za-z0-9_-]` made `_` (at most 40).
pub fn safe_name(scenario_name: &str) -> String {
    scenario_name
        .chars()
        .take(40)
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}
