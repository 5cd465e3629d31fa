//! The single-process simulator: every vehicle of the tree stepped in one loop.
//!
//! This is the reference result of a scenario. The multi-process runtime evaluates
//! the same [`Controller`](crate::control::Controller) and the same
//! [`propagate`](crate::control::kinematics::propagate) in each vehicle's process,
//! and in deterministic mode must reproduce this trajectory bit for bit.
//!
//! A realtime run is computed again from its record by [`replay`], with the pieces
//! its vehicle processes step with: [`Stepper`] and [`parent_input`].

mod bodies;
mod parent_input;
mod replay;
mod stepper;

pub use bodies::true_from_published;
pub use parent_input::{initial_state, parent_input};
pub use replay::{ReplayError, replay};
pub use stepper::{Stepped, Stepper};

use crate::control::kinematics::propagate;
use crate::plant::Body;
use crate::scenario::Scenario;
use crate::trajectory::memory::MemoryError;
use crate::trajectory::{Bodies, State, Trajectory};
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
    Ok(try_simulate_bodies(scenario)?.0)
}

/// [`try_simulate`], with what the vehicles' bodies did when any body is not ideal
/// (`None` otherwise: then every measured pose is the true pose and every applied
/// twist the commanded one).
pub fn try_simulate_bodies<G: LieGroup>(
    scenario: &Scenario<G>,
) -> Result<(Trajectory<G>, Option<Bodies<G>>), MemoryError> {
    let trajectory = Trajectory::try_new(scenario)?;
    if !scenario.has_plants() {
        return Ok((run(scenario, trajectory), None));
    }
    let mut bodies = Bodies::try_new(scenario)?;
    let trajectory = run_bodies(scenario, trajectory, &mut bodies);
    Ok((trajectory, Some(bodies)))
}

fn run<G: LieGroup>(scenario: &Scenario<G>, mut trajectory: Trajectory<G>) -> Trajectory<G> {
    if scenario.has_plants() {
        let mut bodies = Bodies::new(scenario);
        return run_bodies(scenario, trajectory, &mut bodies);
    }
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

/// [`run`] with every vehicle's body between its law and its pose (see
/// [`crate::plant`]): each vehicle's law is evaluated on the pose it measured and on
/// its parent's published state, the pose it measured and the twist it commanded (the
/// reference's true ones); the trajectory holds the true poses and the commanded
/// twists, `bodies` the measured poses (unless every sensor is exact) and the applied
/// twists.
fn run_bodies<G: LieGroup>(
    scenario: &Scenario<G>,
    mut trajectory: Trajectory<G>,
    bodies: &mut Bodies<G>,
) -> Trajectory<G> {
    let controllers: Vec<_> = (0..scenario.vehicles.len())
        .map(|k| scenario.controller(k))
        .collect();
    let parents: Vec<_> = scenario.vehicles.iter().map(|v| v.parent.agent()).collect();
    let dt = scenario.dt;
    let mut plants: Vec<Body<G>> = scenario
        .vehicles
        .iter()
        .map(|v| Body::new(v.plant, &v.id, v.pose, dt))
        .collect();
    let reference = scenario.reference.twist;
    let mut reference_pose = scenario.reference.pose;
    let mut published = vec![State::empty(); scenario.vehicles.len() + 1];
    for step in 0..=scenario.steps_total {
        let i = step as usize;
        let own = State {
            pose: reference_pose,
            twist: reference,
        };
        published[0] = own;
        trajectory[0][i] = own;
        bodies.set(0, i, own.pose, own.twist);
        for &k in &scenario.order {
            let parent = published[parents[k]];
            let b = plants[k].step(|m| controllers[k].twist(step, m, &parent.pose, parent.twist));
            let a = k + 1;
            published[a] = State {
                pose: b.measured,
                twist: b.commanded,
            };
            trajectory[a][i] = State {
                pose: b.pose,
                twist: b.commanded,
            };
            bodies.set(a, i, b.measured, b.applied);
            bodies.saturated_steps[a] += u64::from(b.saturated);
            bodies.dropped[a] += u64::from(b.dropped);
        }
        reference_pose = propagate(&reference_pose, reference, dt);
    }
    trajectory
}
