//! Test fixture: a small scenario built by hand (the paper's Example 1 for the first two
//! vehicles, a binary tree beyond) and a run of the switching law (eq. 23) under a
//! zero-order hold, propagated with the group's `exp` (the run is written once for
//! both groups; `fixture_se3` builds the SE(3) scenario).

use formation_core::control::{Discretization, Law, LawKind};
use formation_core::scenario::{Model, Parent, Reference, Scenario, Vehicle};
use formation_core::trajectory::{State, Trajectory};
use formation_lie::{LieGroup, Se2, Twist};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_3};
use std::path::PathBuf;

/// `n` vehicles, tf = 5 reached after `steps_to_tf` steps, `steps_total` steps in all.
pub fn scenario(n: usize, steps_to_tf: u64, steps_total: u64) -> Scenario<Se2> {
    let tf = 5.0;
    let dt = tf / steps_to_tf as f64;
    let mut vehicles: Vec<Vehicle<Se2>> = Vec::with_capacity(n);
    for k in 0..n {
        let (parent, pose, desired) = match k {
            0 => (
                Parent::Reference,
                Se2::new(-4.0, 4.0, 0.0),
                Se2::new(-1.0, 2.0, 0.0),
            ),
            1 => (
                Parent::Reference,
                Se2::new(5.0, -5.0, FRAC_PI_2),
                Se2::new(-1.0, -2.0, 0.0),
            ),
            _ => {
                let a = 2.399_963 * k as f64;
                let r = 4.0 + 0.75 * ((k * 7) % 5) as f64;
                let side = if k % 2 == 0 { 1.5 } else { -1.5 };
                (
                    Parent::Vehicle((k - 2) / 2),
                    Se2::new(r * a.cos(), r * a.sin(), 0.9 * k as f64 - 1.0),
                    Se2::new(-1.5, side, 0.0),
                )
            }
        };
        let depth = match parent {
            Parent::Reference => 1,
            Parent::Vehicle(j) => vehicles[j].depth + 1,
        };
        vehicles.push(Vehicle {
            id: format!("follower {}", k + 1),
            parent,
            pose,
            desired,
            nonholonomic_heading: false,
            model: Model::Holonomic,
            depth,
            plant: Default::default(),
            ros2: None,
        });
    }
    Scenario {
        name: format!("fixture with {n} vehicles"),
        source: PathBuf::from("fixture.toml"),
        t0: 0.0,
        tf,
        t_end: steps_total as f64 * dt,
        dt,
        steps_to_tf,
        steps_total,
        law: Law {
            kind: LawKind::Switching,
            alpha: 0.6,
            tau: 0.5,
            discretization: Discretization::Zoh,
        },
        reference: Reference {
            pose: Se2::new(0.0, 0.0, FRAC_PI_3),
            twist: Twist::new(1.0, 0.0, -0.15),
        },
        order: (0..n).collect(),
        vehicles,
        tolerance: 1e-9,
        faults: Vec::new(),
        supervision: Default::default(),
        placement: Default::default(),
    }
}

/// The run: eq. 23 with gain 1/(tf - t) before tf and alpha after, every twist held over dt.
pub fn trajectory<G: LieGroup>(s: &Scenario<G>) -> Trajectory<G> {
    let mut t = Trajectory::new(s);
    let steps = t.len();
    let mut poses: Vec<G> = std::iter::once(s.reference.pose)
        .chain(s.vehicles.iter().map(|v| v.pose))
        .collect();
    let mut twists = vec![G::Tangent::default(); poses.len()];
    for step in 0..steps {
        let time = s.time(step as u64);
        let gain = if (step as u64) < s.steps_to_tf {
            1.0 / (s.tf - time)
        } else {
            s.law.alpha
        };
        twists[0] = s.reference.twist;
        for &k in &s.order {
            let v = &s.vehicles[k];
            let j = v.parent.agent();
            let e = poses[j].between(&poses[k + 1]);
            let correction = v.desired.compose(&e.inverse()).log();
            twists[k + 1] = e.adjoint_inv(twists[j] + correction * gain);
        }
        for (agent, row) in t.agents_mut().enumerate() {
            row[step] = State {
                pose: poses[agent],
                twist: twists[agent],
            };
            poses[agent] = poses[agent]
                .compose(&G::exp(twists[agent] * s.dt))
                .renormalized();
        }
    }
    t
}

#[test]
fn the_fixture_run_reaches_the_formation_at_tf() {
    let s = scenario(6, 500, 1000);
    let t = trajectory(&s);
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
