//! The receiving side of one agent's state: its queue of samples and its listener.

use std::cell::{Cell, OnceCell};

use iceoryx2::port::listener::Listener;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::port::update_connections::UpdateConnections as _;
use iceoryx2::prelude::*;

use super::services::{self, EventService, StateService};
use super::{ServiceLimits, StateSample, TransportError};

/// Subscribes to `state/<agent>` and listens on `state/<agent>/ev`.
///
/// The iceoryx2 subscriber port is created lazily, the first time a publisher of the agent is
/// seen (in `open`, [`StateSubscriber::connect`] or [`StateSubscriber::drain`]). iceoryx2 connects
/// a new subscriber port to every existing publisher *before* registering it, so when the
/// publisher's [`subscribers()`](super::StatePublisher::subscribers) counts it, the connection
/// is complete and a lossless publisher blocks on it instead of dropping. (A subscriber port
/// created before its publisher is only connected at its next receive; samples beyond the
/// queue sent in between would be silently discarded.)
#[derive(Debug)]
pub struct StateSubscriber<M: StateSample> {
    name: String,
    ev_name: String,
    buffer: usize,
    /// Whether the listener may hold events to consume (see `drain`).
    events_pending: Cell<bool>,
    // Ports before their services: fields drop in declaration order.
    subscriber: OnceCell<Subscriber<ipc::Service, [M], ()>>,
    /// `None` for a subscriber that is woken by a [`WakeBoard`](super::WakeBoard)
    /// instead ([`StateSubscriber::open_unheard`]).
    pub(crate) listener: Option<Listener<ipc::Service>>,
    service: StateService<M>,
    _events: EventService,
}

impl<M: StateSample> StateSubscriber<M> {
    /// Opens the agent's services (creating them if this process is first) and its ports,
    /// in the namespace `node` was created in.
    pub fn open(
        node: &Node<ipc::Service>,
        agent: &str,
        limits: &ServiceLimits,
    ) -> Result<Self, TransportError> {
        Self::open_with(node, agent, limits, true)
    }

    /// As [`StateSubscriber::open`], but without a listener: the publisher's
    /// notifications never reach this process (it costs the publisher nothing), and it
    /// learns of new samples from the publisher's [`WakeWord`](super::WakeWord) instead.
    /// A [`Waiter`](super::Waiter) refuses it.
    pub fn open_unheard(
        node: &Node<ipc::Service>,
        agent: &str,
        limits: &ServiceLimits,
    ) -> Result<Self, TransportError> {
        Self::open_with(node, agent, limits, false)
    }

    fn open_with(
        node: &Node<ipc::Service>,
        agent: &str,
        limits: &ServiceLimits,
        listens: bool,
    ) -> Result<Self, TransportError> {
        let (name, service) = services::open_state(node, agent, limits)?;
        let (ev_name, events) = services::open_event(node, agent, limits)?;
        // The listener first: a publisher appearing after this point wakes our waiter
        // (notifier-created event); one that appeared before is seen by `connect` below.
        let listener = match listens {
            true => Some(events.listener_builder().create().map_err(|e| {
                TransportError::CreateListener {
                    service: ev_name.clone(),
                    source: e,
                }
            })?),
            false => None,
        };
        let sub = StateSubscriber {
            name,
            ev_name,
            buffer: limits.buffer,
            events_pending: Cell::new(true),
            subscriber: OnceCell::new(),
            listener,
            service,
            _events: events,
        };
        sub.connect()?;
        Ok(sub)
    }

    /// Creates the subscriber port if a publisher exists and the port does not yet. Returns
    /// whether the port exists (the publisher side then counts this subscriber).
    pub fn connect(&self) -> Result<bool, TransportError> {
        if self.subscriber.get().is_some() {
            return Ok(true);
        }
        if self.publishers() == 0 {
            return Ok(false);
        }
        let port = self
            .service
            .subscriber_builder()
            .buffer_size(self.buffer)
            .create()
            .map_err(|e| TransportError::CreateSubscriber {
                service: self.name.clone(),
                source: e,
            })?;
        // Only this thread's `&self` can reach here: the cell is empty.
        let _ = self.subscriber.set(port);
        Ok(true)
    }

    /// Before the first receive (once connected): maps the publishers' memory now
    /// (iceoryx2 would in the first receive), so that the first state costs what
    /// every other does.
    pub fn warm_up(&self) -> Result<(), TransportError> {
        if let Some(subscriber) = self.subscriber.get() {
            subscriber
                .update_connections()
                .map_err(|e| TransportError::Connect {
                    service: self.name.clone(),
                    peers: "publishers",
                    source: e,
                })?;
        }
        Ok(())
    }

    /// Whether the subscriber port exists (see [`StateSubscriber::connect`]).
    pub fn is_connected(&self) -> bool {
        self.subscriber.get().is_some()
    }

    /// Consumes every queued sample, calling `f` on each state of each sample in order.
    /// Returns the number of states.
    ///
    /// The listener's events are consumed first, but only when a [`Waiter`](super::Waiter)
    /// saw the listener ready since the last drain (and on the first drain). iceoryx2
    /// coalesces notifications: while an event is unconsumed, further notifies cost the
    /// publisher no syscall, so busy polling with `drain` alone stays cheap on both sides.
    /// Consuming before receiving means a sample arriving during the drain leaves its event
    /// pending: no lost wake-up.
    pub fn drain(&self, mut f: impl FnMut(&M)) -> Result<usize, TransportError> {
        if self.events_pending.replace(false) {
            self.consume_events()?;
        }
        if !self.connect()? {
            return Ok(0);
        }
        let Some(subscriber) = self.subscriber.get() else {
            return Ok(0);
        };
        self.receive_all(subscriber, &mut f)
    }

    fn consume_events(&self) -> Result<(), TransportError> {
        let Some(listener) = &self.listener else {
            return Ok(());
        };
        listener
            .try_wait(|_| {})
            .map_err(|e| TransportError::ListenerWait {
                service: self.ev_name.clone(),
                source: e,
            })?;
        Ok(())
    }

    fn receive_all(
        &self,
        subscriber: &Subscriber<ipc::Service, [M], ()>,
        f: &mut impl FnMut(&M),
    ) -> Result<usize, TransportError> {
        let mut states = 0;
        loop {
            let sample = subscriber.receive().map_err(|e| TransportError::Receive {
                service: self.name.clone(),
                source: e,
            })?;
            let Some(sample) = sample else { break };
            for msg in sample.payload() {
                f(msg);
                states += 1;
            }
        }
        Ok(states)
    }

    /// Marks the listener as ready (set by the waiter when epoll reported it).
    pub(crate) fn flag_events(&self) {
        self.events_pending.set(true);
    }

    /// Whether a sample is queued (does not consume anything).
    pub fn has_samples(&self) -> Result<bool, TransportError> {
        let Some(subscriber) = self.subscriber.get() else {
            return Ok(false);
        };
        subscriber
            .has_samples()
            .map_err(|e| TransportError::Connect {
                service: self.name.clone(),
                peers: "publishers",
                source: e,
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
