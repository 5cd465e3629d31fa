//! What a vehicle's robot did, written by the vehicle at the end of its loop as
//! `robots/<id>.json` in the run's folder; the launcher adds what it heard on the
//! robot's pose topic and puts it in the report.

use crate::AgentError;
use formation_runtime::record::nearest_rank;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One time without a fresh pose: the robot was sent zero twists throughout.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Outage {
    /// Scenario time of the first step without a fresh pose.
    pub from_t: f64,
    /// Scenario time of the first step with one again (the run's end if none came).
    pub to_t: f64,
    /// Its length, in seconds.
    pub duration_s: f64,
}

/// Percentiles of the measured poses' ages, in milliseconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Ages {
    pub p50_ms: f64,
    pub p99_ms: f64,
    pub max_ms: f64,
}

impl Ages {
    /// Of ages in nanoseconds (`None` for none), by nearest rank as every
    /// percentile of the project.
    pub fn of(ages_ns: &mut [u64]) -> Option<Ages> {
        if ages_ns.is_empty() {
            return None;
        }
        ages_ns.sort_unstable();
        let at = |q: f64| nearest_rank(ages_ns, q) as f64 * 1e-6;
        Some(Ages {
            p50_ms: at(0.5),
            p99_ms: at(0.99),
            max_ms: at(1.0),
        })
    }
}

/// What came on a robot's pose topic.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Heard {
    /// Poses that arrived and were read.
    pub poses: u64,
    /// Samples on the pose topic that could not be read (never applied).
    pub malformed: u64,
    /// Samples of another type on the pose topic.
    pub wrong_type: u64,
    /// Why the last sample not applied was not.
    pub last_problem: Option<String>,
}

/// One robot's record of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobotRecord {
    pub id: String,
    /// The vehicle process that wrote it.
    pub pid: u32,
    pub namespace: String,
    pub cmd_topic: String,
    pub pose_topic: String,
    /// What the robot's pose topic brought (the host's launcher's count, which
    /// hears the robot; the vehicle writes none).
    #[serde(flatten, default, skip_serializing_if = "Option::is_none")]
    pub heard: Option<Heard>,
    /// Poses the vehicle used (one per step at most).
    pub poses_used: u64,
    /// Commands the law sent (clamped to max_twist).
    pub commands: u64,
    /// Of those, how many were clamped.
    pub clamped: u64,
    /// Zero twists sent for want of a fresh pose.
    pub stops: u64,
    pub outages: Vec<Outage>,
    /// Whether the last outage lasted to the end of the run.
    pub stale_at_end: bool,
    /// Their total length, in seconds.
    pub outage_s: f64,
    /// The measured poses' ages when used (from each pose's stamp).
    pub pose_age: Option<Ages>,
    /// Each step the vehicle stepped and the age of the pose it used (ns; none: the
    /// pose was stale), written apart as `robots/<id>.csv` (see [`POSE_AGES_HEADER`]).
    #[serde(skip)]
    pub step_ages: Vec<(u64, Option<u64>)>,
}

/// The header of `robots/<id>.csv`: a robot vehicle's pose age at each of its steps
/// (empty: no fresh pose, the robot was sent a zero twist). The launcher adds the
/// ages to `inputs.csv` as its `pose_age_ns` column.
pub const POSE_AGES_HEADER: &str = "step,pose_age_ns";

/// `<out>/robots/`.
pub fn dir(out: &Path) -> PathBuf {
    out.join("robots")
}

impl RobotRecord {
    /// Writes `robots/<id>.json` and `robots/<id>.csv` in `out`.
    pub fn write(&self, out: &Path) -> Result<(), AgentError> {
        let dir = dir(out);
        let failed =
            |path: &Path, e: std::io::Error| AgentError::Setup(format!("{}: {e}", path.display()));
        std::fs::create_dir_all(&dir).map_err(|e| failed(&dir, e))?;
        let path = dir.join(format!("{}.csv", self.id));
        let mut csv = String::with_capacity(24 * (self.step_ages.len() + 1));
        csv.push_str(POSE_AGES_HEADER);
        csv.push('\n');
        for (step, age) in &self.step_ages {
            match age {
                Some(ns) => csv.push_str(&format!("{step},{ns}\n")),
                None => csv.push_str(&format!("{step},\n")),
            }
        }
        std::fs::write(&path, csv).map_err(|e| failed(&path, e))?;
        let path = dir.join(format!("{}.json", self.id));
        let text = serde_json::to_string_pretty(self).map_err(|e| failed(&path, e.into()))?;
        std::fs::write(&path, text + "\n").map_err(|e| failed(&path, e))
    }
}

/// Reads back `robots/<id>.csv` in `out` of a run of `steps` steps: the pose age at
/// each step (`None` where none), every problem naming the file and the line.
pub fn read_step_ages(out: &Path, id: &str, steps: u64) -> Result<Vec<Option<u64>>, AgentError> {
    use formation_runtime::record::bounded_read::{Bound, BoundedLines};
    let path = dir(out).join(format!("{id}.csv"));
    let bad = |line: usize, problem: String| {
        AgentError::Setup(format!("{}:{line}: {problem}", path.display()))
    };
    let lines = BoundedLines::open(&path, Bound::csv("a robot's pose ages", steps))
        .map_err(|e| AgentError::Setup(e.to_string()))?;
    let mut ages = vec![None; steps as usize];
    for (i, line) in lines.enumerate() {
        let line = line.map_err(|e| AgentError::Setup(e.to_string()))?;
        if i == 0 {
            if line != POSE_AGES_HEADER {
                return Err(bad(1, format!("expected the header {POSE_AGES_HEADER:?}")));
            }
            continue;
        }
        let Some((step, age)) = line.split_once(',') else {
            return Err(bad(i + 1, "expected step,pose_age_ns".into()));
        };
        let step: usize = step
            .parse()
            .ok()
            .filter(|&s| s < ages.len())
            .ok_or_else(|| bad(i + 1, format!("step {step:?} is not a step of the run")))?;
        ages[step] = match age {
            "" => None,
            a => Some(
                a.parse()
                    .map_err(|_| bad(i + 1, format!("pose_age_ns {a:?} is not a whole number")))?,
            ),
        };
    }
    Ok(ages)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_ages_read_back_as_written_and_a_bad_row_is_named() {
        let dir = tempfile::tempdir().unwrap();
        let record = RobotRecord {
            id: "v1".into(),
            pid: 1,
            namespace: "/v1".into(),
            cmd_topic: "/v1/cmd_vel".into(),
            pose_topic: "/v1/odom".into(),
            heard: None,
            poses_used: 2,
            commands: 2,
            clamped: 0,
            stops: 1,
            outages: Vec::new(),
            stale_at_end: false,
            outage_s: 0.0,
            pose_age: None,
            step_ages: vec![(0, Some(1500)), (1, None), (3, Some(7))],
        };
        record.write(dir.path()).unwrap();
        let ages = read_step_ages(dir.path(), "v1", 5).unwrap();
        assert_eq!(ages, [Some(1500), None, None, Some(7), None]);
        // A step beyond the run.
        let e = read_step_ages(dir.path(), "v1", 3).unwrap_err().to_string();
        assert!(e.contains("v1.csv:4: step \"3\" is not a step"), "{e}");
        std::fs::write(dir.path().join("robots/v1.csv"), "step,pose_age_ns\n0,x\n").unwrap();
        let e = read_step_ages(dir.path(), "v1", 3).unwrap_err().to_string();
        assert!(e.contains("v1.csv:2: pose_age_ns \"x\""), "{e}");
    }

    #[test]
    fn percentiles_of_ages_are_taken_from_the_sorted_ages() {
        let mut ages: Vec<u64> = (1..=100).rev().map(|ms| ms * 1_000_000).collect();
        let a = Ages::of(&mut ages).unwrap();
        assert_eq!((a.p50_ms, a.p99_ms, a.max_ms), (50.0, 99.0, 100.0));
        assert_eq!(Ages::of(&mut []), None);
    }
}
