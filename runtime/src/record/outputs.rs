//! Writes a run's output folder: report.json, trajectory.csv and the three plots.

use super::{Report, Trajectory, plot, write_csv};
use crate::scenario::Scenario;
use std::fs;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// A file of the output folder that could not be written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}: {source}", path.display())]
pub struct OutputWriteError {
    pub path: PathBuf,
    #[source]
    pub source: io::Error,
}

/// Writes every output of a run into `dir` (created if missing).
pub fn write_outputs(
    dir: &Path,
    scenario: &Scenario,
    trajectory: &Trajectory,
    report: &Report,
) -> Result<(), OutputWriteError> {
    let at = |name: &str| dir.join(name);
    let fail = |path: PathBuf| move |source| OutputWriteError { path, source };
    fs::create_dir_all(dir).map_err(fail(dir.to_path_buf()))?;
    let json = serde_json::to_string_pretty(report).map_err(io::Error::other);
    write_file(&at("report.json"), |w| w.write_all(json?.as_bytes()))?;
    write_file(&at("trajectory.csv"), |w| write_csv(trajectory, w))?;
    for (name, svg) in [
        ("plane.svg", plot::plane(scenario, trajectory)),
        ("states.svg", plot::states(scenario, trajectory)),
        ("error.svg", plot::error(scenario, trajectory)),
    ] {
        write_file(&at(name), |w| w.write_all(svg.as_bytes()))?;
    }
    Ok(())
}

fn write_file(
    path: &Path,
    body: impl FnOnce(&mut BufWriter<fs::File>) -> io::Result<()>,
) -> Result<(), OutputWriteError> {
    let run = || -> io::Result<()> {
        let mut w = BufWriter::new(fs::File::create(path)?);
        body(&mut w)?;
        w.flush()
    };
    run().map_err(|source| OutputWriteError {
        path: path.to_path_buf(),
        source,
    })
}
