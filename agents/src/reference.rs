//! The reference process: publishes the root trajectory g_d (eq. 7), a known
//! function of time, step by step.

use crate::config::{AgentConfig, Mode};
use crate::pacing::Pacer;
use crate::ports::{handshake, Endpoint};
use crate::{launcher_link, AgentError};
use formation_runtime::control::kinematics::propagate;
use formation_runtime::scenario::{Parent, Scenario};
use formation_runtime::transport::StateMsg;

pub fn run(config: &AgentConfig, scenario: &Scenario) -> Result<(), AgentError> {
    let endpoint = Endpoint::join(config)?;
    let publisher = endpoint.publisher(scenario, Parent::Reference, config.mode)?;
    handshake(scenario, Some((&publisher, Parent::Reference)), &[])?;
    let start_ns = launcher_link::ready_then_wait_for_start()?;
    let twist = scenario.reference.twist;
    let mut pose = scenario.reference.pose;
    let batch_len = publisher.max_batch();
    let mut batch = Vec::with_capacity(batch_len);
    let pacer = Pacer::new(config, scenario, start_ns, 0);
    for step in 0..=scenario.steps_total {
        if config.mode == Mode::Realtime {
            pacer.sleep_until_tick(step);
        }
        batch.push(StateMsg::new(step, scenario.time(step), pose, twist));
        pose = propagate(&pose, twist, scenario.dt);
        if batch.len() == batch_len || step == scenario.steps_total {
            publisher.publish(&batch)?;
            batch.clear();
        }
    }
    Ok(())
}
