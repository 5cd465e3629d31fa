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
    let mut batch: Vec<Msg<G>> = Vec::with_capacity(v.outlet.max_batch());
    let mut inputs: Vec<Msg<G>> = Vec::new();
    let mut last_progress = Instant::now();
    let resumed = v.config.resume;
    let mut announced = false;
    while stepper.next <= total {
        for order in v.link.poll() {
            if v.reparent(&order, &mut stepper)? {
                inbox = parent_inbox(v, stepper.next);
            }
        }
        let woken = v.waiter.wait(&[&v.subscription], IDLE_POLL)?;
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
        for input in inputs.drain(..) {
            if stepper.next > total {
                break;
            }
            batch.push(crate::stepped_msg(
                stepper.step(&input.pose(), input.twist()),
            ));
        }
        if !batch.is_empty() {
            let stale = misbehave::apply(v.config.misbehave, &mut batch);
            v.outlet.send(&batch)?;
            if let Some(stale) = stale {
                v.outlet.publish_only(&stale)?;
            }
            batch.clear();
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
