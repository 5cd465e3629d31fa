//! Deterministic mode: a dataflow stage. Each of the parent's states, in step order,
//! yields this vehicle's state of the same step; whatever one wake-up brings is
//! published as one batch. No clock is involved, so the result is the simulator's,
//! also across restarts (states come from the journal when shared memory missed them).

use super::{Vehicle, misbehave};
use crate::inbox::Inbox;
use crate::launcher_link::AgentLine;
use crate::{AgentError, Msg, launcher_link, prefault};
use formation_runtime::RunGroup;
use formation_runtime::sim::Stepper;
use formation_runtime::transport::{StateSample, monotonic_ns};
use std::time::{Duration, Instant};

/// How long a stage waits for its parent's next state before declaring it stalled.
pub const STALL_TIMEOUT: Duration = Duration::from_secs(120);
/// Between wake-ups by the parent, look at its journal this often.
const IDLE_POLL: Duration = Duration::from_millis(100);

/// What a stage works in, made (and its memory first touched) before the start, so
/// that the run's first steps neither allocate nor fault; dropped after the loop.
pub struct Stage<G: RunGroup> {
    /// The parent's states in step order, from the live stream or its journal.
    inbox: Inbox<Msg<G>>,
    /// Own states not yet sent: at most one sample (it is sent when full).
    batch: Vec<Msg<G>>,
    /// The parent's states taken in one wake-up: room for its whole queue, or for the
    /// whole run if that is shorter.
    inputs: Vec<Msg<G>>,
}

impl<G: RunGroup> Stage<G> {
    /// The stage of `v` from step `next`.
    pub fn new(v: &Vehicle<G>, next: u64) -> Self {
        let room = |states| prefault::states_of_run(states, v.scenario.steps_total);
        Stage {
            inbox: parent_inbox(v, next),
            batch: prefault::vec(room(v.outlet.max_batch())),
            inputs: prefault::vec(room(v.parent().limits.queued_states())),
        }
    }

    /// Follows `v`'s parent anew (after a reparent), from step `next`.
    pub fn follow_parent(&mut self, v: &Vehicle<G>, next: u64) {
        self.inbox = parent_inbox(v, next);
    }
}

pub fn run<G: RunGroup>(
    v: &mut Vehicle<G>,
    mut stepper: Stepper<G>,
    stage: &mut Stage<G>,
) -> Result<(), AgentError> {
    let total = v.scenario.steps_total;
    let max_batch = v.outlet.max_batch();
    let Stage {
        inbox,
        batch,
        inputs,
    } = stage;
    let mut last_progress = Instant::now();
    let resumed = v.config.resume;
    let mut announced = false;
    let mut started = false;
    while stepper.next <= total {
        for order in v.link.poll() {
            if v.reparent(&order, &mut stepper)? {
                *inbox = parent_inbox(v, stepper.next);
            }
        }
        let woken = v.wait.wait(&v.subscription, IDLE_POLL)?;
        let mut failure = None;
        v.subscription.drain(|msg| {
            if failure.is_none() {
                failure = inbox.accept(msg, inputs).err();
            }
        })?;
        if let Some(e) = failure {
            return Err(e);
        }
        if inputs.is_empty() && !woken {
            inbox.catch_up(inputs)?;
        }
        if !started && !inputs.is_empty() {
            // A stage that waited for no start instant starts with its first input
            // (for one that did, the start was marked then, and this does nothing).
            started = true;
            crate::cpu::mark_start();
        }
        let mut sent = false;
        for input in inputs.drain(..) {
            if stepper.next > total {
                break;
            }
            batch.push(crate::stepped_msg(
                stepper.step(&input.pose(), input.twist()),
            ));
            if batch.len() == max_batch {
                send(v, batch)?;
                sent = true;
            }
        }
        if !batch.is_empty() {
            send(v, batch)?;
            sent = true;
        }
        if sent {
            last_progress = Instant::now();
            if resumed && !announced {
                announced = true;
                launcher_link::say(AgentLine::Resumed {
                    step: stepper.next - 1,
                    at_ns: monotonic_ns(),
                })?;
            }
        } else if last_progress.elapsed() > STALL_TIMEOUT {
            return Err(AgentError::Stalled(format!(
                "no state from {} for {STALL_TIMEOUT:?} (waiting for step {})",
                inbox.source, stepper.next
            )));
        }
    }
    Ok(())
}

/// Sends `batch` (at most one sample's worth) as this vehicle's states, spoiled first
/// if the vehicle is told to misbehave, and empties it.
fn send<G: RunGroup>(v: &mut Vehicle<G>, batch: &mut Vec<Msg<G>>) -> Result<(), AgentError> {
    let stale = misbehave::apply(v.config.misbehave, batch);
    v.outlet.send(batch)?;
    if let Some(stale) = stale {
        v.outlet.publish_only(&stale)?;
    }
    batch.clear();
    Ok(())
}

fn parent_inbox<G: RunGroup>(v: &Vehicle<G>, next: u64) -> Inbox<Msg<G>> {
    let parent = v.parent();
    let name = v.scenario.parent_id(parent.agent);
    Inbox::new(
        name,
        &v.config.journal_dir(),
        next,
        v.scenario.dt,
        parent.initial,
    )
}
