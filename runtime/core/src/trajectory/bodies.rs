//! What the vehicles' bodies did in a run (recorded when any body is not ideal): per
//! agent per step the pose the vehicle measured and the twist its actuators applied,
//! and per agent how long it was saturated and how many measurements it lost.
//!
//! When every vehicle's sensor is exact (no delay, no pose noise, no dropout), each
//! measured pose is the true pose, which the trajectory already holds: the record then
//! keeps the applied twists alone ([`BodyRecord::Applied`]), less than half the memory
//! a run with bodies writes besides its trajectory (SE(2): 24 bytes a cell, not 56).

use super::memory::MemoryError;
use super::{AgentSteps, State, Trajectory};
use crate::scenario::Scenario;
use formation_lie::LieGroup;

/// The bodies' record.
#[derive(Debug, Clone, PartialEq)]
pub struct Bodies<G: LieGroup> {
    pub record: BodyRecord<G>,
    /// Per agent, the steps during which an applied component was clamped.
    pub saturated_steps: Vec<u64>,
    /// Per agent, the measurements lost.
    pub dropped: Vec<u64>,
}

/// Per agent per step what a body measured and applied (the reference, which has no
/// body: its true pose and twist).
#[derive(Debug, Clone, PartialEq)]
pub enum BodyRecord<G: LieGroup> {
    /// Some vehicle's sensor is not exact: `State { pose: m_i, twist: u_i }`.
    Measured(Trajectory<G>),
    /// Every sensor is exact: `u_i` alone (`m_i` is the trajectory's true pose `g_i`).
    Applied(AgentSteps<G::Tangent>),
}

impl<G: LieGroup> Bodies<G> {
    /// An empty record sized for the scenario, or [`MemoryError::OutOfMemory`].
    pub fn try_new(scenario: &Scenario<G>) -> Result<Self, MemoryError> {
        let what = "the bodies' record";
        let record = if scenario.has_exact_sensors() {
            BodyRecord::Applied(AgentSteps::try_filled(
                scenario,
                G::Tangent::default(),
                what,
            )?)
        } else {
            BodyRecord::Measured(Trajectory::try_filled(scenario, State::empty(), what)?)
        };
        Ok(Self::of(scenario, record))
    }

    /// [`try_new`](Self::try_new) for records known to be small (tests,
    /// benchmarks): like any `Vec`, it aborts the process if the memory cannot be had.
    pub fn new(scenario: &Scenario<G>) -> Self {
        Self::of(
            scenario,
            if scenario.has_exact_sensors() {
                BodyRecord::Applied(AgentSteps::filled(scenario, G::Tangent::default()))
            } else {
                BodyRecord::Measured(Trajectory::new(scenario))
            },
        )
    }

    fn of(scenario: &Scenario<G>, record: BodyRecord<G>) -> Self {
        let agents = scenario.vehicles.len() + 1;
        Bodies {
            record,
            saturated_steps: vec![0; agents],
            dropped: vec![0; agents],
        }
    }

    /// Records agent `agent`'s measured pose and applied twist at `step` (the pose is
    /// kept only when some sensor is not exact; otherwise it is the true pose).
    #[inline]
    pub fn set(&mut self, agent: usize, step: usize, measured: G, applied: G::Tangent) {
        match &mut self.record {
            BodyRecord::Measured(m) => {
                m[agent][step] = State {
                    pose: measured,
                    twist: applied,
                }
            }
            BodyRecord::Applied(u) => u[agent][step] = applied,
        }
    }

    /// The pose `agent` measured at `step`, of the run whose true record is
    /// `trajectory`.
    pub fn measured_pose<'a>(
        &'a self,
        trajectory: &'a Trajectory<G>,
        agent: usize,
        step: usize,
    ) -> &'a G {
        &self.measured_poses(trajectory)[agent][step].pose
    }

    /// `State { pose: m_i, twist: u_i }` of `agent` at `step`, of the run whose true
    /// record is `trajectory` (a row of `plant.csv`).
    pub fn state(&self, trajectory: &Trajectory<G>, agent: usize, step: usize) -> State<G> {
        match &self.record {
            BodyRecord::Measured(m) => m[agent][step],
            BodyRecord::Applied(u) => State {
                pose: trajectory[agent][step].pose,
                twist: u[agent][step],
            },
        }
    }

    /// A record whose **poses** are the measured ones (the figures draw them): the
    /// measured record, or `trajectory` itself when every sensor is exact. Its twists
    /// are then the commanded ones; the applied twists are [`state`](Self::state)'s.
    pub fn measured_poses<'a>(&'a self, trajectory: &'a Trajectory<G>) -> &'a Trajectory<G> {
        match &self.record {
            BodyRecord::Measured(m) => m,
            BodyRecord::Applied(_) => trajectory,
        }
    }
}
