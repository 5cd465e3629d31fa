//! What the vehicles' bodies did in a run (recorded when any body is not ideal): per
//! agent per step the pose the vehicle measured and the twist its actuators applied,
//! and per agent how long it was saturated and how many measurements it lost.

use super::memory::MemoryError;
use super::{State, Trajectory};
use crate::scenario::Scenario;
use formation_lie::LieGroup;

/// The bodies' record. `measured[agent][step]` is `State { pose: m_i, twist: u_i }`
/// (the reference, which has no body: its true pose and twist).
#[derive(Debug, Clone, PartialEq)]
pub struct Bodies<G: LieGroup> {
    pub measured: Trajectory<G>,
    /// Per agent, the steps during which an applied component was clamped.
    pub saturated_steps: Vec<u64>,
    /// Per agent, the measurements lost.
    pub dropped: Vec<u64>,
}

impl<G: LieGroup> Bodies<G> {
    /// An empty record sized for the scenario, or [`MemoryError::OutOfMemory`].
    pub fn try_new(scenario: &Scenario<G>) -> Result<Self, MemoryError> {
        let measured = Trajectory::try_filled(scenario, State::empty(), "the bodies' record")?;
        let agents = measured.ids.len();
        Ok(Bodies {
            measured,
            saturated_steps: vec![0; agents],
            dropped: vec![0; agents],
        })
    }
}
