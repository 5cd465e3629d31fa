//! Service names and how the state and event services of one agent are opened.

use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::{event, publish_subscribe};

use super::{Delivery, ServiceLimits, StateMsg, TransportError};

/// A sample: a batch of consecutive states of one agent.
pub(crate) type StateService<S = ipc::Service> = publish_subscribe::PortFactory<S, [StateMsg], ()>;
pub(crate) type EventService<S = ipc::Service> = event::PortFactory<S>;

/// Event ids on `state/<agent>/ev`.
pub mod event_ids {
    use iceoryx2::prelude::EventId;
    /// A sample was sent.
    pub const NEW_STATE: EventId = EventId::new(0);
    /// A publisher (notifier) of the agent appeared.
    pub const PUBLISHER_CREATED: EventId = EventId::new(1);
    /// A publisher (notifier) was dropped cleanly.
    pub const PUBLISHER_DROPPED: EventId = EventId::new(2);
    /// A publisher's process died (reported once someone ran the dead-node cleanup).
    pub const PUBLISHER_DEAD: EventId = EventId::new(3);
}

/// Name of the state service of `agent`.
pub fn state_service_name(agent: &str) -> String {
    format!("state/{agent}")
}

/// Name of the event service that accompanies `state/<agent>`.
pub fn event_service_name(agent: &str) -> String {
    format!("state/{agent}/ev")
}

fn check_agent(agent: &str) -> Result<(), TransportError> {
    let ok = !agent.is_empty()
        && agent.len() <= 64
        && agent
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-' || b == b'.');
    if ok {
        Ok(())
    } else {
        Err(TransportError::InvalidName {
            name: agent.to_string(),
            reason: "agent names are 1 ..= 64 characters of [A-Za-z0-9_.-]".into(),
        })
    }
}

fn service_name(name: &str) -> Result<ServiceName, TransportError> {
    ServiceName::new(name).map_err(|e| TransportError::InvalidName {
        name: name.to_string(),
        reason: format!("not a service name: {e:?}"),
    })
}

/// Opens (or creates) `state/<agent>` with exactly the run's limits.
pub(crate) fn open_state<S: Service>(
    node: &Node<S>,
    agent: &str,
    limits: &ServiceLimits,
) -> Result<(String, StateService<S>), TransportError> {
    check_agent(agent)?;
    limits.validate()?;
    let name = state_service_name(agent);
    let service = node
        .service_builder(&service_name(&name)?)
        .publish_subscribe::<[StateMsg]>()
        .max_publishers(limits.max_publishers)
        .max_subscribers(limits.max_subscribers)
        .max_nodes(limits.max_nodes)
        .subscriber_max_buffer_size(limits.buffer)
        .subscriber_max_borrowed_samples(1)
        .history_size(0)
        .enable_safe_overflow(limits.delivery == Delivery::Latest)
        .open_or_create()
        .map_err(|e| TransportError::OpenService {
            service: name.clone(),
            detail: format!("{e:?}"),
        })?;
    Ok((name, service))
}

/// Opens (or creates) `state/<agent>/ev`: one notifier per publisher, one listener per subscriber.
pub(crate) fn open_event<S: Service>(
    node: &Node<S>,
    agent: &str,
    limits: &ServiceLimits,
) -> Result<(String, EventService<S>), TransportError> {
    check_agent(agent)?;
    let name = event_service_name(agent);
    let service = node
        .service_builder(&service_name(&name)?)
        .event()
        .max_notifiers(limits.max_publishers)
        .max_listeners(limits.max_subscribers)
        .max_nodes(limits.max_nodes)
        .notifier_created_event(event_ids::PUBLISHER_CREATED)
        .notifier_dropped_event(event_ids::PUBLISHER_DROPPED)
        .notifier_dead_event(event_ids::PUBLISHER_DEAD)
        .open_or_create()
        .map_err(|e| TransportError::OpenService {
            service: name.clone(),
            detail: format!("{e:?}"),
        })?;
    Ok((name, service))
}
