//! The vehicle process: subscribes to its parent's state only, evaluates its law
//! (the same [`Controller`](formation_runtime::control::Controller) as the
//! simulator) and publishes its own state to its children and the monitor.

mod deterministic;
mod realtime;
mod stepper;

use crate::config::{AgentConfig, Mode};
use crate::ports::{handshake, Endpoint};
use crate::topology::agent_of;
use crate::{launcher_link, AgentError};
use formation_runtime::scenario::{Parent, Scenario};
use formation_runtime::transport::Waiter;
use stepper::Stepper;

pub fn run(config: &AgentConfig, scenario: &Scenario) -> Result<(), AgentError> {
    let Some(Parent::Vehicle(k)) = agent_of(scenario, &config.id) else {
        return Err(AgentError::UnknownAgent { id: config.id.clone() });
    };
    let vehicle = &scenario.vehicles[k];
    let endpoint = Endpoint::join(config)?;
    let parent = endpoint.subscriber(scenario, vehicle.parent, config.mode)?;
    let publisher = endpoint.publisher(scenario, Parent::Vehicle(k), config.mode)?;
    let waiter = Waiter::new(&endpoint.ns)?;
    handshake(scenario, Some((&publisher, Parent::Vehicle(k))), &[&parent])?;
    let start_ns = launcher_link::ready_then_wait_for_start()?;
    let stepper = Stepper::new(scenario, k);
    match config.mode {
        Mode::Deterministic => deterministic::run(scenario, stepper, &parent, &publisher, &waiter),
        Mode::Realtime => {
            let pacer = crate::pacing::Pacer::new(config, scenario, start_ns, vehicle.depth);
            realtime::run(scenario, k, stepper, &parent, &publisher, &waiter, pacer)
        }
    }
}
