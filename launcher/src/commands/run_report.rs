//! Reading a finished run's `report.json` from its folder (for `export` and `replay`),
//! and whether the folder holds a file at all.

use crate::exit::BadInput;
use formation_runtime::record::Report;
use formation_runtime::record::bounded_read::{bounds, read_string};
use std::path::{Path, PathBuf};

/// A run folder's report: where it is, its text exactly as written, and what it says.
pub struct RunReport {
    pub path: PathBuf,
    pub json: String,
    pub report: Report,
}

/// `dir/report.json`, read within its bound and parsed; a missing, unreadable,
/// oversized or malformed file is bad input naming the file (memory that runs out
/// while it is read, a runtime failure).
pub fn read(dir: &Path) -> anyhow::Result<RunReport> {
    let path = dir.join("report.json");
    let json = read_string(&path, &bounds::REPORT)?;
    let report = serde_json::from_str(&json)
        .map_err(|e| BadInput(format!("{}: not a run's report: {e}", path.display())))?;
    Ok(RunReport { path, json, report })
}

/// Whether a folder holds an entry at `path`, whatever it is: one that is not a
/// regular file (a FIFO, a device, a loop of links) is there, and refused when read,
/// never taken for a missing file.
pub fn is_there(path: &Path) -> bool {
    std::fs::symlink_metadata(path).is_ok()
}
