//! One vehicle's step in a vehicle process (and in a replay of its run): twist from
//! the law, the state of the step, exact propagation to the next; with a body that is
//! not ideal, the law on the pose the body measured and the body moving with what its
//! actuators apply (the state of the step is then what the vehicle knows: its
//! measured pose and commanded twist).

use crate::control::Controller;
use crate::control::kinematics::propagate;
use crate::plant::Body;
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
    /// Its body, unless ideal.
    body: Option<Body<G>>,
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
        let v = &scenario.vehicles[k];
        Stepper {
            controller: scenario.controller(k),
            pose: v.pose,
            dt: scenario.dt,
            next: 0,
            body: (!v.plant.is_ideal()).then(|| Body::new(v.plant, &v.id, v.pose, scenario.dt)),
        }
    }

    /// Whether the vehicle has a body that is not ideal (then a restart resumes with
    /// [`Stepper::resume_published`]).
    pub fn has_body(&self) -> bool {
        self.body.is_some()
    }

    /// Continues after `published`, every state vehicle `k` of `scenario` published
    /// from step 0 before it was restarted: its body exactly as the lost process held
    /// it (see [`Body::resume`]).
    pub fn resume_published(&mut self, scenario: &Scenario<G>, k: usize, published: &[State<G>]) {
        let v = &scenario.vehicles[k];
        let steps: Vec<(G, G::Tangent)> = published.iter().map(|s| (s.pose, s.twist)).collect();
        self.body = Some(Body::resume(v.plant, &v.id, v.pose, scenario.dt, &steps));
        self.next = published.len() as u64;
    }

    /// Continues after `last`, the state of step `step` (the last this vehicle
    /// published before it was restarted): the pose it had reached, exactly as the
    /// lost process would have.
    pub fn resume_after(&mut self, step: u64, last: &State<G>) {
        self.pose = propagate(&last.pose, last.twist, self.dt);
        self.next = step + 1;
    }

    /// The pose the next step starts from (a body's measured pose is its own).
    pub fn pose(&self) -> G {
        self.pose
    }

    pub fn set_controller(&mut self, controller: Controller<G>) {
        self.controller = controller;
    }

    /// Evaluates step `self.next` against the parent's pose and twist as the vehicle
    /// takes them for that step, and moves on to the next step.
    pub fn step(&mut self, parent: &G, parent_twist: G::Tangent) -> Stepped<G> {
        if let Some(body) = &mut self.body {
            let (controller, next) = (&self.controller, self.next);
            let b = body.step(|m| controller.twist(next, m, parent, parent_twist));
            return self.stepped(b.measured, b.commanded);
        }
        let twist = self
            .controller
            .twist(self.next, &self.pose, parent, parent_twist);
        self.hold(twist)
    }

    fn stepped(&mut self, pose: G, twist: G::Tangent) -> Stepped<G> {
        let stepped = Stepped {
            step: self.next,
            t: self.controller.timing.time(self.next),
            state: State { pose, twist },
        };
        self.next += 1;
        stepped
    }

    /// Evaluates step `self.next` on a pose measured outside (a robot's): the law on
    /// `own`, the state of the step `(own, twist)`; the stepper's own pose moves on
    /// from `own` (a vehicle with a robot has no body of its own here).
    pub fn step_on(&mut self, own: &G, parent: &G, parent_twist: G::Tangent) -> Stepped<G> {
        let twist = self.controller.twist(self.next, own, parent, parent_twist);
        self.pose = *own;
        self.hold(twist)
    }

    /// The state `(own, twist)` at step `self.next`, the law not asked (a robot
    /// stopped for want of a fresh pose), and on to the next step.
    pub fn hold_on(&mut self, own: &G, twist: G::Tangent) -> Stepped<G> {
        self.pose = *own;
        self.hold(twist)
    }

    /// The current pose with `twist` held over the step (also how a restarted
    /// realtime vehicle coasts through the steps it was down for).
    pub fn hold(&mut self, twist: G::Tangent) -> Stepped<G> {
        if let Some(body) = &mut self.body {
            let b = body.step(|_| twist);
            return self.stepped(b.measured, b.commanded);
        }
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
