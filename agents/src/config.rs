//! What one agent process is told by the launcher on its command line.

use std::path::PathBuf;

/// The three kinds of process of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// Publishes the reference trajectory (the root of the tree, eq. 7).
    Reference,
    /// One vehicle: subscribes to its parent, evaluates its law, publishes its state.
    Vehicle,
    /// Subscribes to every agent, records the run and writes the report.
    Monitor,
}

impl Role {
    pub fn name(self) -> &'static str {
        match self {
            Role::Reference => "reference",
            Role::Vehicle => "vehicle",
            Role::Monitor => "monitor",
        }
    }
}

/// Deterministic dataflow, or paced by CLOCK_MONOTONIC.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    Deterministic,
    Realtime,
}

impl Mode {
    pub fn name(self) -> &'static str {
        match self {
            Mode::Deterministic => "deterministic",
            Mode::Realtime => "realtime",
        }
    }
}

#[derive(Debug, Clone)]
pub struct AgentConfig {
    pub role: Role,
    /// Vehicle id ("reference" and "monitor" for those roles).
    pub id: String,
    /// The run's iceoryx2 namespace id.
    pub run: String,
    /// The validated scenario file (the launcher's copy in the output folder).
    pub scenario: PathBuf,
    pub mode: Mode,
    /// Realtime: scenario seconds per wall-clock second.
    pub speed: f64,
    /// The run's output folder (the monitor writes there).
    pub out: PathBuf,
    /// The launcher's pid: the agent exits when its parent process is gone.
    pub launcher_pid: u32,
    /// A restart: continue after the last state in this agent's journal.
    pub resume: bool,
    /// Test only: publish one malformed sample (see [`Misbehave`]).
    pub misbehave: Option<Misbehave>,
    /// Reference, deterministic mode: publish only up to the step the launcher
    /// allows (`allow <step>`), so that injected faults land at a chosen step.
    pub gated: bool,
}

impl AgentConfig {
    /// Where every agent of the run journals its states.
    pub fn journal_dir(&self) -> PathBuf {
        self.out.join("journal")
    }
}

/// A deliberately malformed sample that a test vehicle publishes at `step`, to prove
/// that receivers reject it (tests/bad_samples.rs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Misbehave {
    pub kind: BadSample,
    pub step: u64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BadSample {
    /// x = NaN.
    NonFinite,
    /// cos = 2: not a rotation.
    NotRigid,
    /// A wrong layout word.
    WrongLayout,
    /// After step s, the state of step s - 5 again.
    Backwards,
}
