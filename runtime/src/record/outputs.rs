//! Writes a run's outputs into its (existing) folder: trajectory.csv, the three plots
//! and report.json, staged together and committed report last, so that a failure
//! leaves none of them (see [`atomic`](super::atomic)).

use super::atomic::{OutputWriteError, commit_all, stage};
use super::{Report, Trajectory, plot, write_csv};
use crate::scenario::Scenario;
use std::io::{self, Write};
use std::path::Path;

/// The files [`write_outputs`] writes, in the order they are committed.
pub const OUTPUT_FILES: [&str; 5] = [
    "trajectory.csv",
    "plane.svg",
    "states.svg",
    "error.svg",
    "report.json",
];

/// Writes every output of a run into `dir`, which must exist: a folder that
/// disappeared during the run is an error saying so, not silently made again.
pub fn write_outputs(
    dir: &Path,
    scenario: &Scenario,
    trajectory: &Trajectory,
    report: &Report,
) -> Result<(), OutputWriteError> {
    let mut staged = vec![stage(&dir.join("trajectory.csv"), |w| {
        write_csv(trajectory, w)
    })?];
    for (name, render) in [
        (
            "plane.svg",
            plot::plane as fn(&Scenario, &Trajectory) -> String,
        ),
        ("states.svg", plot::states),
        ("error.svg", plot::error),
    ] {
        let svg = render(scenario, trajectory);
        staged.push(stage(&dir.join(name), |w| w.write_all(svg.as_bytes()))?);
    }
    let json = serde_json::to_string_pretty(report).map_err(io::Error::other);
    staged.push(stage(&dir.join("report.json"), |w| {
        w.write_all(json?.as_bytes())
    })?);
    commit_all(staged)
}
