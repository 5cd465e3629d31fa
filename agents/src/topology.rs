//! Who talks to whom: the state service of each agent, how many subscribers it
//! must see before it publishes, and the limits every process opens it with.

use crate::config::Mode;
use formation_runtime::scenario::{Parent, Scenario};
use formation_runtime::transport::{Delivery, ServiceLimits};
use std::time::Duration;

/// Deterministic mode: states per sample (batches travel down the tree whole).
pub const DETERMINISTIC_BATCH: usize = 512;
/// Deterministic mode: samples queued per subscriber before the publisher blocks.
pub const DETERMINISTIC_BUFFER: usize = 4;
/// Realtime mode: samples queued per subscriber (the oldest is overwritten beyond).
pub const REALTIME_BUFFER: usize = 64;

/// Number of subscribers of an agent's state service: its children and the monitor.
pub fn subscribers_of(scenario: &Scenario, agent: Parent) -> usize {
    scenario.children(agent).count() + 1
}

/// The limits of the state service of `agent`, the same in every process of a run.
pub fn limits_of(scenario: &Scenario, agent: Parent, mode: Mode) -> ServiceLimits {
    let delivery = match mode {
        Mode::Deterministic => Delivery::Lossless,
        Mode::Realtime => Delivery::Latest,
    };
    let mut limits = ServiceLimits::for_fanout(scenario.children(agent).count(), true, delivery);
    match mode {
        Mode::Deterministic => {
            limits.max_batch = DETERMINISTIC_BATCH;
            limits.buffer = DETERMINISTIC_BUFFER;
            // A child that stops consuming blocks its parent; give up after this long.
            limits.stall_timeout = Duration::from_secs(30);
        }
        Mode::Realtime => {
            limits.max_batch = 1;
            limits.buffer = REALTIME_BUFFER;
        }
    }
    limits
}

/// The vehicle index of an agent id, or `Parent::Reference` for "reference".
pub fn agent_of(scenario: &Scenario, id: &str) -> Option<Parent> {
    if id == formation_runtime::scenario::REFERENCE {
        return Some(Parent::Reference);
    }
    scenario
        .vehicles
        .iter()
        .position(|v| v.id == id)
        .map(Parent::Vehicle)
}

/// Every agent of the run: the reference, then the vehicles in file order.
pub fn agents(scenario: &Scenario) -> impl Iterator<Item = Parent> + '_ {
    std::iter::once(Parent::Reference).chain((0..scenario.vehicles.len()).map(Parent::Vehicle))
}

/// The state of `agent` at t0 (for receivers that have heard nothing yet).
pub fn initial_state(scenario: &Scenario, agent: Parent) -> formation_runtime::transport::StateMsg {
    let twist = match agent {
        Parent::Reference => scenario.reference.twist,
        Parent::Vehicle(_) => formation_runtime::lie::Twist::ZERO,
    };
    formation_runtime::transport::StateMsg::new(0, scenario.t0, scenario.initial_pose(agent), twist)
}
