//! Reading a run's CSV file back (`trajectory.csv`, `inputs.csv`): its header, then one
//! row per agent per step in trajectory order, every problem named by file and line.
//! The file is read through the [`BoundedLines`] of its run ([`run_csv`]): a regular
//! file, no larger than the run's rows can be, no line longer than a row can be.

use super::file_error::RunFileError;
use formation_core::bounded_read::{Bound, BoundedLines};
use formation_core::scenario::Scenario;
use formation_core::trajectory::scenario_steps;
use formation_lie::LieGroup;
use std::path::{Path, PathBuf};

/// The bound of a CSV file holding `what` of a run of `scenario`: a header and one row
/// per agent (the reference and every vehicle) per step.
pub fn run_csv<G: LieGroup>(what: &'static str, scenario: &Scenario<G>) -> Bound {
    let steps = scenario_steps(scenario).map_or(u64::MAX, |s| s as u64);
    let agents = 1 + scenario.vehicles.len() as u64;
    Bound::csv(what, steps.saturating_mul(agents))
}

/// A run's CSV file, opened and its header checked.
pub(crate) struct StepRows {
    path: PathBuf,
    lines: BoundedLines,
}

impl StepRows {
    /// Opens the file at `path` (within `bound`) and checks that its first line is
    /// `header`.
    pub fn open(path: &Path, bound: Bound, header: &str) -> Result<StepRows, RunFileError> {
        Ok(Self::open_any(path, bound, &[header])?.0)
    }

    /// Opens the file at `path` (within `bound`) whose first line is one of `headers`;
    /// also returns which.
    pub fn open_any(
        path: &Path,
        bound: Bound,
        headers: &[&str],
    ) -> Result<(StepRows, usize), RunFileError> {
        let mut rows = StepRows {
            path: path.to_path_buf(),
            lines: BoundedLines::open(path, bound)?,
        };
        match rows.lines.next().transpose()? {
            Some(h) => match headers.iter().position(|&want| h == want) {
                Some(i) => Ok((rows, i)),
                None => {
                    let want = headers.join(" or ");
                    Err(rows.invalid(1, format!("expected the header {want:?}, found {h:?}")))
                }
            },
            None => Err(rows.invalid(1, "the file is empty".to_string())),
        }
    }

    /// Calls `row(step, agent, text)` on each of the `steps * agents` rows, in order;
    /// a problem it returns, more rows or fewer, is an error naming the line.
    pub fn read(
        mut self,
        steps: usize,
        agents: usize,
        mut row: impl FnMut(usize, usize, &str) -> Result<(), String>,
    ) -> Result<(), RunFileError> {
        let rows = steps * agents;
        let mut done = 0;
        while let Some(text) = self.lines.next() {
            let text = text?;
            let line = done as u64 + 2;
            if done == rows {
                return Err(self.invalid(
                    line,
                    format!("more rows than the scenario's {steps} steps of {agents} agents"),
                ));
            }
            row(done / agents, done % agents, &text).map_err(|p| self.invalid(line, p))?;
            done += 1;
        }
        if done < rows {
            return Err(self.invalid(
                done as u64 + 2,
                format!(
                    "the file ends after {done} rows; a run of the scenario has {rows} \
                     ({steps} steps of {agents} agents)"
                ),
            ));
        }
        Ok(())
    }

    fn invalid(&self, line: u64, problem: String) -> RunFileError {
        RunFileError::Invalid {
            path: self.path.clone(),
            line,
            problem,
        }
    }
}
