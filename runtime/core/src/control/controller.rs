//! One vehicle's law, ready to evaluate at any step: the single place where the
//! simulator and the vehicle processes turn states into a twist, on any
//! [`LieGroup`].

use super::continuous;
use super::exact;
use super::law::{Discretization, Law, LawKind};
use super::timing::Timing;
use formation_lie::LieGroup;

/// A vehicle's control law: which law, its desired configuration e* relative to its
/// parent, and e(t0) (needed by eq. 20), on the group `G` (SE(2) unless named).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Controller<G: LieGroup> {
    pub law: Law,
    pub timing: Timing,
    pub desired: G,
    /// e(t0) = g_j(t0)^-1 g_k(t0), fixed by the scenario's initial poses.
    pub initial: G,
}

impl<G: LieGroup> Controller<G> {
    pub fn new(law: Law, timing: Timing, desired: G, initial: G) -> Self {
        Controller {
            law,
            timing,
            desired,
            initial,
        }
    }

    /// The twist vehicle `k` holds over step `i`, from its pose, its parent's pose
    /// and its parent's twist at the same step.
    pub fn twist(&self, step: u64, own: &G, parent: &G, parent_twist: G::Tangent) -> G::Tangent {
        match self.law.discretization {
            Discretization::Zoh => self.sampled(step, own, parent, parent_twist),
            Discretization::Exact => {
                let target = self.next_relative(step, &parent.between(own));
                exact::twist_to(own, parent, parent_twist, &target, self.timing.dt)
            }
        }
    }

    /// The continuous law sampled at t_i (zero-order hold).
    fn sampled(&self, step: u64, own: &G, parent: &G, parent_twist: G::Tangent) -> G::Tangent {
        let e = parent.between(own);
        let d = &self.desired;
        let t = self.timing.time(step);
        let left = self.timing.tf - t;
        if !self.timing.before_tf(step) {
            let gain = match self.law.kind {
                LawKind::Smooth => 1.0 / self.law.tau,
                _ => self.law.alpha,
            };
            return continuous::asymptotic(&e, d, parent_twist, gain);
        }
        match self.law.kind {
            LawKind::Switching => continuous::switching(&e, d, parent_twist, left),
            LawKind::OpenLoop => {
                let horizon = self.timing.tf - self.timing.t0;
                continuous::open_loop(&e, &self.initial, d, parent_twist, horizon)
            }
            LawKind::Smooth => continuous::smooth(&e, d, parent_twist, left, self.law.tau),
            LawKind::Geodesic => continuous::geodesic(&e, d, parent_twist, left),
        }
    }

    /// Where the continuous closed loop puts the relative configuration one step on.
    fn next_relative(&self, step: u64, e: &G) -> G {
        let d = &self.desired;
        let dt = self.timing.dt;
        if !self.timing.before_tf(step) {
            let gain = match self.law.kind {
                LawKind::Smooth => 1.0 / self.law.tau,
                _ => self.law.alpha,
            };
            return exact::along_subgroup(e, d, (-gain * dt).exp());
        }
        let left = self.timing.steps_left(step) as f64;
        let shrink = (left - 1.0) / left;
        match self.law.kind {
            LawKind::Switching => exact::along_subgroup(e, d, shrink),
            LawKind::OpenLoop => {
                let fraction = (step + 1) as f64 / self.timing.steps_to_tf as f64;
                exact::along_plan(&self.initial, d, fraction)
            }
            LawKind::Smooth => {
                let tau_steps = self.law.tau / dt;
                exact::along_subgroup(e, d, (left - 1.0 + tau_steps) / (left + tau_steps))
            }
            LawKind::Geodesic => exact::along_segment(e, d, shrink),
        }
    }
}
