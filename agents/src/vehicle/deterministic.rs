//! Deterministic mode: a dataflow stage. Each of the parent's states, in step order,
//! yields this vehicle's state of the same step; whatever one wake-up brings is
//! published as one batch. No clock is involved, so the result is the simulator's,
//! also across restarts (states come from the journal when shared memory missed them).

use super::{Vehicle, misbehave};
use crate::inbox::Inbox;
use crate::launcher_link::AgentLine;
use crate::{AgentError, Msg, launcher_link};
use formation_runtime::RunGroup;
use formation_runtime::sim::Stepper;
use formation_runtime::transport::{StateSample, monotonic_ns};
use std::time::{Duration, Instant};

/// How long a stage waits for its parent's next state before declaring it stalled.
pub const STALL_TIMEOUT: Duration = Duration::from_secs(120);
/// Between wake-ups by the parent, look at its journal this often.
const IDLE_POLL: Duration = Duration::from_millis(100);

pub fn run<G: RunGroup>(v: &mut Vehicle<G>, mut stepper: Stepper<G>) -> Result<(), AgentError> {
    let total = v.scenario.steps_total;
    let mut inbox = parent_inbox(v, stepper.next);
    // Both hold at most what they must, reserved once: the batch one sample (it is
    // sent when full), the inputs every sample the parent's queue can hold. Memory is
    // first touched where it is used, never copied to a larger place mid-run.
    let max_batch = v.outlet.max_batch();
    let mut batch: Vec<Msg<G>> = Vec::with_capacity(max_batch);
    let queue = v.parent().limits;
    let mut inputs: Vec<Msg<G>> = Vec::with_capacity(queue.buffer * queue.max_batch);
    let mut last_progress = Instant::now();
    let resumed = v.config.resume;
    let mut announced = false;
    while stepper.next <= total {
        for order in v.link.poll() {
            if v.reparent(&order, &mut stepper)? {
                inbox = parent_inbox(v, stepper.next);
            }
        }
        let woken = v.wait.wait(&v.subscription, IDLE_POLL)?;
        let mut failure = None;
        v.subscription.drain(|msg| {
            if failure.is_none() {
                failure = inbox.accept(msg, &mut inputs).err();
            }
        })?;
        if let Some(e) = failure {
            return Err(e);
        }
        if inputs.is_empty() && !woken {
            inbox.catch_up(&mut inputs)?;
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
                send(v, &mut batch)?;
                sent = true;
            }
        }
        if !batch.is_empty() {
            send(v, &mut batch)?;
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
