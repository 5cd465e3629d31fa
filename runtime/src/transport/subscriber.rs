//! The receiving side of one agent's state: its queue of samples and its listener.

use iceoryx2::port::listener::Listener;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;

use super::services::{self, EventService, StateService};
use super::{RunNamespace, ServiceLimits, StateMsg, TransportError};

/// Subscribes to `state/<agent>` and listens on `state/<agent>/ev`.
#[derive(Debug)]
pub struct StateSubscriber {
    name: String,
    ev_name: String,
    // Ports before their services: fields drop in declaration order.
    subscriber: Subscriber<ipc::Service, [StateMsg], ()>,
    pub(crate) listener: Listener<ipc::Service>,
    service: StateService,
    _events: EventService,
}

impl StateSubscriber {
    /// Opens the agent's services (creating them if this process is first) and its ports.
    /// `ns` must be the namespace `node` was created in.
    pub fn open(
        ns: &RunNamespace,
        node: &Node<ipc::Service>,
        agent: &str,
        limits: &ServiceLimits,
    ) -> Result<Self, TransportError> {
        let _ = ns;
        let (name, service) = services::open_state(node, agent, limits)?;
        let (ev_name, events) = services::open_event(node, agent, limits)?;
        let subscriber = service
            .subscriber_builder()
            .buffer_size(limits.buffer)
            .create()
            .map_err(|e| TransportError::CreateSubscriber {
                service: name.clone(),
                detail: format!("{e:?}"),
            })?;
        let listener =
            events
                .listener_builder()
                .create()
                .map_err(|e| TransportError::CreateListener {
                    service: ev_name.clone(),
                    detail: format!("{e:?}"),
                })?;
        Ok(StateSubscriber {
            name,
            ev_name,
            subscriber,
            listener,
            service,
            _events: events,
        })
    }

    /// Consumes every pending event, then every queued sample, calling `f` on each state of
    /// each sample in order. Returns the number of states. Events are drained first, so a
    /// sample that arrives during the drain leaves a pending event (no lost wake-up).
    pub fn drain(&self, mut f: impl FnMut(&StateMsg)) -> Result<usize, TransportError> {
        self.listener
            .try_wait(|_| {})
            .map_err(|e| TransportError::ListenerWait {
                service: self.ev_name.clone(),
                detail: format!("{e:?}"),
            })?;
        let mut states = 0;
        loop {
            let sample = self
                .subscriber
                .receive()
                .map_err(|e| TransportError::Receive {
                    service: self.name.clone(),
                    detail: format!("{e:?}"),
                })?;
            let Some(sample) = sample else { break };
            for msg in sample.payload() {
                f(msg);
                states += 1;
            }
        }
        Ok(states)
    }

    /// Whether a sample is queued (does not consume anything).
    pub fn has_samples(&self) -> Result<bool, TransportError> {
        self.subscriber
            .has_samples()
            .map_err(|e| TransportError::Receive {
                service: self.name.clone(),
                detail: format!("{e:?}"),
            })
    }

    /// Publisher ports currently registered on the service (a killed publisher counts until
    /// someone ran [`RunNamespace::remove_dead_nodes`]).
    pub fn publishers(&self) -> usize {
        self.service.dynamic_config().number_of_publishers()
    }

    /// The service name, `state/<agent>`.
    pub fn service_name(&self) -> &str {
        &self.name
    }
}
