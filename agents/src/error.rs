//! Why an agent process failed.

use formation_runtime::record::OutputWriteError;
use formation_runtime::record::memory::MemoryError;
use formation_runtime::scenario::ScenarioError;
use formation_runtime::transport::TransportError;

#[derive(Debug, thiserror::Error)]
pub enum AgentError {
    #[error("scenario: {0}")]
    Scenario(#[from] ScenarioError),
    #[error("{0}")]
    Plan(#[from] formation_runtime::scenario::PlanError),
    #[error("transport: {0}")]
    Transport(#[from] TransportError),
    #[error("outputs: {0}")]
    Output(#[from] OutputWriteError),
    #[error("{0}")]
    Memory(#[from] MemoryError),
    #[error("setup: {0}")]
    Setup(String),
    #[error("agent configuration: {0}")]
    Config(String),
    #[error("launcher pipe: {0}")]
    LauncherLink(std::io::Error),
    #[error("launcher protocol: {0}")]
    Protocol(String),
    #[error("agent {id} is not in the scenario")]
    UnknownAgent { id: String },
    #[error("{0}")]
    Stalled(String),
    /// A role that this executable leaves out (`formation-agent` runs the local roles;
    /// a gateway runs as `formation agent`).
    #[error(
        "formation-agent runs the reference, the vehicles and the monitor, not a {0} (run it as `formation agent`)"
    )]
    NotLocal(crate::Role),
    #[error("cpu record {}: {source}", path.display())]
    CpuRecord {
        path: std::path::PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error(
        "cannot run under SCHED_FIFO at priority {priority} (root, CAP_SYS_NICE or an \
         RLIMIT_RTPRIO of at least {priority} is needed): {source}"
    )]
    Scheduling {
        priority: u8,
        source: std::io::Error,
    },
    #[error("network: {0}")]
    Network(String),
    /// A network setting that cannot be used as given (the user's to fix).
    #[error("network configuration: {0}")]
    NetworkSetup(String),
    /// A Zenoh call failed: what was being done, and Zenoh's error.
    #[error("network: {what}: {source}")]
    Zenoh {
        what: String,
        #[source]
        source: zenoh::Error,
    },
    #[error(
        "deterministic stream of {agent} skipped from step {expected} to {got}: a sample was lost"
    )]
    LostSample {
        agent: String,
        expected: u64,
        got: u64,
    },
}
