//! How well a recorded run met its formation, per vehicle: the formation error
//! `|log(e*^-1 g_j^-1 g_k)|` at tf and at the end, and the cost (9) up to tf. The
//! report of a run (`formation-record`) is written from these.

use super::Trajectory;
use crate::control::cost::{cost, cost_rate};
use crate::control::kinematics::formation_error;
use crate::scenario::Scenario;
use formation_lie::LieGroup;

/// One vehicle's errors over a recorded run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleErrors {
    /// The formation error at tf (what the tolerance judges).
    pub terminal_error: f64,
    /// The formation error at the run's last step.
    pub final_error: f64,
    /// The cost (9) from t0 to tf, the relative twist's squared norm integrated.
    pub cost: f64,
}

impl<G: LieGroup> Trajectory<G> {
    /// Vehicle `k`'s formation error at step `i` against its parent in `scenario`.
    pub fn formation_error(&self, scenario: &Scenario<G>, k: usize, i: usize) -> f64 {
        let v = &scenario.vehicles[k];
        let own = &self[k + 1];
        let parent = &self[v.parent.agent()];
        formation_error(&v.desired, &parent[i].pose, &own[i].pose)
    }

    /// Every vehicle's errors, in the scenario's order. Written once over the group:
    /// the formation error is the group's `|log|`, the cost the group's squared norm
    /// of the relative twist.
    pub fn vehicle_errors(&self, scenario: &Scenario<G>) -> Vec<VehicleErrors> {
        let tf_step = scenario.steps_to_tf as usize;
        let last = scenario.steps_total as usize;
        (0..scenario.vehicles.len())
            .map(|k| {
                let own = &self[k + 1];
                let parent = &self[scenario.vehicles[k].parent.agent()];
                VehicleErrors {
                    terminal_error: self.formation_error(scenario, k, tf_step),
                    final_error: self.formation_error(scenario, k, last),
                    cost: cost(
                        scenario.dt,
                        (0..tf_step).map(|i| {
                            cost_rate(&parent[i].pose, &own[i].pose, parent[i].twist, own[i].twist)
                        }),
                    ),
                }
            })
            .collect()
    }
}
