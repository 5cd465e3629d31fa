//! Service names and how the state, event and observer services of one agent are opened.

use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::{event, publish_subscribe};

use super::{Delivery, ServiceLimits, StateSample, TransportError};

/// A sample: a batch of consecutive states of one agent.
pub(crate) type StateService<M, S = ipc::Service> = publish_subscribe::PortFactory<S, [M], ()>;
pub(crate) type EventService<S = ipc::Service> = event::PortFactory<S>;
/// The observers' lossy copy of `state/<agent>` (see [`super::observer`]).
pub(crate) type ObserverService<M, S = ipc::Service> = publish_subscribe::PortFactory<S, [M], ()>;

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

/// Name of the observer service of `agent`: the same samples as `state/<agent>`, for
/// readers outside the run, never waited for.
pub fn observer_service_name(agent: &str) -> String {
    format!("observe/{agent}")
}

/// The services of one agent, by their iceoryx2 names.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct ServiceNames {
    /// `state/<agent>`: the run's own publish-subscribe service (children, monitor, gateway).
    pub state: String,
    /// `state/<agent>/ev`: its event service (a notification per sample).
    pub event: String,
    /// `observe/<agent>`: the observers' copy; absent when the run has no observer slots.
    pub observer: Option<String>,
}

impl ServiceNames {
    /// The names of `agent`'s services in a run with `observers` observer slots.
    pub fn of(agent: &str, observers: usize) -> ServiceNames {
        ServiceNames {
            state: state_service_name(agent),
            event: event_service_name(agent),
            observer: (observers > 0).then(|| observer_service_name(agent)),
        }
    }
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

pub(crate) fn service_name(name: &str) -> Result<ServiceName, TransportError> {
    ServiceName::new(name).map_err(|e| TransportError::InvalidServiceName {
        name: name.to_string(),
        source: e,
    })
}

/// What differs between the two publish-subscribe services of an agent.
struct Room {
    subscribers: usize,
    nodes: usize,
    borrowed: usize,
    safe_overflow: bool,
}

/// Opens (or creates) the publish-subscribe service `name` of the run's states.
fn open_states<M: StateSample, S: Service>(
    node: &Node<S>,
    name: String,
    limits: &ServiceLimits,
    room: Room,
) -> Result<(String, StateService<M, S>), TransportError> {
    limits.validate()?;
    let service = node
        .service_builder(&service_name(&name)?)
        .publish_subscribe::<[M]>()
        .max_publishers(limits.max_publishers)
        .max_subscribers(room.subscribers)
        .max_nodes(room.nodes)
        .subscriber_max_buffer_size(limits.buffer)
        .subscriber_max_borrowed_samples(room.borrowed)
        .history_size(0)
        .enable_safe_overflow(room.safe_overflow)
        .open_or_create()
        .map_err(|e| TransportError::OpenService {
            service: name.clone(),
            source: e.into(),
        })?;
    Ok((name, service))
}

/// Opens (or creates) `state/<agent>` with exactly the run's limits.
pub(crate) fn open_state<M: StateSample, S: Service>(
    node: &Node<S>,
    agent: &str,
    limits: &ServiceLimits,
) -> Result<(String, StateService<M, S>), TransportError> {
    check_agent(agent)?;
    let room = Room {
        subscribers: limits.max_subscribers,
        nodes: limits.max_nodes,
        borrowed: 1,
        safe_overflow: limits.delivery == Delivery::Latest,
    };
    open_states(node, state_service_name(agent), limits, room)
}

/// Opens (or creates) `observe/<agent>` with room for `limits.observers` subscribers:
/// safe overflow (a full queue loses its oldest sample, the publisher never waits),
/// no history, queues of `limits.buffer` samples of up to `limits.max_batch` states.
pub(crate) fn open_observer<M: StateSample, S: Service>(
    node: &Node<S>,
    agent: &str,
    limits: &ServiceLimits,
) -> Result<(String, ObserverService<M, S>), TransportError> {
    check_agent(agent)?;
    let room = Room {
        subscribers: limits.observers,
        nodes: limits.max_publishers + limits.observers,
        borrowed: super::OBSERVER_BORROWS,
        safe_overflow: true,
    };
    open_states(node, observer_service_name(agent), limits, room)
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
            source: e.into(),
        })?;
    Ok((name, service))
}
