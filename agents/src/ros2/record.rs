//! What a vehicle's robot did, written by the vehicle at the end of its loop as
//! `robots/<id>.json` in the run's folder; the launcher adds what it heard on the
//! robot's pose topic and puts it in the report.

use crate::AgentError;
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
    /// Of ages in nanoseconds (`None` for none).
    pub fn of(ages_ns: &mut [u64]) -> Option<Ages> {
        if ages_ns.is_empty() {
            return None;
        }
        ages_ns.sort_unstable();
        let at = |q: f64| {
            let i = ((ages_ns.len() - 1) as f64 * q).round() as usize;
            ages_ns[i] as f64 * 1e-6
        };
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
}

/// `<out>/robots/`.
pub fn dir(out: &Path) -> PathBuf {
    out.join("robots")
}

impl RobotRecord {
    /// Writes `robots/<id>.json` in `out`.
    pub fn write(&self, out: &Path) -> Result<(), AgentError> {
        let dir = dir(out);
        let path = dir.join(format!("{}.json", self.id));
        let failed = |e: std::io::Error| AgentError::Setup(format!("{}: {e}", path.display()));
        std::fs::create_dir_all(&dir).map_err(failed)?;
        let text = serde_json::to_string_pretty(self).map_err(|e| failed(e.into()))?;
        std::fs::write(&path, text + "\n").map_err(failed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_of_ages_are_taken_from_the_sorted_ages() {
        let mut ages: Vec<u64> = (1..=100).rev().map(|ms| ms * 1_000_000).collect();
        let a = Ages::of(&mut ages).unwrap();
        assert_eq!((a.p50_ms, a.p99_ms, a.max_ms), (51.0, 99.0, 100.0));
        assert_eq!(Ages::of(&mut []), None);
    }
}
