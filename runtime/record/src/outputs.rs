//! Writes a run's outputs into its (existing) folder: trajectory.csv, the group's plots,
//! a realtime run's inputs.csv and report.json, staged together and committed report
//! last, so that a failure leaves none of them (see [`atomic`](super::atomic)).

use super::atomic::{OutputWriteError, Staged, commit_all, stage};
use super::group::RecordGroup;
use super::inputs::{INPUTS_FILE, InputSource, write_inputs};
use super::{Bodies, PLANT_FILE, Report, Trajectory, write_csv, write_plant_csv};
use formation_core::scenario::Scenario;
use std::io::{self, Write};
use std::path::Path;

/// The files [`write_outputs`] writes for a run on either group, in the order they
/// are committed.
pub const OUTPUT_FILES: [&str; 5] = [
    "trajectory.csv",
    "plane.svg",
    "states.svg",
    "error.svg",
    "report.json",
];

/// Writes every output of a run into `dir`, which must exist: a folder that
/// disappeared during the run is an error saying so, not silently made again. With
/// `bodies` (a run whose vehicles have bodies), also [`PLANT_FILE`].
pub fn write_outputs<G: RecordGroup>(
    dir: &Path,
    scenario: &Scenario<G>,
    trajectory: &Trajectory<G>,
    bodies: Option<&Bodies<G>>,
    report: &Report,
) -> Result<(), OutputWriteError> {
    write_all(dir, scenario, trajectory, bodies, None, report)
}

/// [`write_outputs`] and, committed with them before the report, the run's
/// [`INPUTS_FILE`] (what each recorded state was computed from).
pub fn write_realtime_outputs<G: RecordGroup>(
    dir: &Path,
    scenario: &Scenario<G>,
    trajectory: &Trajectory<G>,
    bodies: Option<&Bodies<G>>,
    inputs: &dyn InputSource,
    report: &Report,
) -> Result<(), OutputWriteError> {
    write_all(dir, scenario, trajectory, bodies, Some(inputs), report)
}

fn write_all<G: RecordGroup>(
    dir: &Path,
    scenario: &Scenario<G>,
    trajectory: &Trajectory<G>,
    bodies: Option<&Bodies<G>>,
    inputs: Option<&dyn InputSource>,
    report: &Report,
) -> Result<(), OutputWriteError> {
    // The figures are drawn while the trajectory files are written.
    let (mut staged, figures) = std::thread::scope(|scope| {
        let figures = scope.spawn(|| {
            G::figures(
                scenario,
                trajectory,
                bodies.map(|b| b.measured_poses(trajectory)),
            )
        });
        let files = stage_csv(dir, trajectory, bodies);
        let figures = figures
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        files.map(|files| (files, figures))
    })?;
    for (name, svg) in figures {
        staged.push(stage(&dir.join(name), |w| w.write_all(svg.as_bytes()))?);
    }
    if let Some(inputs) = inputs {
        staged.push(stage(&dir.join(INPUTS_FILE), |w| {
            write_inputs(&trajectory.ids, trajectory.len(), inputs, w)
        })?);
    }
    let json = report.to_json().map_err(io::Error::other);
    staged.push(stage(&dir.join("report.json"), |w| {
        w.write_all(json?.as_bytes())
    })?);
    commit_all(staged)
}

/// `trajectory.csv` and, with bodies, [`PLANT_FILE`], staged.
fn stage_csv<G: RecordGroup>(
    dir: &Path,
    trajectory: &Trajectory<G>,
    bodies: Option<&Bodies<G>>,
) -> Result<Vec<Staged>, OutputWriteError> {
    let mut staged = vec![stage(&dir.join("trajectory.csv"), |w| {
        write_csv(trajectory, w)
    })?];
    if let Some(bodies) = bodies {
        staged.push(stage(&dir.join(PLANT_FILE), |w| {
            write_plant_csv(trajectory, bodies, w)
        })?);
    }
    Ok(staged)
}
