//! Reading a finished run's `report.json` from its folder (for `export` and `replay`).

use crate::exit::BadInput;
use formation_runtime::record::Report;
use std::path::{Path, PathBuf};

/// A run folder's report: where it is, its text exactly as written, and what it says.
pub struct RunReport {
    pub path: PathBuf,
    pub json: String,
    pub report: Report,
}

/// `dir/report.json`, read and parsed; a missing, unreadable or malformed file is bad
/// input naming the file.
pub fn read(dir: &Path) -> Result<RunReport, BadInput> {
    let path = dir.join("report.json");
    let json = std::fs::read_to_string(&path).map_err(|e| {
        BadInput(format!(
            "{}: cannot read the run's report: {e}",
            path.display()
        ))
    })?;
    let report = serde_json::from_str(&json)
        .map_err(|e| BadInput(format!("{}: not a run's report: {e}", path.display())))?;
    Ok(RunReport { path, json, report })
}
