//! What the supervisor did, as it goes into report.json (`supervision`).

use serde::Serialize;

/// One fault: injected by the launcher, or seen (an agent that died on its own or
/// was killed from outside).
#[derive(Debug, Clone, Serialize)]
pub struct FaultRecord {
    /// "kill", "stop" or "crash" (a death the launcher did not cause).
    pub kind: &'static str,
    pub agent: String,
    /// Scenario time the fault was planned for (none for a crash).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub at: Option<f64>,
    /// The step the agent had published when the signal was sent (deterministic mode).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub step: Option<u64>,
    pub pid: u32,
    pub injected: bool,
    /// Signal to the supervisor learning of the death (kills only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub detected_after_ms: Option<f64>,
    /// Signal (or death) to the new process publishing again.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub recovered_after_ms: Option<f64>,
    /// "restarted", "reparented", "aborted", "continued" (after SIGSTOP), "none".
    pub outcome: String,
    #[serde(skip)]
    pub signalled: Option<std::time::Instant>,
}

/// Per-agent supervision totals.
#[derive(Debug, Clone, Default, Serialize)]
pub struct AgentRecord {
    pub id: String,
    pub restarts: u32,
    pub downtime_s: f64,
    pub lost: bool,
}

#[derive(Debug, Clone, Serialize)]
pub struct SupervisionRecord {
    pub on_crash: &'static str,
    pub max_restarts: u32,
    pub faults: Vec<FaultRecord>,
    pub agents: Vec<AgentRecord>,
    /// Set when the run was aborted.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub aborted: Option<String>,
}

impl SupervisionRecord {
    /// Nothing happened (the run did not get as far as starting).
    pub fn empty(s: &formation_runtime::scenario::Scenario) -> Self {
        SupervisionRecord {
            on_crash: s.supervision.on_crash.name(),
            max_restarts: s.supervision.max_restarts,
            faults: Vec::new(),
            agents: Vec::new(),
            aborted: None,
        }
    }
}
