//! Realtime in: a remote agent's states are checked and published into this host's
//! shared memory from Zenoh's receive callback itself, with no hop to another thread
//! on the way. The callback only appends them to `pending`; the gateway's main loop
//! takes them on its own tick and journals them, in order (no wake-up per state).
//!
//! The mirror publishers are of iceoryx2's `ipc_threadsafe` service type, which shares
//! `ipc`'s shared memory with the vehicles' ports and may be used from any thread.

use crate::admission::RunSteps;
use formation_runtime::transport::{
    StatePublisher, StateSample, decode, realtime_minus_monotonic_ns,
};
use iceoryx2::prelude::ipc_threadsafe;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

/// The mirror publishers' service type.
pub type MirrorService = ipc_threadsafe::Service;

/// One remote agent's live stream, owned by its Zenoh subscriber's callback.
pub struct Live<M: StateSample> {
    pub publisher: Arc<StatePublisher<M, MirrorService>>,
    /// The newest step forwarded (only newer states go on).
    pub newest: Option<u64>,
    /// CLOCK_REALTIME of the sender's host minus this host's (ns).
    pub offset_ns: i64,
    pub tag: u64,
    pub cut: Arc<AtomicBool>,
    /// Forwarded, not yet taken by the main loop to be journaled.
    pub pending: Vec<M>,
    /// Why the callback could not publish (the gateway then fails).
    pub failed: Option<String>,
    /// Batches that were not this run's, or malformed.
    pub batches_rejected: u64,
    /// States that failed the checks or were not newer.
    pub states_rejected: u64,
    /// The run's steps and clock, which every state must be of.
    steps: RunSteps,
    /// States refused as not of the run (past its end, at another time than their
    /// step's, ahead of the clock).
    pub out_of_run: u64,
    states: Vec<M>,
}

impl<M: StateSample> Live<M> {
    pub fn new(
        publisher: Arc<StatePublisher<M, MirrorService>>,
        newest: Option<u64>,
        offset_ns: i64,
        tag: u64,
        cut: Arc<AtomicBool>,
        steps: RunSteps,
    ) -> Live<M> {
        Live {
            publisher,
            newest,
            offset_ns,
            tag,
            cut,
            pending: Vec::new(),
            failed: None,
            batches_rejected: 0,
            states_rejected: 0,
            steps,
            out_of_run: 0,
            states: Vec::new(),
        }
    }

    /// One batch from the network: decoded, stamped on this host's clock, the newer
    /// states that pass the checks published at once, then handed on for the journal.
    pub fn deliver(&mut self, bytes: &[u8]) {
        // A partition (`cut`): what arrives is dropped, as the network would.
        if self.cut.load(Ordering::Relaxed) || self.failed.is_some() {
            return;
        }
        self.states.clear();
        if decode(self.tag, bytes, &mut self.states).is_err() {
            self.batches_rejected += 1;
            return;
        }
        // The sender's realtime stamp, on this host's monotonic clock.
        let shift = realtime_minus_monotonic_ns() + self.offset_ns;
        let first = self.pending.len();
        for m in &self.states {
            // Checked before "newer": a state ahead of the clock never becomes the
            // newest, which would make every real state after it look old.
            if m.check().is_ok() && self.steps.admit(m).is_err() {
                self.out_of_run += 1;
                continue;
            }
            let newer = self.newest.is_none_or(|n| m.step() > n);
            if newer && m.check().is_ok() {
                self.newest = Some(m.step());
                self.pending
                    .push(m.stamped((m.sent_ns() as i64 - shift).max(0) as u64));
            } else {
                self.states_rejected += 1;
            }
        }
        for chunk in self.pending[first..].chunks(self.publisher.max_batch()) {
            if let Err(e) = self.publisher.forward(chunk) {
                self.failed = Some(format!("publishing {}: {e}", self.publisher.service_name()));
                return;
            }
        }
        crate::outlet::report_observer_fault(&self.publisher);
    }
}

/// A live stream shared between its callback and the gateway (which reads its counts
/// at the end).
pub type SharedLive<M> = Arc<Mutex<Live<M>>>;

/// The callback's side: delivers under the stream's lock (Zenoh may call a
/// subscriber's callback from more than one thread).
pub fn deliver<M: StateSample>(live: &SharedLive<M>, bytes: &[u8]) {
    // A poisoned lock means a callback panicked: nothing more is delivered.
    if let Ok(mut live) = live.lock() {
        live.deliver(bytes);
    }
}
