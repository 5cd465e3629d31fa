//! Service limits: how every process of a run opens the state services (all with the same values).

use std::time::Duration;

use super::{StateMsg, TransportError};

/// What happens when a subscriber's queue is full.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Delivery {
    /// Deterministic mode: a subscriber's queue is never overwritten; the publisher blocks
    /// until the slowest subscriber has room (iceoryx2 `RetryUntilDelivered`, no safe overflow).
    /// A publisher blocked longer than [`ServiceLimits::stall_timeout`] fails instead of hanging.
    #[default]
    Lossless,
    /// Realtime mode: safe overflow, the oldest queued sample is overwritten and the publisher
    /// never blocks.
    Latest,
}

/// Limits of one state service `state/<agent>`, its event service and its observer
/// service `observe/<agent>`.
///
/// iceoryx2 fixes these when the first process creates the service; every later opener must
/// ask for the same (or smaller) values and the same [`Delivery`], so give every process of a
/// run the same `ServiceLimits`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ServiceLimits {
    /// Subscriber ports per state service (children of the agent + monitor + spare).
    pub max_subscribers: usize,
    /// Subscriber ports of the observer service (readers outside the run, see
    /// [`super::observer`]); 0: the agent has no observer service. Only publishers
    /// open the observer service, so only they need this.
    pub observers: usize,
    /// Publisher ports per service (1, or 2 so a restarted agent can open before its corpse is cleaned).
    pub max_publishers: usize,
    /// Nodes (processes) that may have the service open at once.
    pub max_nodes: usize,
    /// Samples queued per subscriber.
    pub buffer: usize,
    /// States per sample.
    pub max_batch: usize,
    pub delivery: Delivery,
    /// Lossless only: the longest one `publish` may block on a full subscriber queue before it
    /// fails with [`TransportError::Send`] (a dead or stuck subscriber must not hang the run).
    pub stall_timeout: Duration,
}

impl Default for ServiceLimits {
    fn default() -> Self {
        ServiceLimits {
            max_subscribers: 8,
            observers: 0,
            max_publishers: 2,
            max_nodes: 16,
            buffer: 64,
            max_batch: 16,
            delivery: Delivery::Lossless,
            stall_timeout: Duration::from_secs(10),
        }
    }
}

impl ServiceLimits {
    /// Limits for an agent with `children` subscribers, plus the monitor if `monitor`, plus one
    /// spare subscriber slot and a spare publisher slot for restarts.
    pub fn for_fanout(children: usize, monitor: bool, delivery: Delivery) -> Self {
        let subscribers = children + usize::from(monitor) + 1;
        ServiceLimits {
            max_subscribers: subscribers,
            max_publishers: 2,
            max_nodes: subscribers + 2,
            delivery,
            ..ServiceLimits::default()
        }
    }

    /// Rejects zero limits.
    pub fn validate(&self) -> Result<(), TransportError> {
        let fields = [
            ("max_subscribers", self.max_subscribers),
            ("max_publishers", self.max_publishers),
            ("max_nodes", self.max_nodes),
            ("buffer", self.buffer),
            ("max_batch", self.max_batch),
        ];
        for (name, value) in fields {
            if value == 0 {
                return Err(TransportError::InvalidLimits(format!(
                    "{name} must be at least 1"
                )));
            }
        }
        if self.observers > super::MAX_OBSERVERS {
            return Err(TransportError::InvalidLimits(format!(
                "observers must be at most {}",
                super::MAX_OBSERVERS
            )));
        }
        if self.max_nodes < 2 {
            return Err(TransportError::InvalidLimits(
                "max_nodes must be at least 2 (publisher and subscriber)".into(),
            ));
        }
        Ok(())
    }

    /// States one subscriber's queue holds when full (`buffer` samples of `max_batch`):
    /// the most one drain of it takes.
    pub fn queued_states(&self) -> usize {
        self.buffer * self.max_batch
    }

    /// Upper bound of one publisher's payload data segment in bytes (tmpfs pages are only
    /// committed when touched): every subscriber queue full, the most a publisher holds
    /// loaned ([`super::publisher::WARMED_SAMPLES`]) and one in flight.
    pub fn data_segment_bytes(&self) -> usize {
        let samples =
            self.max_subscribers * (self.buffer + 2) + super::publisher::WARMED_SAMPLES + 1;
        samples * self.max_batch * core::mem::size_of::<StateMsg>()
    }
}
