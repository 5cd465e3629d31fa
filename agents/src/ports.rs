//! Opening an agent's iceoryx2 ports and the start-up handshake: where a process
//! joins the run's shared memory.

use crate::config::{AgentConfig, Mode};
use crate::topology::{limits_of, subscribers_of};
use crate::AgentError;
use formation_runtime::scenario::{Parent, Scenario};
use formation_runtime::transport::{RunNamespace, StatePublisher, StateSubscriber};
use iceoryx2::prelude::*;
use std::time::{Duration, Instant};

/// How long an agent waits for its subscribers to connect before giving up.
pub const HANDSHAKE_TIMEOUT: Duration = Duration::from_secs(60);

/// The run's namespace and this process's node.
pub struct Endpoint {
    pub ns: RunNamespace,
    pub node: Node<ipc::Service>,
}

impl Endpoint {
    pub fn join(config: &AgentConfig) -> Result<Endpoint, AgentError> {
        let ns = RunNamespace::new(&config.run)?;
        let node = ns.create_node(&config.id)?;
        Ok(Endpoint { ns, node })
    }

    /// The publisher of `agent`'s state.
    pub fn publisher(&self, scenario: &Scenario, agent: Parent, mode: Mode) -> Result<StatePublisher, AgentError> {
        let name = scenario.parent_id(agent);
        Ok(StatePublisher::create(&self.ns, &self.node, name, &limits_of(scenario, agent, mode))?)
    }

    /// A subscriber to `agent`'s state.
    pub fn subscriber(&self, scenario: &Scenario, agent: Parent, mode: Mode) -> Result<StateSubscriber, AgentError> {
        let name = scenario.parent_id(agent);
        Ok(StateSubscriber::open(&self.ns, &self.node, name, &limits_of(scenario, agent, mode))?)
    }
}

/// Blocks until every expected subscriber (children and monitor) is connected:
/// samples sent before a subscriber connects would never reach it.
pub fn await_subscribers(publisher: &StatePublisher, scenario: &Scenario, agent: Parent) -> Result<(), AgentError> {
    let expected = subscribers_of(scenario, agent);
    let began = Instant::now();
    while publisher.subscribers() < expected {
        if began.elapsed() > HANDSHAKE_TIMEOUT {
            return Err(AgentError::Stalled(format!(
                "{}: only {} of {expected} subscribers connected after {:?}",
                scenario.parent_id(agent),
                publisher.subscribers(),
                HANDSHAKE_TIMEOUT
            )));
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    Ok(())
}
