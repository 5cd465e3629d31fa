//! The recorded run: every agent's pose and applied twist at every step
//! ([`Trajectory`]), what each state was computed from ([`Input`]), and the memory a
//! run needs ([`memory`]).

mod errors;
mod input;
pub mod memory;

use crate::control::kinematics::propagate;
use crate::scenario::{Parent, Scenario};
pub use errors::VehicleErrors;
use formation_lie::{LieGroup, Se2};
pub use input::{COASTED_WHILE_DOWN, Input, InputSource, NO_PARENT_SAMPLE};
use memory::{MemoryError, try_filled};

/// One agent at one step: its pose at t_i and the twist it holds over [t_i, t_i + dt).
///
/// Written once over the group; `State` alone is the SE(2) state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State<G: LieGroup = Se2> {
    pub pose: G,
    pub twist: G::Tangent,
}

/// [`State::empty`] on SE(2).
impl Default for State {
    fn default() -> Self {
        State::empty()
    }
}

impl<G: LieGroup> State<G> {
    /// The identity pose with zero twist (the record's empty state).
    pub fn empty() -> Self {
        State {
            pose: G::identity(),
            twist: G::Tangent::default(),
        }
    }

    /// The state one step after `self` when nothing was recorded for that step:
    /// moved on with its twist over `dt`, the twist held (what a vehicle does with no
    /// new command; how the monitor fills a step that never reached it).
    pub fn coasted(&self, dt: f64) -> State<G> {
        State {
            pose: propagate(&self.pose, self.twist, dt),
            twist: self.twist,
        }
    }
}

/// The whole run. Agent 0 is the reference; agent `k + 1` is `scenario.vehicles[k]`.
///
/// Written once over the group; `Trajectory` alone is an SE(2) run.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory<G: LieGroup = Se2> {
    /// Ids in agent order: "reference", then the vehicles in file order.
    pub ids: Vec<String>,
    /// `states[agent][step]`, steps 0 ..= steps_total.
    pub states: Vec<Vec<State<G>>>,
    pub t0: f64,
    pub dt: f64,
}

impl<G: LieGroup> Trajectory<G> {
    /// An empty record sized for the scenario (every state the identity with zero
    /// twist), or [`MemoryError::OutOfMemory`] if the memory cannot be had.
    pub fn try_new(scenario: &Scenario<G>) -> Result<Self, MemoryError> {
        let steps = usize::try_from(scenario.steps_total)
            .ok()
            .and_then(|s| s.checked_add(1))
            .ok_or(MemoryError::OutOfMemory {
                what: "the trajectory",
                bytes: u64::MAX,
            })?;
        let mut ids = vec!["reference".to_string()];
        ids.extend(scenario.vehicles.iter().map(|v| v.id.clone()));
        let mut states = try_filled(ids.len(), Vec::new(), "the trajectory")?;
        for agent in &mut states {
            *agent = try_filled(steps, State::empty(), "the trajectory")?;
        }
        Ok(Trajectory {
            states,
            ids,
            t0: scenario.t0,
            dt: scenario.dt,
        })
    }

    /// [`try_new`](Self::try_new) for records known to be small (tests, benchmarks):
    /// like any `Vec`, it aborts the process if the memory cannot be had.
    pub fn new(scenario: &Scenario<G>) -> Self {
        let steps = scenario.steps_total as usize + 1;
        let mut ids = vec!["reference".to_string()];
        ids.extend(scenario.vehicles.iter().map(|v| v.id.clone()));
        Trajectory {
            states: vec![vec![State::empty(); steps]; ids.len()],
            ids,
            t0: scenario.t0,
            dt: scenario.dt,
        }
    }

    /// Number of recorded steps (steps_total + 1).
    pub fn len(&self) -> usize {
        self.states.first().map_or(0, Vec::len)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Time of step `i`, computed as the simulator does.
    pub fn time(&self, step: usize) -> f64 {
        self.t0 + step as f64 * self.dt
    }
}

impl Trajectory {
    /// The agent index of a vehicle's parent (the same on every group).
    pub fn parent_agent(parent: Parent) -> usize {
        match parent {
            Parent::Reference => 0,
            Parent::Vehicle(j) => j + 1,
        }
    }
}
