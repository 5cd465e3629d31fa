//! The observers' path: every sample an agent publishes on `state/<agent>` is offered
//! again, with the same states, on `observe/<agent>`, a service of its own for readers
//! outside the run (tools, `examples/attach.py`).
//!
//! The state services are lossless in deterministic mode: a publisher waits for the
//! slowest of its subscribers, so a reader there that stops reading would hold the run
//! back (and would take a slot that restarts need). The observer service never makes
//! anyone wait: safe overflow (a full queue loses its oldest sample), a publisher that
//! discards instead of retrying, and slots of its own (`ServiceLimits::observers`). With
//! nobody attached, offering a sample costs one look at the service's subscriber count.

use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::port::update_connections::UpdateConnections as _;
use iceoryx2::prelude::*;

use super::services::{self, ObserverService};
use super::{ServiceLimits, StateSample, TransportError};

/// Most observer slots a run may ask for per agent.
pub const MAX_OBSERVERS: usize = 16;

/// Samples one observer may hold at once (receiving a third fails until one is released).
pub const OBSERVER_BORROWS: usize = 2;

/// The publishing end of `observe/<agent>`, owned by the agent's
/// [`StatePublisher`](super::StatePublisher).
#[derive(Debug)]
pub(crate) struct ObserverOutlet<M: StateSample, S: Service = ipc::Service> {
    name: String,
    // The port before its service: fields drop in declaration order.
    publisher: Publisher<S, [M], ()>,
    service: ObserverService<M, S>,
}

impl<M: StateSample, S: Service> ObserverOutlet<M, S> {
    /// Opens (or creates) the observer service of `agent` and a publisher on it.
    pub(crate) fn create(
        node: &Node<S>,
        agent: &str,
        limits: &ServiceLimits,
    ) -> Result<ObserverOutlet<M, S>, TransportError> {
        let (name, service) = services::open_observer(node, agent, limits)?;
        let publisher = service
            .publisher_builder()
            .initial_max_slice_len(limits.max_batch)
            .allocation_strategy(AllocationStrategy::Static)
            .max_loaned_samples(1)
            .backpressure_strategy(BackpressureStrategy::DiscardData)
            .create()
            .map_err(|e| TransportError::CreatePublisher {
                service: name.clone(),
                source: e,
            })?;
        Ok(ObserverOutlet {
            name,
            publisher,
            service,
        })
    }

    /// Offers `len` states as one sample, state `i` being `state(i)`. Nothing is
    /// copied while no observer is attached. Never waits. Returns the number of
    /// observers the sample reached.
    pub(crate) fn offer(
        &self,
        len: usize,
        state: impl FnMut(usize) -> M,
    ) -> Result<usize, TransportError> {
        // An observer's port is connected to this publisher before it is counted (and
        // `send` completes the connection), so none misses a sample by this shortcut.
        if self.service.dynamic_config().number_of_subscribers() == 0 {
            return Ok(0);
        }
        let sample = self
            .publisher
            .loan_slice_uninit(len)
            .map_err(|e| TransportError::Loan {
                service: self.name.clone(),
                source: e,
            })?;
        sample
            .write_from_fn(state)
            .send()
            .map_err(|e| TransportError::Send {
                service: self.name.clone(),
                source: e,
            })
    }
}

/// A reader of `observe/<agent>`: what a tool outside the run holds (it never creates
/// the service, and it may fall behind: its queue then loses the oldest samples).
#[derive(Debug)]
pub struct ObserverSubscriber<M: StateSample> {
    name: String,
    // The port before its service: fields drop in declaration order.
    subscriber: Subscriber<ipc::Service, [M], ()>,
    service: ObserverService<M>,
}

impl<M: StateSample> ObserverSubscriber<M> {
    /// Opens the observer service of `agent` in the namespace `node` was created in
    /// (fails while the agent has not created it yet) and subscribes with the
    /// service's largest queue.
    pub fn open(node: &Node<ipc::Service>, agent: &str) -> Result<Self, TransportError> {
        let name = services::observer_service_name(agent);
        let service_name =
            ServiceName::new(&name).map_err(|e| TransportError::InvalidServiceName {
                name: name.clone(),
                source: e,
            })?;
        let service = node
            .service_builder(&service_name)
            .publish_subscribe::<[M]>()
            .open()
            .map_err(|e| TransportError::OpenService {
                service: name.clone(),
                source: e.into(),
            })?;
        let subscriber = service.subscriber_builder().create().map_err(|e| {
            TransportError::CreateSubscriber {
                service: name.clone(),
                source: e,
            }
        })?;
        Ok(ObserverSubscriber {
            name,
            subscriber,
            service,
        })
    }

    /// Consumes every queued sample, calling `f` on each state in order. Returns the
    /// number of samples.
    pub fn drain(&self, mut f: impl FnMut(&M)) -> Result<usize, TransportError> {
        let mut samples = 0;
        while let Some(sample) = self
            .subscriber
            .receive()
            .map_err(|e| TransportError::Receive {
                service: self.name.clone(),
                source: e,
            })?
        {
            sample.payload().iter().for_each(&mut f);
            samples += 1;
        }
        Ok(samples)
    }

    /// Makes this reader's end of the connection to every publisher on the service
    /// now, without reading. Returns the number of publishers connected to (0 while
    /// the agent has none). iceoryx2 connects a subscriber when it reads; a reader
    /// that has not connected when a publisher sends and goes keeps nothing of it, so
    /// a reader is attached to an agent only once this returned at least 1.
    pub fn connect(&self) -> Result<usize, TransportError> {
        let publishers = self.publishers();
        if publishers == 0 {
            return Ok(0);
        }
        self.subscriber
            .update_connections()
            .map_err(|e| TransportError::Connect {
                service: self.name.clone(),
                peers: "publishers",
                source: e,
            })?;
        Ok(publishers)
    }

    /// Publisher ports on the service (0 between an agent's death and its restart).
    pub fn publishers(&self) -> usize {
        self.service.dynamic_config().number_of_publishers()
    }

    /// The service name, `observe/<agent>`.
    pub fn service_name(&self) -> &str {
        &self.name
    }
}
