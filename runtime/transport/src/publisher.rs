//! The publishing side of one agent's state: one sample per batch, then one
//! notification, then the same states offered to the observers.

use std::mem::MaybeUninit;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use iceoryx2::port::BackpressureAction;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::update_connections::UpdateConnections as _;
use iceoryx2::prelude::*;
use iceoryx2::sample_mut_uninit::SampleMutUninit;

use super::observer::ObserverOutlet;
use super::services::{self, EventService, StateService, event_ids};
use super::{
    Delivery, ServiceLimits, StateSample, StateSubscriber, TransportError, WakeWord, monotonic_ns,
};

/// Samples a publisher may hold loaned at once: the run sends one at a time, and
/// [`StatePublisher::warm_up`] touches this many before the start (a deterministic
/// run of up to 1,024 steps sends no more than two).
pub const WARMED_SAMPLES: usize = 2;

/// Publishes one agent's states on `state/<agent>` and notifies `state/<agent>/ev` after each send.
///
/// `S` is iceoryx2's service type: [`ipc::Service`] for a port used by the thread
/// that made it (every agent), `ipc_threadsafe::Service` for one shared with other
/// threads (a gateway publishing from the network's receive callbacks). Both use the
/// same shared memory, so either end can be of either type.
///
/// Each sample is also offered to the observers on `observe/<agent>` (when the
/// limits give observer slots). The observers' path never fails a publish: if it
/// cannot be created or a sample cannot be offered, it is switched off for this
/// publisher and the reason is kept for [`StatePublisher::take_observer_fault`].
#[derive(Debug)]
pub struct StatePublisher<M: StateSample, S: Service = ipc::Service> {
    name: String,
    ev_name: String,
    max_batch: usize,
    // Ports before their services: fields drop in declaration order.
    observers: Option<ObserverOutlet<M, S>>,
    observers_off: AtomicBool,
    observer_fault: Mutex<Option<TransportError>>,
    publisher: Publisher<S, [M], ()>,
    notifier: Notifier<S>,
    /// The agent's word on the run's wake board, rung after every send (children
    /// waiting on the board instead of iceoryx2's events).
    wake: Option<WakeWord>,
    service: StateService<M, S>,
    _events: EventService<S>,
}

/// Quick retries of a blocked lossless send before it sleeps between retries.
const BACKPRESSURE_SPINS: u64 = 64;
/// Sleep between retries of a blocked lossless send.
const BACKPRESSURE_NAP: std::time::Duration = std::time::Duration::from_micros(50);

impl<M: StateSample, S: Service> StatePublisher<M, S> {
    /// Opens the agent's services (creating them if this is the first process) and its ports,
    /// in the namespace `node` was created in.
    pub fn create(
        node: &Node<S>,
        agent: &str,
        limits: &ServiceLimits,
    ) -> Result<Self, TransportError> {
        let (name, service) = services::open_state(node, agent, limits)?;
        let (ev_name, events) = services::open_event(node, agent, limits)?;
        let builder = service
            .publisher_builder()
            .initial_max_slice_len(limits.max_batch)
            .allocation_strategy(AllocationStrategy::Static)
            .max_loaned_samples(WARMED_SAMPLES);
        let builder = match limits.delivery {
            Delivery::Lossless => {
                let stall = limits.stall_timeout;
                builder
                    .backpressure_strategy(BackpressureStrategy::RetryUntilDelivered)
                    .set_backpressure_handler(move |info: &iceoryx2::port::BackpressureInfo| {
                        if info.elapsed_time > stall {
                            return BackpressureAction::DiscardDataAndFail;
                        }
                        // iceoryx2 retries with 10,000 yields before it sleeps, which
                        // starves the slow subscriber on a 2-core machine; after a
                        // few quick retries, wait in short sleeps instead.
                        if info.retries > BACKPRESSURE_SPINS {
                            std::thread::sleep(BACKPRESSURE_NAP);
                        }
                        BackpressureAction::Retry
                    })
            }
            Delivery::Latest => builder.backpressure_strategy(BackpressureStrategy::DiscardData),
        };
        let publisher = builder
            .create()
            .map_err(|e| TransportError::CreatePublisher {
                service: name.clone(),
                source: e,
            })?;
        let notifier = events
            .notifier_builder()
            .default_event_id(event_ids::NEW_STATE)
            .create()
            .map_err(|e| TransportError::CreateNotifier {
                service: ev_name.clone(),
                source: e,
            })?;
        let (observers, observer_fault) = match limits.observers {
            0 => (None, None),
            _ => match ObserverOutlet::create(node, agent, limits) {
                Ok(outlet) => (Some(outlet), None),
                Err(e) => (None, Some(e)),
            },
        };
        Ok(StatePublisher {
            name,
            ev_name,
            max_batch: limits.max_batch,
            observers_off: AtomicBool::new(observers.is_none()),
            observers,
            observer_fault: Mutex::new(observer_fault),
            publisher,
            notifier,
            wake: None,
            service,
            _events: events,
        })
    }

    /// This publisher, also ringing `word` (its agent's word on the run's wake
    /// board) after every send, after iceoryx2's notification.
    pub fn ringing(mut self, word: WakeWord) -> Self {
        self.wake = Some(word);
        self
    }

    /// Sends `batch` (1 ..= `max_batch` states) as ONE sample, every state stamped with the same
    /// `sent_ns`, then notifies the listeners once. With [`Delivery::Lossless`] this blocks while
    /// a subscriber's queue is full (failing after `stall_timeout`). Returns the number of
    /// subscribers the sample was delivered to.
    pub fn publish(&self, batch: &[M]) -> Result<usize, TransportError> {
        self.send(batch, false)
    }

    /// Like [`StatePublisher::publish`], but keeps each state's own `sent_ns`: a
    /// gateway republishing states that came from another host keeps their send time,
    /// so that receivers measure the age of the whole path.
    pub fn forward(&self, batch: &[M]) -> Result<usize, TransportError> {
        self.send(batch, true)
    }

    fn send(&self, batch: &[M], keep_stamps: bool) -> Result<usize, TransportError> {
        if batch.is_empty() || batch.len() > self.max_batch {
            return Err(TransportError::BatchSize {
                len: batch.len(),
                max: self.max_batch,
            });
        }
        let sample = self.loan(batch.len())?;
        let sent_ns = monotonic_ns();
        let stamped = |i: usize| {
            if keep_stamps {
                batch[i]
            } else {
                batch[i].stamped(sent_ns)
            }
        };
        let sample = sample.write_from_fn(stamped);
        let delivered = sample.send().map_err(|e| TransportError::Send {
            service: self.name.clone(),
            source: e,
        })?;
        self.notifier.notify().map_err(|e| TransportError::Notify {
            service: self.ev_name.clone(),
            source: e,
        })?;
        if let Some(word) = &self.wake {
            word.ring()?;
        }
        self.offer_observers(batch.len(), stamped);
        Ok(delivered)
    }

    /// Before the first send (once the handshake is done): opens the connections to
    /// the subscribers and listeners now (iceoryx2 would open them, mapping shared
    /// memory, in the first send), and touches the memory of the first `samples`
    /// samples the run will send (at most [`WARMED_SAMPLES`]), so that the first
    /// states cost what every other does. The pool hands out the most recently
    /// returned sample first, so the samples loaned here at once and dropped are the
    /// run's first loans: in a deterministic run of 600 steps (two samples of 512
    /// states) the second one's pages faulted in the loop.
    pub fn warm_up(&self, samples: usize) -> Result<(), TransportError> {
        let fail = |peers: &'static str| {
            move |e| TransportError::Connect {
                service: self.name.clone(),
                peers,
                source: e,
            }
        };
        self.publisher
            .update_connections()
            .map_err(fail("subscribers"))?;
        self.notifier
            .update_connections()
            .map_err(fail("listeners"))?;
        // Loaned together (each its own memory), written, and dropped unsent: they go
        // back to the pool.
        let loaned = (0..samples.clamp(1, WARMED_SAMPLES))
            .map(|_| Ok(self.loan(self.max_batch)?.write_from_fn(|_| M::default())))
            .collect::<Result<Vec<_>, TransportError>>()?;
        drop(loaned);
        Ok(())
    }

    /// A sample of `len` states, uninitialised.
    fn loan(&self, len: usize) -> Result<SampleMutUninit<S, [MaybeUninit<M>], ()>, TransportError> {
        self.publisher
            .loan_slice_uninit(len)
            .map_err(|e| TransportError::Loan {
                service: self.name.clone(),
                source: e,
            })
    }

    /// The same states to the observers, unless their path is off.
    fn offer_observers(&self, len: usize, stamped: impl FnMut(usize) -> M) {
        if self.observers_off.load(Ordering::Relaxed) {
            return;
        }
        let Some(outlet) = &self.observers else {
            return;
        };
        if let Err(e) = outlet.offer(len, stamped) {
            self.observers_off.store(true, Ordering::Relaxed);
            if let Ok(mut fault) = self.observer_fault.lock() {
                *fault = Some(e);
            }
        }
    }

    /// Why the observers' path was switched off, once (then `None`; it stays off).
    pub fn take_observer_fault(&self) -> Option<TransportError> {
        self.observer_fault.lock().ok().and_then(|mut f| f.take())
    }

    /// Subscriber ports currently connected to the service (any process). Samples published
    /// before a subscriber connected never reach it: wait for the expected count first.
    pub fn subscribers(&self) -> usize {
        self.service.dynamic_config().number_of_subscribers()
    }

    /// Start-up handshake: blocks (1 ms sleeps) until at least `expected` subscribers are
    /// connected, meanwhile calling [`StateSubscriber::connect`] on this process's own
    /// subscribers `own` so that a pipeline stage waiting for its children also lets its
    /// parent count it. Fails with [`TransportError::Handshake`] after `timeout`.
    pub fn await_subscribers(
        &self,
        expected: usize,
        own: &[&StateSubscriber<M>],
        timeout: Duration,
    ) -> Result<(), TransportError> {
        let start = Instant::now();
        loop {
            for sub in own {
                sub.connect()?;
            }
            let connected = self.subscribers();
            if connected >= expected {
                return Ok(());
            }
            if start.elapsed() > timeout {
                return Err(TransportError::Handshake {
                    service: self.name.clone(),
                    connected,
                    expected,
                    waited: timeout,
                });
            }
            std::thread::sleep(Duration::from_millis(1));
        }
    }

    /// The service name, `state/<agent>`.
    pub fn service_name(&self) -> &str {
        &self.name
    }

    /// States per sample this publisher accepts.
    pub fn max_batch(&self) -> usize {
        self.max_batch
    }
}
