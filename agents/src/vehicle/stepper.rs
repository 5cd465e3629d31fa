//! One vehicle's step: twist from the law, state message, exact propagation.

use formation_runtime::control::Controller;
use formation_runtime::control::kinematics::propagate;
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
        Stepper {
            controller: scenario.controller(k),
            pose: scenario.vehicles[k].pose,
            dt: scenario.dt,
            next: 0,
        }
    }

    /// Continues after `last`, the last state this vehicle published before it was
    /// restarted: the pose it had reached, exactly as the lost process would have.
    pub fn resume_after(&mut self, last: &StateMsg) {
        self.pose = propagate(&last.pose(), last.twist(), self.dt);
        self.next = last.step + 1;
    }

    pub fn set_controller(&mut self, controller: Controller) {
        self.controller = controller;
    }

    /// Evaluates step `self.next` against the parent's pose and twist of that step,
    /// returns the state to publish and moves on to the next step.
    pub fn step(&mut self, parent: &Se2, parent_twist: Twist) -> StateMsg {
        let twist = self
            .controller
            .twist(self.next, &self.pose, parent, parent_twist);
        self.hold(twist)
    }

    /// Publishes the current pose with `twist` held over the step (also used to coast
    /// through the steps a restarted realtime vehicle was down for).
    pub fn hold(&mut self, twist: Twist) -> StateMsg {
        let msg = StateMsg::new(
            self.next,
            self.controller.timing.time(self.next),
            self.pose,
            twist,
        );
        self.pose = propagate(&self.pose, twist, self.dt);
        self.next += 1;
        msg
    }
}
