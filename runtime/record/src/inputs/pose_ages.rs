//! A run with ROS 2 robots: each robot vehicle's pose age at each step (how old the
//! robot's pose was when its law used it) added to `inputs.csv` as its last column,
//! `pose_age_ns`, beside the age of the parent's state. The vehicles write their
//! ages at the end of their loops; the host's launcher adds them once every process
//! is gone. The column is empty on every other agent's row, and on a robot vehicle's
//! row at a step without a fresh pose (the robot was sent a zero twist) or one its
//! vehicle did not compute (a step it was down for).

use super::{INPUTS_HEADER, INPUTS_HEADER_ROBOTS};
use crate::atomic::{OutputWriteError, write_atomic};
use std::collections::HashMap;
use std::io::{self, BufRead, Write};
use std::path::Path;

/// Each robot vehicle's pose age by step (ns; `None`: none), by vehicle id.
pub type PoseAges = HashMap<String, Vec<Option<u64>>>;

fn invalid(path: &Path, line: usize, problem: &str) -> io::Error {
    io::Error::new(
        io::ErrorKind::InvalidData,
        format!("{}:{line}: {problem}", path.display()),
    )
}

/// Adds `ages` to the `inputs.csv` at `path` (written anew, atomically).
pub fn add_pose_ages(path: &Path, ages: &PoseAges) -> Result<(), OutputWriteError> {
    let file = std::fs::File::open(path).map_err(|e| OutputWriteError::new(path, e))?;
    let mut lines = io::BufReader::new(file).lines();
    write_atomic(path, |w| {
        match lines.next().transpose()? {
            Some(h) if h == INPUTS_HEADER => writeln!(w, "{INPUTS_HEADER_ROBOTS}")?,
            _ => return Err(invalid(path, 1, "not the header of a run's inputs.csv")),
        }
        for (i, line) in lines.enumerate() {
            let line = line?;
            let mut fields = line.splitn(3, ',');
            let (Some(step), Some(id)) = (fields.next(), fields.next()) else {
                return Err(invalid(path, i + 2, "not a row of inputs.csv"));
            };
            let step: usize = step
                .parse()
                .map_err(|_| invalid(path, i + 2, "its step is not a whole number"))?;
            match ages.get(id).and_then(|a| a.get(step).copied().flatten()) {
                Some(ns) => writeln!(w, "{line},{ns}")?,
                None => writeln!(w, "{line},")?,
            }
        }
        Ok(())
    })
}
