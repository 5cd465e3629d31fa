//! What the multi-process runtime adds to a report: wall time, per-edge message age
//! and deadline misses (realtime), samples lost or rejected.

use serde::{Deserialize, Serialize};

/// Message age along one edge of the tree (parent -> child), as the child saw it:
/// receive time minus send time of the parent sample it used, per step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EdgeLatency {
    pub parent: String,
    pub child: String,
    pub samples: u64,
    pub p50_ns: u64,
    pub p99_ns: u64,
    pub max_ns: u64,
    /// Steps at which the parent's latest sample was more than 2 dt older than the
    /// step's time (or no sample had arrived yet).
    pub deadline_misses: u64,
    /// The longest run of consecutive deadline misses, in scenario seconds (an
    /// outage of the edge: a stalled parent, a cut or a link down between hosts).
    #[serde(default)]
    pub outage_s: f64,
    /// The parent and the child live on different hosts (the states crossed the
    /// network; the age includes both gateways). Absent in single-host runs.
    #[serde(skip_serializing_if = "std::ops::Not::not", default)]
    pub cross_host: bool,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RuntimeStats {
    /// From the common start instant to the last sample recorded.
    pub wall_s: f64,
    /// Scenario seconds per wall-clock second (realtime mode).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub speed: Option<f64>,
    /// States the monitor never received (realtime: overwritten or late).
    pub missing_states: u64,
    /// States that failed validation (non-finite, non-rigid, wrong layout) at the monitor.
    pub rejected_states: u64,
    pub edges: Vec<EdgeLatency>,
}
