//! Reading a run's CSV file back (`trajectory.csv`, `inputs.csv`): its header, then one
//! row per agent per step in trajectory order, every problem named by file and line.

use super::file_error::RunFileError;
use std::fs::File;
use std::io::{BufRead, BufReader, Lines};
use std::path::{Path, PathBuf};

/// A run's CSV file, opened and its header checked.
pub(crate) struct StepRows {
    path: PathBuf,
    what: &'static str,
    lines: Lines<BufReader<File>>,
}

impl StepRows {
    /// Opens the file at `path` (holding `what`, for the errors) and checks that its
    /// first line is `header`.
    pub fn open(path: &Path, what: &'static str, header: &str) -> Result<StepRows, RunFileError> {
        let file = File::open(path).map_err(|source| RunFileError::Unreadable {
            path: path.to_path_buf(),
            what,
            source,
        })?;
        let mut rows = StepRows {
            path: path.to_path_buf(),
            what,
            lines: BufReader::new(file).lines(),
        };
        match rows
            .lines
            .next()
            .transpose()
            .map_err(|e| rows.unreadable(e))?
        {
            Some(h) if h == header => Ok(rows),
            Some(h) => Err(rows.invalid(1, format!("expected the header {header:?}, found {h:?}"))),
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
            let text = text.map_err(|e| self.unreadable(e))?;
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

    fn unreadable(&self, source: std::io::Error) -> RunFileError {
        RunFileError::Unreadable {
            path: self.path.clone(),
            what: self.what,
            source,
        }
    }

    fn invalid(&self, line: u64, problem: String) -> RunFileError {
        RunFileError::Invalid {
            path: self.path.clone(),
            line,
            problem,
        }
    }
}
