//! The single-process simulator: every vehicle of the tree stepped in one loop.
//!
//! This is the reference result of a scenario. The multi-process runtime evaluates
//! the same [`Controller`](crate::control::Controller) and the same
//! [`propagate`](crate::control::kinematics::propagate) in each vehicle's process,
//! and in deterministic mode must reproduce this trajectory bit for bit.
//!
//! A realtime run is computed again from its record by [`replay`], with the pieces
//! its vehicle processes step with: [`Stepper`] and [`parent_input`].

mod parent_input;
mod replay;
mod stepper;

pub use parent_input::{initial_state, parent_input};
pub use replay::{ReplayError, replay};
pub use stepper::{Stepped, Stepper};

use crate::control::kinematics::propagate;
use crate::scenario::Scenario;
use crate::trajectory::memory::MemoryError;
use crate::trajectory::{State, Trajectory};
use formation_lie::LieGroup;

/// Runs the scenario from t0 to t_end.
///
/// At step i the reference holds its constant twist; each vehicle, parents first,
/// evaluates its law on its own pose and its parent's pose and twist of step i;
/// then every pose is propagated over dt with the held twist.
///
/// Written once over the group: SE(2) and SE(3) scenarios run through the same loop.
///
/// The record is allocated as [`Trajectory::new`] does (aborting if memory runs
/// out); runs of any size use [`try_simulate`].
pub fn simulate<G: LieGroup>(scenario: &Scenario<G>) -> Trajectory<G> {
    run(scenario, Trajectory::new(scenario))
}

/// [`simulate`], with the record allocated fallibly: [`MemoryError::OutOfMemory`]
/// instead of an abort when it does not fit.
pub fn try_simulate<G: LieGroup>(scenario: &Scenario<G>) -> Result<Trajectory<G>, MemoryError> {
    Ok(run(scenario, Trajectory::try_new(scenario)?))
}

fn run<G: LieGroup>(scenario: &Scenario<G>, mut trajectory: Trajectory<G>) -> Trajectory<G> {
    let controllers: Vec<_> = (0..scenario.vehicles.len())
        .map(|k| scenario.controller(k))
        .collect();
    let parents: Vec<_> = scenario.vehicles.iter().map(|v| v.parent.agent()).collect();
    let dt = scenario.dt;
    let mut poses: Vec<_> = std::iter::once(scenario.reference.pose)
        .chain(scenario.vehicles.iter().map(|v| v.pose))
        .collect();
    let mut twists = vec![scenario.reference.twist; poses.len()];
    for step in 0..=scenario.steps_total {
        for &k in &scenario.order {
            let p = parents[k];
            twists[k + 1] = controllers[k].twist(step, &poses[k + 1], &poses[p], twists[p]);
        }
        for (agent, (pose, twist)) in poses.iter_mut().zip(&twists).enumerate() {
            trajectory[agent][step as usize] = State {
                pose: *pose,
                twist: *twist,
            };
            *pose = propagate(pose, *twist, dt);
        }
    }
    trajectory
}
