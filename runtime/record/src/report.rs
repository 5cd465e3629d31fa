//! `report.json`: per-vehicle terminal error at tf, final error, cost (9) and
//! lateral velocity, judged against the scenario's tolerance.

use super::finite::{NotFinite, check_finite};
use super::group::RecordGroup;
use super::{RuntimeStats, Trajectory};
use formation_core::control::kinematics::formation_error;
use formation_core::scenario::Scenario;
use formation_core::trajectory::Bodies;
use formation_lie::GroupKind;
use serde::{Deserialize, Serialize};

/// e* on SE(2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Desired {
    pub x: f64,
    pub y: f64,
    pub theta: f64,
}

/// e* on SE(3): the position and the unit quaternion (Hamilton, scalar first) with
/// `qw >= 0`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Desired3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub qw: f64,
    pub qx: f64,
    pub qy: f64,
    pub qz: f64,
}

/// e* with the fields of the run's group (written as the bare object).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum DesiredPose {
    Se2(Desired),
    Se3(Desired3),
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VehicleReport {
    pub id: String,
    pub parent: String,
    /// e* with its heading resolved (eq. 30/31 where asked for).
    pub desired: DesiredPose,
    /// |log(e*^-1 g_j^-1 g_k)| at tf.
    pub terminal_error: f64,
    /// The same at t_end.
    pub final_error: f64,
    /// J_k = 1/2 sum_{t_i < tf} |xi_e(t_i)|^2 dt, the discrete cost (9).
    pub cost: f64,
    /// max |vy| (SE(3): max |(vy, vz)|) of the vehicle's own twist for t >= tf.
    pub max_lateral_after_tf: f64,
    /// Times the vehicle's process was restarted.
    pub restarts: u32,
    /// Times its stream stalled (a stopped or hung process), and for how long in all.
    #[serde(default)]
    pub stalls: u32,
    #[serde(default)]
    pub stall_s: f64,
    /// Wall time its process was down (death to publishing again), over all restarts.
    #[serde(default)]
    pub downtime_s: f64,
    /// Dead for good (reparent policy): not judged.
    #[serde(default)]
    pub lost: bool,
    /// Samples from it that receivers rejected (malformed or out of order).
    #[serde(default)]
    pub rejected: u64,
    /// What its body did (see [`Report::add_bodies`]): written when the scenario gives
    /// any vehicle a body that is not ideal, for every vehicle then.
    /// `|log(e*^-1 m_j^-1 m_k)|` at tf: the error as the vehicle and its parent
    /// measured their poses (the reference's is its true pose).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub measured_terminal_error: Option<f64>,
    /// The largest absolute component of the commanded twist over the whole run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub peak_twist: Option<f64>,
    /// Scenario seconds during which an applied component was clamped to `max_twist`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub saturated_s: Option<f64>,
    /// Measurements lost (and predicted instead).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dropped: Option<u64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// The run's group; written for SE(3) only, so that SE(2) reports are as they
    /// always were (a report without it is SE(2)).
    #[serde(skip_serializing_if = "GroupKind::is_se2", default)]
    pub group: GroupKind,
    pub scenario: String,
    /// "simulate", "deterministic" or "realtime".
    pub mode: String,
    pub law: String,
    pub discretization: String,
    pub passed: bool,
    pub tolerance: f64,
    pub vehicles: Vec<VehicleReport>,
    /// What the supervisor did (faults injected or seen, restarts); filled by the launcher.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub supervision: Option<serde_json::Value>,
    /// Filled by the multi-process runtime's monitor.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub runtime: Option<RuntimeStats>,
    /// A multi-host run: each host, its agents, and its clock against the reference's
    /// host's; filled by the monitor's host's launcher.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub hosts: Option<serde_json::Value>,
    /// A run with ROS 2 robots: `measured: true` (the poses judged are the robots'
    /// measured ones, the only truth there is), each robot's record, the poses taken
    /// as initial ones; filled by the launcher.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub robots: Option<serde_json::Value>,
}

impl Report {
    /// The text of `report.json` (pretty JSON, as it was always written), refused when
    /// a number of the report is not finite: serde_json would write it as `null`.
    pub fn to_json(&self) -> Result<String, NotFinite> {
        check_finite(self, "report")?;
        serde_json::to_string_pretty(self).map_err(|e| NotFinite::Unwritable(e.to_string()))
    }

    /// Judges the run again: every vehicle not lost within the tolerance.
    pub fn rejudge(&mut self) {
        self.passed = self
            .vehicles
            .iter()
            .filter(|v| !v.lost)
            .all(|v| v.terminal_error <= self.tolerance);
    }

    /// Evaluates a recorded run of `scenario` (its errors are the trajectory's
    /// [`vehicle_errors`](Trajectory::vehicle_errors)).
    pub fn evaluate<G: RecordGroup>(
        scenario: &Scenario<G>,
        trajectory: &Trajectory<G>,
        mode: &str,
    ) -> Report {
        let tf_step = scenario.steps_to_tf as usize;
        let last = scenario.steps_total as usize;
        let vehicles: Vec<_> = scenario
            .vehicles
            .iter()
            .zip(trajectory.vehicle_errors(scenario))
            .enumerate()
            .map(|(k, (v, errors))| {
                let own = &trajectory[k + 1];
                let max_lateral_after_tf = own[tf_step..=last]
                    .iter()
                    .map(|s| G::lateral_speed(s.twist))
                    .fold(0.0, f64::max);
                VehicleReport {
                    id: v.id.clone(),
                    parent: scenario.parent_id(v.parent).to_string(),
                    desired: G::desired(&v.desired),
                    terminal_error: errors.terminal_error,
                    final_error: errors.final_error,
                    cost: errors.cost,
                    max_lateral_after_tf,
                    restarts: 0,
                    stalls: 0,
                    stall_s: 0.0,
                    downtime_s: 0.0,
                    lost: false,
                    rejected: 0,
                    measured_terminal_error: None,
                    peak_twist: None,
                    saturated_s: None,
                    dropped: None,
                }
            })
            .collect();
        let passed = vehicles
            .iter()
            .all(|v| v.terminal_error <= scenario.tolerance);
        Report {
            group: G::KIND,
            scenario: scenario.name.clone(),
            mode: mode.to_string(),
            law: scenario.law.kind.name().to_string(),
            discretization: scenario.law.discretization.name().to_string(),
            passed,
            tolerance: scenario.tolerance,
            vehicles,
            runtime: None,
            hosts: None,
            robots: None,
            supervision: None,
        }
    }
}

impl Report {
    /// Fills each vehicle's body figures (`measured_terminal_error`, `peak_twist`,
    /// `saturated_s`, `dropped`) from the bodies' record of the run of
    /// `scenario` (`trajectory` holds its commanded twists).
    pub fn add_bodies<G: RecordGroup>(
        &mut self,
        scenario: &Scenario<G>,
        trajectory: &Trajectory<G>,
        bodies: &Bodies<G>,
    ) {
        let tf = scenario.steps_to_tf as usize;
        for (k, (v, report)) in scenario.vehicles.iter().zip(&mut self.vehicles).enumerate() {
            let a = k + 1;
            let peak_twist = trajectory[a]
                .iter()
                .flat_map(|s| (0..G::DIM).map(move |c| G::tangent_coord(s.twist, c).abs()))
                .fold(0.0, f64::max);
            report.measured_terminal_error = Some(formation_error(
                &v.desired,
                bodies.measured_pose(trajectory, v.parent.agent(), tf),
                bodies.measured_pose(trajectory, a, tf),
            ));
            report.peak_twist = Some(peak_twist);
            report.saturated_s = Some(bodies.saturated_steps[a] as f64 * scenario.dt);
            report.dropped = Some(bodies.dropped[a]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use formation_core::scenario::parse;
    use formation_lie::Se2;
    use std::path::Path;

    const SCENARIO: &str = r#"
name = "report-json"
t0 = 0.0
tf = 0.05
dt = 0.01
[law]
kind = "switching"
[reference]
pose = { x = 0.0, y = 0.0, theta = 1.0 }
twist = { vx = 1.0, vy = 0.0, omega = -0.15 }
[[vehicles]]
id = "v1"
parent = "reference"
pose = { x = -4.0, y = 4.0, theta = 0.3 }
desired = { x = -1.0, y = 2.0, theta = 0.0 }
"#;

    fn report() -> Report {
        let s = parse(SCENARIO, Path::new("report-json.toml")).expect("scenario");
        let trajectory: Trajectory<Se2> = formation_core::sim::simulate(&s);
        Report::evaluate(&s, &trajectory, "simulate")
    }

    #[test]
    fn a_finite_report_is_written_as_serde_json_writes_it() {
        let r = report();
        let text = r.to_json().expect("finite");
        assert_eq!(text, serde_json::to_string_pretty(&r).expect("json"));
        assert!(!text.contains("null"), "{text}");
    }

    #[test]
    fn a_number_that_is_not_finite_is_never_written_as_null() {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut r = report();
            r.vehicles[0].terminal_error = bad;
            let e = r.to_json().expect_err("not finite");
            assert!(
                e.to_string()
                    .starts_with("report.vehicles[0].terminal_error = "),
                "{e}"
            );
            assert_eq!(
                formation_core::failure::Failure::kind(&e),
                formation_core::failure::FailureKind::Runtime
            );
            // Every number of the report is checked, e* and the tolerance too.
            let mut r = report();
            r.tolerance = bad;
            assert!(r.to_json().is_err());
            let mut r = report();
            if let DesiredPose::Se2(d) = &mut r.vehicles[0].desired {
                d.theta = bad;
            }
            let e = r.to_json().expect_err("e*");
            assert!(
                e.to_string()
                    .starts_with("report.vehicles[0].desired.theta = "),
                "{e}"
            );
        }
    }
}
