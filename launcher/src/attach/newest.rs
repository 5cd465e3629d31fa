//! This user's newest live run: among the runs whose launcher holds its owner record,
//! the one whose record was written last, with the output folder the record names.

use formation_runtime::transport::{Liveness, runs_of_this_user};
use std::path::PathBuf;

/// The folder of this user's newest live launch, if any has one with a run.json.
pub fn newest_live_run() -> Option<PathBuf> {
    runs_of_this_user()
        .into_iter()
        .filter_map(Result::ok)
        .filter(|ns| matches!(ns.liveness(), Ok(Liveness::Alive)))
        .filter_map(|ns| ns.recorded_folder())
        .filter(|(dir, _)| dir.join("run.json").is_file())
        .max_by_key(|(_, written)| *written)
        .map(|(dir, _)| dir)
}
