//! What a realtime vehicle takes as its parent's state at its own step: the newest
//! sample it has, extrapolated to the step with the sample's twist, `g_j exp(xi_j
//! (i - j) dt)`; before any sample arrived, the parent's initial state moved on with
//! its initial twist. The vehicle process and `formation replay` both use these.

use crate::control::kinematics::propagate;
use crate::scenario::{Parent, Scenario};
use crate::trajectory::State;
use formation_lie::LieGroup;

/// `parent`'s pose and twist as a realtime vehicle uses them at `step`: `newest` is
/// the newest parent state it holds and that state's step (which may be behind or,
/// for a vehicle that was held up, ahead of `step`), or `None` if none arrived yet.
///
/// The extrapolation span is `(step - heard) dt`: a function of the steps, never of
/// measured time.
pub fn parent_input<G: LieGroup>(
    scenario: &Scenario<G>,
    parent: Parent,
    step: u64,
    newest: Option<(u64, &State<G>)>,
) -> State<G> {
    match newest {
        Some((heard, s)) => {
            let age = (step as f64 - heard as f64) * scenario.dt;
            let pose = if age == 0.0 {
                s.pose
            } else {
                propagate(&s.pose, s.twist, age)
            };
            State {
                pose,
                twist: s.twist,
            }
        }
        None => {
            let s = initial_state(scenario, parent);
            State {
                pose: propagate(&s.pose, s.twist, scenario.time(step) - scenario.t0),
                twist: s.twist,
            }
        }
    }
}

/// The state of `agent` at t0: its initial pose, the reference's twist for the
/// reference and zero for a vehicle.
pub fn initial_state<G: LieGroup>(scenario: &Scenario<G>, agent: Parent) -> State<G> {
    let twist = match agent {
        Parent::Reference => scenario.reference.twist,
        Parent::Vehicle(_) => G::Tangent::default(),
    };
    State {
        pose: scenario.initial_pose(agent),
        twist,
    }
}
