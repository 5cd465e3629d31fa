//! Puts every agent's received states into the run's trajectory, step by step.

use crate::config::Mode;
use crate::AgentError;
use formation_runtime::record::{State, Trajectory};
use formation_runtime::scenario::Scenario;
use formation_runtime::transport::StateMsg;

/// Per-agent receive bookkeeping around the trajectory being recorded.
pub struct Recorder {
    pub trajectory: Trajectory,
    mode: Mode,
    received: Vec<Vec<bool>>,
    /// Per agent: number of steps recorded so far.
    pub counts: Vec<u64>,
    /// Per agent: the vehicle-side input (parent step, age) of each recorded step.
    pub inputs: Vec<Vec<(u64, u64)>>,
    pub rejected: u64,
    total: u64,
}

impl Recorder {
    pub fn new(scenario: &Scenario, mode: Mode) -> Recorder {
        let trajectory = Trajectory::new(scenario);
        let agents = trajectory.ids.len();
        let steps = trajectory.len();
        Recorder {
            trajectory,
            mode,
            received: vec![vec![false; steps]; agents],
            counts: vec![0; agents],
            inputs: vec![Vec::new(); agents],
            rejected: 0,
            total: steps as u64,
        }
    }

    /// Records one state of agent `a`. Deterministic streams must arrive in order
    /// without gaps; realtime streams may skip (the gap is counted at the end).
    pub fn record(&mut self, a: usize, msg: &StateMsg) -> Result<(), AgentError> {
        if msg.check().is_err() || msg.step >= self.total {
            self.rejected += 1;
            return Ok(());
        }
        let step = msg.step as usize;
        if self.received[a][step] {
            return Ok(());
        }
        if self.mode == Mode::Deterministic && msg.step != self.counts[a] {
            return Err(AgentError::LostSample {
                agent: self.trajectory.ids[a].clone(),
                expected: self.counts[a],
                got: msg.step,
            });
        }
        self.trajectory.states[a][step] = State { pose: msg.pose(), twist: msg.twist() };
        self.received[a][step] = true;
        self.counts[a] += 1;
        self.inputs[a].push((msg.input_step, msg.input_age_ns));
        Ok(())
    }

    /// Whether every agent's every step is in.
    pub fn complete(&self) -> bool {
        self.counts.iter().all(|&c| c == self.total)
    }

    /// Steps recorded by the slowest agent.
    pub fn slowest(&self) -> u64 {
        self.counts.iter().copied().min().unwrap_or(0)
    }

    /// Fills steps never received with the agent's previous state (realtime only)
    /// and returns how many there were.
    pub fn fill_gaps(&mut self) -> u64 {
        let mut missing = 0;
        for (a, got) in self.received.iter().enumerate() {
            for step in 0..got.len() {
                if !got[step] {
                    missing += 1;
                    if step > 0 {
                        self.trajectory.states[a][step] = self.trajectory.states[a][step - 1];
                    }
                }
            }
        }
        missing
    }
}
