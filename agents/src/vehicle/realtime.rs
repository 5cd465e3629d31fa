//! Realtime mode: the vehicle evaluates step i as soon as its parent's state of step
//! i arrives (event-driven: one wake-up per step, and root-to-leaf latency a sum of
//! hops), and at the latest at its deadline, its tick plus a quarter period, against
//! its parent's latest state extrapolated to t_i with the parent's twist,
//! g_j exp(xi_j age). The reference paces the tree on CLOCK_MONOTONIC.
//!
//! It sleeps in the waiter and receives samples as they arrive, so that each
//! sample's age (receive time minus send time) is the transport's. The state it publishes carries the parent step it used and that
//! sample's age, from which the monitor reports per-edge latency and deadline misses
//! and writes `inputs.csv`, the record `formation replay` computes the run again from.
//! A restarted vehicle first publishes the steps it was down for, coasting with its
//! last twist (which is what the vehicle physically did meanwhile), marked
//! [`COASTED_WHILE_DOWN`]. The parent's state it steps against comes from
//! [`parent_input`], which the replay uses too.

use super::{Vehicle, misbehave};
use crate::launcher_link::AgentLine;
use crate::pacing::Pacer;
use crate::{AgentError, Msg, launcher_link};
use formation_runtime::RunGroup;
use formation_runtime::record::{COASTED_WHILE_DOWN, NO_PARENT_SAMPLE, State};
use formation_runtime::sim::{Stepper, parent_input};
use formation_runtime::transport::{StateSample, StateSubscriber, monotonic_ns};

/// How long past its tick a vehicle waits for its parent's state of the same step,
/// as a fraction of the period.
const PATIENCE: f64 = 0.25;

/// The parent's newest valid sample and how old it was on arrival.
struct Latest<M> {
    msg: M,
    age_ns: u64,
}

pub fn run<G: RunGroup>(
    v: &mut Vehicle<G>,
    mut stepper: Stepper<G>,
    pacer: Pacer,
) -> Result<(), AgentError> {
    let total = v.scenario.steps_total;
    if v.config.resume && stepper.next > 0 {
        coast_through_downtime(v, &mut stepper, &pacer)?;
        launcher_link::say(AgentLine::Resumed {
            step: stepper.next.saturating_sub(1),
            at_ns: monotonic_ns(),
        })?;
    }
    let mut latest: Option<Latest<Msg<G>>> = None;
    while stepper.next <= total {
        let step = stepper.next;
        for order in v.link.poll() {
            if v.reparent(&order, &mut stepper)? {
                latest = None;
            }
        }
        // The parent's state of this very step is taken the moment it arrives; if it
        // is not in by the deadline (the tick plus a quarter period), the vehicle goes
        // on with what it has, extrapolated.
        let deadline = pacer.tick_ns(step) + (pacer.period_ns() * PATIENCE) as u64;
        loop {
            receive(&v.subscription, &mut latest)?;
            let current = latest.as_ref().is_some_and(|l| l.msg.step() >= step);
            if current || monotonic_ns() >= deadline {
                break;
            }
            v.wait.wait_until(&v.subscription, deadline)?;
        }
        // Nothing heard yet: the parent's initial state moved on with its twist
        // (known for the reference, zero otherwise); a miss (NO_PARENT_SAMPLE).
        let heard = latest.as_ref().map(|l| {
            let state = State {
                pose: l.msg.pose(),
                twist: l.msg.twist(),
            };
            (l.msg.step(), state, l.age_ns)
        });
        let used = parent_input(
            v.scenario,
            v.parent().agent,
            step,
            heard.as_ref().map(|(j, s, _)| (*j, s)),
        );
        let (input_step, input_age_ns) =
            heard.map_or((NO_PARENT_SAMPLE, 0), |(j, _, age)| (j, age));
        let stepped = match &mut v.robot {
            Some(robot) => {
                let t = v.scenario.time(step);
                robot.step(&mut stepper, t, &used.pose, used.twist)?
            }
            None => stepper.step(&used.pose, used.twist),
        };
        let msg = crate::stepped_msg(stepped);
        let mut batch = [msg.with_input(input_step, input_age_ns)];
        let stale = misbehave::apply(v.config.misbehave, &mut batch);
        v.outlet.send(&batch)?;
        if let Some(stale) = stale {
            v.outlet.publish_only(&stale)?;
        }
    }
    Ok(())
}

/// Publishes the steps between the last state before the crash and now, holding
/// the last twist, so that the record and the children see where the vehicle went.
fn coast_through_downtime<G: RunGroup>(
    v: &mut Vehicle<G>,
    stepper: &mut Stepper<G>,
    pacer: &Pacer,
) -> Result<(), AgentError> {
    let Some(last) = v.outlet.last()? else {
        return Ok(());
    };
    let now = monotonic_ns();
    let mut batch = Vec::new();
    // A robot was stopped while its vehicle was down (the supervisor sent it a zero
    // twist): where it stands now, at rest.
    let robot_pose = match &mut v.robot {
        Some(r) => Some(r.newest_pose()?.unwrap_or(last.pose())),
        None => None,
    };
    while stepper.next <= v.scenario.steps_total && pacer.tick_ns(stepper.next) < now {
        let held = match robot_pose {
            Some(pose) => stepper.hold_on(&pose, Default::default()),
            None => stepper.hold(last.twist()),
        };
        let msg = crate::stepped_msg(held);
        batch.push(msg.with_input(COASTED_WHILE_DOWN, msg.input_age_ns()));
    }
    v.outlet.send(&batch)
}

/// Takes every queued sample, keeping the newest valid one.
fn receive<M: StateSample>(
    parent: &StateSubscriber<M>,
    latest: &mut Option<Latest<M>>,
) -> Result<(), AgentError> {
    parent.drain(|msg| {
        let now = monotonic_ns();
        let newer = latest.as_ref().is_none_or(|l| msg.step() > l.msg.step());
        if newer && msg.check().is_ok() {
            *latest = Some(Latest {
                msg: *msg,
                age_ns: now.saturating_sub(msg.sent_ns()),
            });
        }
    })?;
    Ok(())
}
