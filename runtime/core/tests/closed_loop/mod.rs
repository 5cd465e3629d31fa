//! The simulator's loop, generic over the group, for law tests that build their trees
//! in code: at each step every vehicle, parents first, evaluates its [`Controller`]
//! on its own pose and its parent's pose and twist of that step, then every pose is
//! propagated over dt with the twist it held (as `sim::simulate` does on SE(2)).

#![allow(dead_code)] // each test binary uses part of the helper

use formation_core::control::cost::{cost, cost_rate};
use formation_core::control::kinematics::{formation_error, propagate};
use formation_core::control::{Controller, Law, Timing};
use formation_lie::LieGroup;

/// A vehicle of a tree built in code: its parent's agent index (0 is the reference,
/// vehicle `k` is agent `k + 1`), its initial pose and its desired e*.
#[derive(Debug, Clone, Copy)]
pub struct Vehicle<G> {
    pub parent: usize,
    pub pose: G,
    pub desired: G,
}

/// Poses and held twists of every agent at every step (`[agent][step]`).
pub struct Run<G: LieGroup> {
    pub poses: Vec<Vec<G>>,
    pub twists: Vec<Vec<G::Tangent>>,
    pub vehicles: Vec<Vehicle<G>>,
    pub timing: Timing,
}

/// Runs the tree from t0 for `steps_total` steps (states 0 ..= steps_total).
pub fn run<G: LieGroup>(
    reference: G,
    reference_twist: G::Tangent,
    vehicles: &[Vehicle<G>],
    law: Law,
    timing: Timing,
    steps_total: u64,
) -> Run<G> {
    for (k, v) in vehicles.iter().enumerate() {
        assert!(v.parent <= k, "vehicle {k}: parents must come first");
    }
    let mut poses: Vec<G> = std::iter::once(reference)
        .chain(vehicles.iter().map(|v| v.pose))
        .collect();
    let controllers: Vec<Controller<G>> = vehicles
        .iter()
        .map(|v| Controller::new(law, timing, v.desired, poses[v.parent].between(&v.pose)))
        .collect();
    let mut twists = vec![reference_twist; poses.len()];
    let mut out = Run {
        poses: vec![Vec::new(); poses.len()],
        twists: vec![Vec::new(); poses.len()],
        vehicles: vehicles.to_vec(),
        timing,
    };
    for step in 0..=steps_total {
        for (k, v) in vehicles.iter().enumerate() {
            let p = v.parent;
            twists[k + 1] = controllers[k].twist(step, &poses[k + 1], &poses[p], twists[p]);
        }
        for (agent, pose) in poses.iter_mut().enumerate() {
            out.poses[agent].push(*pose);
            out.twists[agent].push(twists[agent]);
            *pose = propagate(pose, twists[agent], timing.dt);
        }
    }
    out
}

impl<G: LieGroup> Run<G> {
    /// Vehicle `k`'s configuration relative to its parent at `step`.
    pub fn relative(&self, k: usize, step: usize) -> G {
        let p = self.vehicles[k].parent;
        self.poses[p][step].between(&self.poses[k + 1][step])
    }

    /// Vehicle `k`'s formation error `|log(e*^-1 e)|` at `step`.
    pub fn error(&self, k: usize, step: usize) -> f64 {
        let p = self.vehicles[k].parent;
        formation_error(
            &self.vehicles[k].desired,
            &self.poses[p][step],
            &self.poses[k + 1][step],
        )
    }

    /// Vehicle `k`'s formation error at tf.
    pub fn terminal_error(&self, k: usize) -> f64 {
        self.error(k, self.timing.steps_to_tf as usize)
    }

    /// Vehicle `k`'s cost (9) over the steps before tf.
    pub fn cost(&self, k: usize) -> f64 {
        let p = self.vehicles[k].parent;
        let a = k + 1;
        cost(
            self.timing.dt,
            (0..self.timing.steps_to_tf as usize).map(|i| {
                cost_rate(
                    &self.poses[p][i],
                    &self.poses[a][i],
                    self.twists[p][i],
                    self.twists[a][i],
                )
            }),
        )
    }
}
