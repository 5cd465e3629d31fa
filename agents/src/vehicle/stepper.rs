//! One vehicle's step: twist from the law, state message, exact propagation.

use formation_runtime::control::kinematics::propagate;
use formation_runtime::control::Controller;
use formation_runtime::lie::{Se2, Twist};
use formation_runtime::scenario::Scenario;
use formation_runtime::transport::StateMsg;

/// The vehicle's own pose and law; advances one step at a time.
pub struct Stepper {
    controller: Controller,
    pose: Se2,
    dt: f64,
    /// The next step to evaluate.
    pub next: u64,
}

impl Stepper {
    pub fn new(scenario: &Scenario, k: usize) -> Stepper {
        Stepper { controller: scenario.controller(k), pose: scenario.vehicles[k].pose, dt: scenario.dt, next: 0 }
    }

    /// Evaluates step `self.next` against the parent's pose and twist of that step,
    /// returns the state to publish and moves on to the next step.
    pub fn step(&mut self, parent: &Se2, parent_twist: Twist) -> StateMsg {
        let step = self.next;
        let twist = self.controller.twist(step, &self.pose, parent, parent_twist);
        let msg = StateMsg::new(step, self.controller.timing.time(step), self.pose, twist);
        self.pose = propagate(&self.pose, twist, self.dt);
        self.next += 1;
        msg
    }
}
