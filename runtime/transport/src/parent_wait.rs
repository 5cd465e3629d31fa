//! How a process sleeps until its parent's next sample: iceoryx2's events (a
//! [`Waiter`]), or its parent's futex word on the run's wake board ([`WakeWord`]).

use std::time::Duration;

use super::{StateSample, StateSubscriber, TransportError, Waiter, WakeWord, monotonic_ns};

/// The wake-up of a process that waits on one subscriber, its parent's.
///
/// Both are level-triggered, as [`Waiter`] is: a wait returns at once while the
/// subscriber holds a sample not yet drained.
#[derive(Debug)]
pub enum ParentWait {
    /// epoll on the subscriber's listener (a datagram from the publisher per sample).
    Events(Waiter),
    /// The parent's word on the wake board: the subscriber must have been opened
    /// with [`StateSubscriber::open_unheard`] (or the publisher's datagrams are paid
    /// for nothing) and its publisher must ring the word
    /// ([`StatePublisher::ringing`](super::StatePublisher::ringing)).
    Board(WakeWord),
}

impl ParentWait {
    /// Events, with a waiter of its own.
    pub fn events() -> Result<Self, TransportError> {
        Ok(ParentWait::Events(Waiter::new()?))
    }

    /// Does now what the first wait on `sub` would otherwise do first: connect it
    /// and, for events, build the epoll set.
    pub fn prepare<M: StateSample>(&self, sub: &StateSubscriber<M>) -> Result<(), TransportError> {
        match self {
            ParentWait::Events(waiter) => waiter.prepare(&[sub]),
            ParentWait::Board(_) => sub.connect().map(|_| ()),
        }
    }

    /// Blocks until `sub` has a sample (`Ok(true)`) or `timeout` passed (`Ok(false)`).
    pub fn wait<M: StateSample>(
        &self,
        sub: &StateSubscriber<M>,
        timeout: Duration,
    ) -> Result<bool, TransportError> {
        let timeout = u64::try_from(timeout.as_nanos()).unwrap_or(u64::MAX);
        self.wait_until(sub, monotonic_ns().saturating_add(timeout))
    }

    /// Blocks until `sub` has a sample (`Ok(true)`) or the absolute `CLOCK_MONOTONIC`
    /// deadline in ns passed (`Ok(false)`).
    pub fn wait_until<M: StateSample>(
        &self,
        sub: &StateSubscriber<M>,
        deadline_ns: u64,
    ) -> Result<bool, TransportError> {
        match self {
            ParentWait::Events(waiter) => waiter.wait_until(&[sub], deadline_ns),
            ParentWait::Board(word) => {
                // The word first, then the look: a sample sent after the look rings it.
                let listening = word.listen();
                if sub.connect()? && sub.has_samples()? {
                    return Ok(true);
                }
                listening.wait_until(deadline_ns)
            }
        }
    }
}
