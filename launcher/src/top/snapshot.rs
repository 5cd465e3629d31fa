//! One snapshot of a live run, as `formation top` shows it and as `--json` prints it
//! (the fields are documented in docs/records-and-live-view.md, "formation top").

use super::faults::Fault;
use super::group::BodyTwist;
use crate::attach::PortState;
use formation_agents::{Mode, Role};

#[derive(Debug, Clone, serde::Serialize)]
pub struct Snapshot {
    pub run_dir: String,
    pub run_id: String,
    pub scenario: String,
    /// None for a run.json of a launch that did not say.
    pub mode: Option<Mode>,
    pub speed: Option<f64>,
    /// Every agent has been seen at least once, and every vehicle has an error.
    pub complete: bool,
    /// The run has ended (its launcher let go of it).
    pub ended: bool,
    pub tolerance: f64,
    /// The headers of the table's twist columns (the group's; not printed).
    #[serde(skip)]
    pub twist_columns: &'static [&'static str],
    pub progress: Progress,
    /// In run.json's order (reference first, then the vehicles in file order).
    pub agents: Vec<AgentView>,
    /// Every fault so far, in the order the launcher recorded them.
    pub faults: Vec<Fault>,
}

/// How far the run is: the newest step any agent has published.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Progress {
    pub step: Option<u64>,
    pub t: Option<f64>,
    pub t0: f64,
    pub tf: f64,
    pub t_end: f64,
    pub steps_total: u64,
    /// (t - t0) / (tf - t0), in [0, 1].
    pub to_tf: f64,
    /// (t - t0) / (t_end - t0), in [0, 1].
    pub to_t_end: f64,
}

/// One agent.
#[derive(Debug, Clone, serde::Serialize)]
pub struct AgentView {
    pub id: String,
    pub role: Role,
    pub parent: Option<String>,
    pub port: PortState,
    /// Its newest state's step and time.
    pub step: Option<u64>,
    pub t: Option<f64>,
    /// The body twist it holds over its newest step, in the group's fields.
    pub twist: Option<BodyTwist>,
    /// Vehicles: |log(e*^-1 g_parent^-1 g)| at `error_step`, the newest step of which
    /// both its state and its parent's were read.
    pub error: Option<f64>,
    pub error_step: Option<u64>,
    /// Vehicles: p50 and p99 of the input ages (StateMsg.input_age_ns) of the newest
    /// 1000 states read.
    pub input_age_p50_ns: Option<u64>,
    pub input_age_p99_ns: Option<u64>,
    /// Vehicles, among the states read: computed from a parent state more than 2
    /// steps old or from none.
    pub deadline_misses: u64,
    /// States read.
    pub states: u64,
    /// Samples that failed the layout, finiteness or rigidity check.
    pub rejected: u64,
    /// Restarts so far (the supervisor's record).
    pub restarts: u32,
    /// Times its stream went quiet while the run went on (realtime: 5 dt / speed;
    /// deterministic: the stall timeout while its parent was ahead).
    pub stalls: u32,
    /// Times its publisher came back after it had none, while top watched.
    pub publisher_returns: u32,
}

/// The order of the table's rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SortBy {
    /// As in run.json: the reference, then the vehicles in file order.
    Tree,
    /// Largest formation error first.
    Error,
    /// Largest p99 input age first.
    Age,
}

impl SortBy {
    pub fn name(self) -> &'static str {
        match self {
            SortBy::Tree => "tree",
            SortBy::Error => "error",
            SortBy::Age => "age",
        }
    }
}

impl Snapshot {
    /// The agents in the order of `by` (agents without the value last, in tree order).
    pub fn sorted(&self, by: SortBy) -> Vec<&AgentView> {
        let mut rows: Vec<&AgentView> = self.agents.iter().collect();
        let key = |a: &AgentView| -> Option<f64> {
            match by {
                SortBy::Tree => None,
                SortBy::Error => a.error,
                SortBy::Age => a.input_age_p99_ns.map(|n| n as f64),
            }
        };
        if by != SortBy::Tree {
            // Stable: ties keep the tree order.
            rows.sort_by(|a, b| match (key(a), key(b)) {
                (Some(x), Some(y)) => y.total_cmp(&x),
                (Some(_), None) => std::cmp::Ordering::Less,
                (None, Some(_)) => std::cmp::Ordering::Greater,
                (None, None) => std::cmp::Ordering::Equal,
            });
        }
        rows
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn agent(id: &str, error: Option<f64>, p99: Option<u64>) -> AgentView {
        AgentView {
            id: id.into(),
            role: Role::Vehicle,
            parent: Some("reference".into()),
            port: PortState::Up,
            step: Some(1),
            t: Some(0.01),
            twist: None,
            error,
            error_step: error.map(|_| 1),
            input_age_p50_ns: p99,
            input_age_p99_ns: p99,
            deadline_misses: 0,
            states: 1,
            rejected: 0,
            restarts: 0,
            stalls: 0,
            publisher_returns: 0,
        }
    }

    #[test]
    fn rows_sort_largest_first_with_unknowns_last_in_tree_order() {
        let snap = Snapshot {
            run_dir: "d".into(),
            run_id: "r".into(),
            scenario: "s".into(),
            mode: Some(Mode::Realtime),
            speed: Some(1.0),
            complete: false,
            ended: false,
            tolerance: 1e-3,
            twist_columns: &["vx", "vy", "omega"],
            progress: Progress {
                step: None,
                t: None,
                t0: 0.0,
                tf: 1.0,
                t_end: 2.0,
                steps_total: 200,
                to_tf: 0.0,
                to_t_end: 0.0,
            },
            agents: vec![
                agent("reference", None, None),
                agent("v1", Some(0.5), Some(300)),
                agent("v2", None, Some(100)),
                agent("v3", Some(2.0), None),
            ],
            faults: Vec::new(),
        };
        let ids = |by| -> Vec<&str> { snap.sorted(by).iter().map(|a| a.id.as_str()).collect() };
        assert_eq!(ids(SortBy::Tree), ["reference", "v1", "v2", "v3"]);
        assert_eq!(ids(SortBy::Error), ["v3", "v1", "reference", "v2"]);
        assert_eq!(ids(SortBy::Age), ["v1", "v2", "reference", "v3"]);
    }
}
