//! Deterministic mode: a dataflow stage. Each of the parent's states, in step order,
//! yields this vehicle's state of the same step; whatever one wake-up brings is
//! published as one batch. No clock is involved, so the result is the simulator's.

use super::stepper::Stepper;
use crate::AgentError;
use formation_runtime::scenario::Scenario;
use formation_runtime::transport::{StateMsg, StatePublisher, StateSubscriber, TransportError, Waiter};
use std::time::{Duration, Instant};

/// How long a stage waits for its parent's next sample before declaring it stalled.
pub const STALL_TIMEOUT: Duration = Duration::from_secs(60);

pub fn run(
    scenario: &Scenario,
    mut stepper: Stepper,
    parent: &StateSubscriber,
    publisher: &StatePublisher,
    waiter: &Waiter,
) -> Result<(), AgentError> {
    let max_batch = publisher.max_batch();
    let mut batch: Vec<StateMsg> = Vec::with_capacity(max_batch);
    let mut last_progress = Instant::now();
    while stepper.next <= scenario.steps_total {
        waiter.wait(&[parent], Duration::from_millis(250))?;
        let mut failure: Option<AgentError> = None;
        let before = stepper.next;
        parent.drain(|msg| {
            if failure.is_some() || msg.check().is_err() || msg.step < stepper.next {
                return;
            }
            if msg.step > stepper.next {
                failure = Some(AgentError::LostSample { agent: "parent".into(), expected: stepper.next, got: msg.step });
                return;
            }
            batch.push(stepper.step(&msg.pose(), msg.twist()));
            if batch.len() == max_batch {
                if let Err(e) = publish(publisher, &mut batch) {
                    failure = Some(e.into());
                }
            }
        })?;
        if let Some(e) = failure {
            return Err(e);
        }
        if !batch.is_empty() {
            publish(publisher, &mut batch)?;
        }
        if stepper.next > before {
            last_progress = Instant::now();
        } else if last_progress.elapsed() > STALL_TIMEOUT {
            return Err(AgentError::Stalled(format!(
                "no state from the parent for {STALL_TIMEOUT:?} (waiting for step {})",
                stepper.next
            )));
        }
    }
    Ok(())
}

fn publish(publisher: &StatePublisher, batch: &mut Vec<StateMsg>) -> Result<(), TransportError> {
    publisher.publish(batch)?;
    batch.clear();
    Ok(())
}
