//! Test fixture on SE(3): the SE(2) fixture's tree lifted into space. Every vehicle
//! starts at its planar position and heading (as yaw) plus a height and roll and pitch
//! errors of its own, its desired offset gains a height, and the reference climbs a
//! helix (`vx = 1`, `vz = 0.2`) turning at a chosen yaw rate; the run is the fixture's
//! eq. 23 (`fixture::trajectory`).

use super::fixture;
use formation_core::scenario::{Reference, Scenario, Vehicle};
use formation_lie::{Se3, Twist3};

/// `n` vehicles, tf = 5 after `steps_to_tf` steps, `steps_total` steps in all, the
/// reference turning at `yaw_rate` (rad/s) about its body z axis.
pub fn scenario(n: usize, steps_to_tf: u64, steps_total: u64, yaw_rate: f64) -> Scenario<Se3> {
    let planar = fixture::scenario(n, steps_to_tf, steps_total);
    let vehicles = planar
        .vehicles
        .iter()
        .enumerate()
        .map(|(k, v)| {
            let k = k as f64;
            let height = 3.0 * (1.3 * k + 0.5).sin() - 1.0;
            Vehicle {
                id: v.id.clone(),
                parent: v.parent,
                pose: Se3::new(
                    [v.pose.x, v.pose.y, height],
                    0.4 * (k + 1.0).cos(),
                    0.3 * (0.7 * k).sin() - 0.1,
                    v.pose.theta(),
                ),
                desired: Se3::new(
                    [v.desired.x, v.desired.y, 0.5 - 0.25 * k],
                    0.0,
                    0.0,
                    v.desired.theta(),
                ),
                nonholonomic_heading: false,
                model: v.model,
                depth: v.depth,
                plant: Default::default(),
                ros2: None,
            }
        })
        .collect();
    Scenario {
        name: format!("space fixture with {n} vehicles"),
        source: planar.source,
        t0: planar.t0,
        tf: planar.tf,
        t_end: planar.t_end,
        dt: planar.dt,
        steps_to_tf,
        steps_total,
        law: planar.law,
        reference: Reference {
            pose: Se3::new([0.0; 3], 0.0, 0.0, planar.reference.pose.theta()),
            twist: Twist3 {
                v: [1.0, 0.0, 0.2],
                w: [0.0, 0.0, yaw_rate],
            },
        },
        order: planar.order,
        vehicles,
        tolerance: planar.tolerance,
        faults: Vec::new(),
        supervision: Default::default(),
        placement: Default::default(),
    }
}

#[test]
fn the_space_fixture_reaches_the_formation_at_tf() {
    let s = scenario(5, 500, 1000, -0.15);
    let t = fixture::trajectory(&s);
    let tf = s.steps_to_tf as usize;
    for k in 0..s.vehicles.len() {
        let start = super::signals::terminal_error(&s, &t, k, 0).unwrap_or(f64::NAN);
        let end = super::signals::terminal_error(&s, &t, k, tf).unwrap_or(f64::NAN);
        assert!(
            start > 1.0 && end < 1e-3 * start,
            "vehicle {k}: {start} -> {end}"
        );
    }
}
