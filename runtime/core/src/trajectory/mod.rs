//! The recorded run: every agent's pose and applied twist at every step
//! ([`Trajectory`], an [`AgentSteps`] of [`State`]s), what each state was computed from ([`Input`]), and the memory a
//! run needs ([`memory`]).

mod bodies;
mod errors;
mod input;
pub mod memory;
mod steps;

use crate::control::kinematics::propagate;
use crate::scenario::Scenario;
pub use bodies::{Bodies, BodyRecord};
pub use errors::VehicleErrors;
use formation_lie::LieGroup;
pub use input::{COASTED_WHILE_DOWN, Input, InputSource, NO_PARENT_SAMPLE};
use memory::MemoryError;
pub use steps::{AgentSteps, scenario_steps};

/// One agent at one step: its pose at t_i and the twist it holds over [t_i, t_i + dt).
///
/// Written once over the group.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State<G: LieGroup> {
    pub pose: G,
    pub twist: G::Tangent,
}

/// [`State::empty`].
impl<G: LieGroup> Default for State<G> {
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

/// The whole run. Agent 0 is the reference; agent `k + 1` is `scenario.vehicles[k]`;
/// `trajectory[agent][step]` is its state at step 0 ..= steps_total.
///
/// Written once over the group.
pub type Trajectory<G> = AgentSteps<State<G>>;

impl<G: LieGroup> Trajectory<G> {
    /// An empty record sized for the scenario (every state the identity with zero
    /// twist), or [`MemoryError::OutOfMemory`] if the memory cannot be had.
    pub fn try_new(scenario: &Scenario<G>) -> Result<Self, MemoryError> {
        AgentSteps::try_filled(scenario, State::empty(), "the trajectory")
    }

    /// [`try_new`](Self::try_new) for records known to be small (tests, benchmarks):
    /// like any `Vec`, it aborts the process if the memory cannot be had.
    pub fn new(scenario: &Scenario<G>) -> Self {
        AgentSteps::filled(scenario, State::empty())
    }
}
