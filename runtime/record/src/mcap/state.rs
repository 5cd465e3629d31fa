//! What `/formation/<id>/state` says of a vehicle at each step besides its row: its
//! formation error and its cost so far, computed from the [`Rows`] (the poses of the
//! trajectory file's numbers: SE(2) `Se2::new(x, y, theta)`, SE(3) the position and
//! the quaternion as written) with the report's functions, on any group.

use crate::rows::{PoseRow, Rows};
use crate::{RecordGroup, Report};
use formation_core::control::cost::cost_rate;
use formation_core::control::kinematics::formation_error;
use formation_core::scenario::Scenario;

/// Per vehicle: whom it is judged against, and its running cost.
#[derive(Debug, Clone)]
pub struct VehicleTrack<G: RecordGroup> {
    /// The agent index of the vehicle.
    pub agent: usize,
    /// The agent index of its parent.
    pub parent: usize,
    /// e*, the desired configuration relative to the parent.
    pub desired: G,
    /// sum over the steps so far (before tf) of |xi_e|^2.
    sum: f64,
}

/// A vehicle's error and cost so far at one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Judged {
    pub error: f64,
    pub cost: f64,
}

/// The tracks of every vehicle, in file order. Each vehicle is judged against the
/// parent its report names: its parent in the scenario, or the one it was given
/// when the tree was reparented (with the report's composed `desired`).
pub fn tracks<G: RecordGroup>(
    scenario: &Scenario<G>,
    report: &Report,
    ids: &[String],
) -> Vec<VehicleTrack<G>> {
    scenario
        .vehicles
        .iter()
        .enumerate()
        .map(|(k, v)| {
            let own = v.parent.agent();
            let moved = report
                .vehicles
                .iter()
                .find(|r| r.id == v.id && r.parent != scenario.parent_id(v.parent))
                .and_then(|r| {
                    let p = ids.iter().position(|id| *id == r.parent)?;
                    Some((p, G::from_desired(&r.desired)?))
                });
            let (parent, desired) = moved.unwrap_or((own, v.desired));
            VehicleTrack {
                agent: k + 1,
                parent,
                desired,
                sum: 0.0,
            }
        })
        .collect()
}

impl<G: RecordGroup> VehicleTrack<G> {
    /// The error at `step` and the cost of the steps before it (before tf: steps
    /// `0 .. min(step, tf_step)`), then adds this step's term if it is before tf.
    /// Steps must come in order from 0.
    pub fn step<R: Rows<G> + ?Sized>(
        &mut self,
        rows: &R,
        step: usize,
        tf_step: usize,
        dt: f64,
    ) -> Judged {
        let (own, parent) = (rows.row(self.agent, step), rows.row(self.parent, step));
        let (g, gp) = (own.pose(), parent.pose());
        let judged = Judged {
            error: formation_error(&self.desired, &gp, &g),
            cost: 0.5 * dt * self.sum,
        };
        if step < tf_step {
            self.sum += cost_rate(&gp, &g, parent.twist(), own.twist());
        }
        judged
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Trajectory;
    use formation_lie::Se2;

    #[test]
    fn the_cost_from_tf_on_is_the_reports_and_the_error_at_tf_its_terminal_error() {
        let s = formation_core::scenario::load(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../scenarios/paper-example-3.toml"
        )))
        .expect("scenario");
        let trajectory: Trajectory<Se2> = formation_core::sim::simulate(&s);
        let report = Report::evaluate(&s, &trajectory, "simulate");
        let mut tracks = tracks(&s, &report, &trajectory.ids);
        let tf = s.steps_to_tf as usize;
        for step in 0..Rows::len(&trajectory) {
            for (t, r) in tracks.iter_mut().zip(&report.vehicles) {
                let j = t.step(&trajectory, step, tf, s.dt);
                if step == 0 {
                    assert_eq!(j.cost, 0.0);
                }
                if step >= tf {
                    // The rows' rotations are recomputed from the heading: equal to
                    // the report's (full rotation) to rounding.
                    assert!(
                        (j.cost - r.cost).abs() <= 1e-12 * r.cost,
                        "{} {}",
                        j.cost,
                        r.cost
                    );
                }
                if step == tf {
                    assert!((j.error - r.terminal_error).abs() < 1e-12);
                }
            }
        }
    }

    #[test]
    fn on_se3_the_error_at_tf_is_the_reports_terminal_error_and_the_cost_its_cost() {
        use formation_core::scenario::AnyScenario;
        use formation_lie::Se3;
        let path = std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../scenarios/se3-helix-4.toml"
        ));
        let Ok(AnyScenario::Se3(s)) = formation_core::scenario::load_any(path) else {
            panic!("se3-helix-4 is an SE(3) scenario");
        };
        let trajectory: Trajectory<Se3> = formation_core::sim::simulate(&s);
        let report = Report::evaluate(&s, &trajectory, "simulate");
        let mut tracks = tracks(&s, &report, &trajectory.ids);
        assert_eq!(
            tracks.iter().map(|t| t.parent).collect::<Vec<_>>(),
            [0, 1, 1, 3],
            "v1 follows the reference, v2 and v3 follow v1, v4 follows v3"
        );
        let tf = s.steps_to_tf as usize;
        let last = Rows::len(&trajectory) - 1;
        for step in 0..=last {
            for (t, r) in tracks.iter_mut().zip(&report.vehicles) {
                let j = t.step(&trajectory, step, tf, s.dt);
                if step == tf {
                    assert!(
                        (j.error - r.terminal_error).abs() < 1e-12,
                        "{}: {} vs {}",
                        r.id,
                        j.error,
                        r.terminal_error
                    );
                    assert!(j.error > 0.0, "{}: a real error, not a zero", r.id);
                }
                if step == last {
                    assert!((j.error - r.final_error).abs() < 1e-12, "{}", r.id);
                }
                if step >= tf {
                    assert!(
                        (j.cost - r.cost).abs() <= 1e-12 * r.cost,
                        "{}: {} vs {}",
                        r.id,
                        j.cost,
                        r.cost
                    );
                }
            }
        }
    }
}
