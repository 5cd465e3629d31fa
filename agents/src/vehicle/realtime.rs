//! Realtime mode: the vehicle evaluates step i at its own tick, against its parent's
//! latest state extrapolated to t_i with the parent's twist, g_j exp(xi_j age).
//!
//! Between ticks it sleeps in the waiter and receives samples as they arrive, so
//! that each sample's age (receive time minus send time) is the transport's, not
//! the tick's. The state it publishes carries the parent step it used and that
//! sample's age, from which the monitor reports per-edge latency and deadline misses.

use super::stepper::Stepper;
use crate::pacing::Pacer;
use crate::AgentError;
use formation_runtime::control::kinematics::propagate;
use formation_runtime::lie::Twist;
use formation_runtime::scenario::{Parent, Scenario};
use formation_runtime::transport::{monotonic_ns, StateMsg, StatePublisher, StateSubscriber, Waiter};
use std::time::Duration;

/// The parent's newest valid sample and how old it was on arrival.
struct Latest {
    msg: StateMsg,
    age_ns: u64,
}

pub fn run(
    scenario: &Scenario,
    k: usize,
    mut stepper: Stepper,
    parent: &StateSubscriber,
    publisher: &StatePublisher,
    waiter: &Waiter,
    pacer: Pacer,
) -> Result<(), AgentError> {
    let vehicle = &scenario.vehicles[k];
    let mut latest: Option<Latest> = None;
    for step in 0..=scenario.steps_total {
        let tick = pacer.tick_ns(step);
        loop {
            receive(parent, &mut latest)?;
            let now = monotonic_ns();
            if now >= tick {
                break;
            }
            waiter.wait(&[parent], Duration::from_nanos(tick - now))?;
        }
        let (pose, twist, input_step, input_age_ns) = match &latest {
            Some(l) => {
                let age = (step as f64 - l.msg.step as f64) * scenario.dt;
                let pose = if age == 0.0 { l.msg.pose() } else { propagate(&l.msg.pose(), l.msg.twist(), age) };
                (pose, l.msg.twist(), l.msg.step, l.age_ns)
            }
            // Nothing heard yet: the parent's initial pose, moving as the reference
            // does if it is the reference. Reported as a miss (input_step = u64::MAX).
            None => {
                let initial = scenario.initial_pose(vehicle.parent);
                let twist = match vehicle.parent {
                    Parent::Reference => scenario.reference.twist,
                    Parent::Vehicle(_) => Twist::ZERO,
                };
                let pose = propagate(&initial, twist, scenario.time(step) - scenario.t0);
                (pose, twist, u64::MAX, 0)
            }
        };
        let mut msg = stepper.step(&pose, twist);
        msg.input_step = input_step;
        msg.input_age_ns = input_age_ns;
        publisher.publish(&[msg])?;
    }
    Ok(())
}

/// Takes every queued sample, keeping the newest valid one.
fn receive(parent: &StateSubscriber, latest: &mut Option<Latest>) -> Result<(), AgentError> {
    parent.drain(|msg| {
        let now = monotonic_ns();
        let newer = latest.as_ref().is_none_or(|l| msg.step > l.msg.step);
        if newer && msg.check().is_ok() {
            *latest = Some(Latest { msg: *msg, age_ns: now.saturating_sub(msg.sent_ns) });
        }
    })?;
    Ok(())
}
