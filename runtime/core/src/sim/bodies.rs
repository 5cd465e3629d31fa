//! A run recorded from what its vehicles published, turned into its true trajectory.
//!
//! A vehicle with a body publishes what it knows, its measured pose and its commanded
//! twist. Its true poses follow from the commands alone, through the body's actuators
//! ([`Actuator::replay`], the code the vehicle moved with), and which measurements it
//! lost from the scenario's draws ([`Draws::dropped`]): so the monitor records the true
//! trajectory without a true pose ever crossing the run.

use crate::plant::{Actuator, Draws};
use crate::scenario::Scenario;
use crate::trajectory::memory::MemoryError;
use crate::trajectory::{Bodies, Trajectory};
use formation_lie::LieGroup;

/// Turns `published` (every agent's published state at every step) into the true
/// trajectory in place, and returns the bodies' record: each vehicle's measured pose
/// (unless every sensor is exact: then it is the true pose, which the trajectory
/// holds) and applied twist. Without bodies that are not ideal, `None` and nothing
/// changes.
pub fn true_from_published<G: LieGroup>(
    scenario: &Scenario<G>,
    published: &mut Trajectory<G>,
) -> Result<Option<Bodies<G>>, MemoryError> {
    if !scenario.has_plants() {
        return Ok(None);
    }
    let mut bodies = Bodies::try_new(scenario)?;
    for i in 0..published.len() {
        let own = published[0][i];
        bodies.set(0, i, own.pose, own.twist);
    }
    for (k, v) in scenario.vehicles.iter().enumerate() {
        let a = k + 1;
        let commands: Vec<G::Tangent> = published[a].iter().map(|s| s.twist).collect();
        let replayed = Actuator::replay(v.plant, &v.id, v.pose, scenario.dt, commands);
        let draws = Draws::new(v.plant.seed, &v.id);
        for (i, done) in replayed.enumerate() {
            let measured = published[a][i].pose;
            bodies.set(a, i, measured, done.applied);
            published[a][i].pose = done.pose;
            bodies.saturated_steps[a] += u64::from(done.saturated);
            bodies.dropped[a] += u64::from(draws.dropped(i as u64, v.plant.dropout));
        }
    }
    Ok(Some(bodies))
}
