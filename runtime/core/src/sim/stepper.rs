//! One vehicle's step in a vehicle process (and in a replay of its run): twist from
//! the law, the state of the step, exact propagation to the next.

use crate::control::Controller;
use crate::control::kinematics::propagate;
use crate::scenario::Scenario;
use crate::trajectory::State;
use formation_lie::LieGroup;

/// The vehicle's own pose and law; advances one step at a time.
#[derive(Debug, Clone)]
pub struct Stepper<G: LieGroup> {
    controller: Controller<G>,
    pose: G,
    dt: f64,
    /// The next step to evaluate.
    pub next: u64,
}

/// One step's result: the vehicle's state at `step` (time `t`), its twist held over
/// the step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stepped<G: LieGroup> {
    pub step: u64,
    pub t: f64,
    pub state: State<G>,
}

impl<G: LieGroup> Stepper<G> {
    /// Vehicle `k` of `scenario` at step 0, with the scenario's law.
    pub fn new(scenario: &Scenario<G>, k: usize) -> Stepper<G> {
        Stepper {
            controller: scenario.controller(k),
            pose: scenario.vehicles[k].pose,
            dt: scenario.dt,
            next: 0,
        }
    }

    /// Continues after `last`, the state of step `step` (the last this vehicle
    /// published before it was restarted): the pose it had reached, exactly as the
    /// lost process would have.
    pub fn resume_after(&mut self, step: u64, last: &State<G>) {
        self.pose = propagate(&last.pose, last.twist, self.dt);
        self.next = step + 1;
    }

    pub fn set_controller(&mut self, controller: Controller<G>) {
        self.controller = controller;
    }

    /// Evaluates step `self.next` against the parent's pose and twist as the vehicle
    /// takes them for that step, and moves on to the next step.
    pub fn step(&mut self, parent: &G, parent_twist: G::Tangent) -> Stepped<G> {
        let twist = self
            .controller
            .twist(self.next, &self.pose, parent, parent_twist);
        self.hold(twist)
    }

    /// The current pose with `twist` held over the step (also how a restarted
    /// realtime vehicle coasts through the steps it was down for).
    pub fn hold(&mut self, twist: G::Tangent) -> Stepped<G> {
        let stepped = Stepped {
            step: self.next,
            t: self.controller.timing.time(self.next),
            state: State {
                pose: self.pose,
                twist,
            },
        };
        self.pose = propagate(&self.pose, twist, self.dt);
        self.next += 1;
        stepped
    }
}
