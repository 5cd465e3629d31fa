//! Puts every agent's received states into the run's trajectory, step by step.

use formation_runtime::RunGroup;
use formation_runtime::record::memory::{MemoryError, try_filled};
use formation_runtime::record::{Input, InputSource, NOT_RECEIVED, State, Trajectory};
use formation_runtime::scenario::Scenario;
use formation_runtime::transport::StateSample;

/// Per-agent receive bookkeeping around the trajectory being recorded.
pub struct Recorder<G: RunGroup> {
    pub trajectory: Trajectory<G>,
    received: Vec<Vec<bool>>,
    /// Per agent: number of distinct steps recorded so far.
    pub counts: Vec<u64>,
    /// Per agent and step: the vehicle-side input (parent step used, its age), as
    /// the state message stated it (see [`Input::of_vehicle_message`]).
    pub inputs: Vec<Vec<(u64, u64)>>,
    /// Realtime: per agent and step, when the monitor took the state from the stream
    /// (scenario timeline, ns; [`NOT_RECEIVED`] for none). Empty in deterministic mode.
    received_ns: Vec<Vec<u64>>,
    pub rejected: Vec<u64>,
    /// Per agent: the newest step received (realtime stall detection).
    pub newest: Vec<Option<u64>>,
    dt: f64,
    total: u64,
}

impl<G: RunGroup> Recorder<G> {
    /// Sized for the whole run, allocated fallibly (the big arrays grow as agents x
    /// steps; see `formation_runtime::record::memory`); `realtime` also keeps when
    /// each state was taken.
    pub fn new(scenario: &Scenario<G>, realtime: bool) -> Result<Recorder<G>, MemoryError> {
        let trajectory = Trajectory::try_new(scenario)?;
        let agents = trajectory.ids.len();
        let steps = trajectory.len();
        Ok(Recorder {
            trajectory,
            received: per_agent(agents, steps, false, "the monitor's received flags")?,
            counts: vec![0; agents],
            inputs: per_agent(
                agents,
                steps,
                (formation_runtime::record::NO_PARENT_SAMPLE, 0),
                "the monitor's input records",
            )?,
            received_ns: if realtime {
                per_agent(agents, steps, NOT_RECEIVED, "the monitor's receive times")?
            } else {
                Vec::new()
            },
            rejected: vec![0; agents],
            newest: vec![None; agents],
            dt: scenario.dt,
            total: steps as u64,
        })
    }

    /// Records one state of agent `a` (malformed ones are counted and dropped).
    pub fn record(&mut self, a: usize, msg: &G::Msg) {
        if msg.check().is_err() || msg.step() >= self.total {
            self.rejected[a] += 1;
            return;
        }
        let step = msg.step() as usize;
        if self.received[a][step] {
            // A stream going back to a step it already sent is out of order.
            if self.newest[a].is_some_and(|n| msg.step() < n) {
                self.rejected[a] += 1;
            }
            return;
        }
        self.trajectory[a][step] = State {
            pose: msg.pose(),
            twist: msg.twist(),
        };
        self.received[a][step] = true;
        self.counts[a] += 1;
        self.inputs[a][step] = (msg.input_step(), msg.input_age_ns());
        self.newest[a] = self.newest[a].max(Some(msg.step()));
    }

    /// As [`Recorder::record`], for a state taken from the agent's stream at
    /// `taken_ns` on the scenario's timeline (realtime).
    pub fn record_received(&mut self, a: usize, msg: &G::Msg, taken_ns: u64) {
        let before = self.counts[a];
        self.record(a, msg);
        if self.counts[a] > before {
            if let Some(at) = self.received_ns.get_mut(a) {
                at[msg.step() as usize] = taken_ns;
            }
        }
    }

    pub fn complete(&self, a: usize) -> bool {
        self.counts[a] == self.total
    }

    /// Steps recorded by the slowest of the agents `alive`.
    pub fn slowest(&self, alive: impl Iterator<Item = usize>) -> u64 {
        alive.map(|a| self.counts[a]).min().unwrap_or(self.total)
    }

    /// The steps of agent `a` not received.
    pub fn missing(&self, a: usize) -> impl Iterator<Item = u64> + '_ {
        self.received[a]
            .iter()
            .enumerate()
            .filter(|(_, got)| !**got)
            .map(|(i, _)| i as u64)
    }

    /// Fills the steps never received by coasting from the previous state with its
    /// twist (what a vehicle does with no new command) and returns how many there were.
    pub fn coast_gaps(&mut self, a: usize) -> u64 {
        let mut missing = 0;
        for step in 0..self.received[a].len() {
            if !self.received[a][step] {
                missing += 1;
                if step > 0 {
                    let prev = self.trajectory[a][step - 1];
                    self.trajectory[a][step] = prev.coasted(self.dt);
                }
            }
        }
        missing
    }
}

impl<G: RunGroup> InputSource for Recorder<G> {
    /// What the record says agent `a`'s state of `step` came from (`inputs.csv`).
    fn input(&self, a: usize, step: usize) -> Input {
        let (input_step, age_ns) = self.inputs[a][step];
        if !self.received[a][step] {
            Input::Missing
        } else if a == 0 {
            Input::Clock
        } else {
            Input::of_vehicle_message(input_step, age_ns)
        }
    }

    fn received_ns(&self, a: usize, step: usize) -> Option<u64> {
        let t = *self.received_ns.get(a)?.get(step)?;
        (t != NOT_RECEIVED).then_some(t)
    }
}

/// `steps` copies of `value` for each of `agents`, allocated fallibly.
fn per_agent<T: Clone>(
    agents: usize,
    steps: usize,
    value: T,
    what: &'static str,
) -> Result<Vec<Vec<T>>, MemoryError> {
    (0..agents)
        .map(|_| try_filled(steps, value.clone(), what))
        .collect()
}
