//! Where an agent's states leave it: first its journal, then shared memory.

use crate::Msg;
use crate::{AgentError, Mode};
use formation_runtime::RunGroup;
use formation_runtime::transport::{
    Appends, JournalWriter, StatePublisher, StateSample, journal_path,
};
use iceoryx2::prelude::{Service, ipc};
use std::path::Path;
use std::sync::Arc;

/// `G` is the run's group, `S` the publisher's iceoryx2 service type (see
/// [`StatePublisher`]).
pub struct Outlet<G: RunGroup, S: Service = ipc::Service> {
    journal: JournalWriter<Msg<G>>,
    publisher: Arc<StatePublisher<Msg<G>, S>>,
}

impl<G: RunGroup, S: Service> Outlet<G, S> {
    /// The outlet of `agent`, journaling as `appends` says (see
    /// [`crate::prefault::journal_appends`]).
    pub fn new(
        journal_dir: &Path,
        agent: &str,
        publisher: StatePublisher<Msg<G>, S>,
        appends: Appends,
        mode: Mode,
    ) -> Result<Outlet<G, S>, AgentError> {
        let journal = JournalWriter::open(&journal_path(journal_dir, agent), appends)?;
        // A realtime agent's last sign of life is its last state's tick (the
        // supervisor's `last_sign_of_life`): its journal need not stamp the file's time.
        let journal = match mode {
            Mode::Realtime => journal.without_file_time(),
            Mode::Deterministic => journal,
        };
        Ok(Outlet {
            journal,
            publisher: Arc::new(publisher),
        })
    }

    /// Maps room for the next `states` states of the journal and touches its pages
    /// (before a loop's start; see [`crate::prefault`]).
    pub fn reserve(&mut self, states: u64) -> Result<(), AgentError> {
        Ok(self.journal.reserve(states)?)
    }

    /// The publisher, for a thread that publishes without journaling (a realtime
    /// gateway's receive callback; journaled later with [`Outlet::record`]).
    pub fn live(&self) -> Arc<StatePublisher<Msg<G>, S>> {
        self.publisher.clone()
    }

    /// States already recorded (a restarted agent resumes after them).
    pub fn recorded(&self) -> u64 {
        self.journal.len()
    }

    /// The last state this agent published before it was restarted.
    pub fn last(&self) -> Result<Option<Msg<G>>, AgentError> {
        Ok(self.journal.last()?)
    }

    /// Every state this agent published before it was restarted, from step 0 (what a
    /// vehicle with a body resumes its body from).
    pub fn all(&self) -> Result<Vec<Msg<G>>, AgentError> {
        Ok(self.journal.all()?)
    }

    pub fn publisher(&self) -> &StatePublisher<Msg<G>, S> {
        &self.publisher
    }

    pub fn max_batch(&self) -> usize {
        self.publisher.max_batch()
    }

    /// Publishes without journaling (only for deliberately bad test samples).
    pub fn publish_only(&mut self, msg: &Msg<G>) -> Result<(), AgentError> {
        self.publisher.publish(std::slice::from_ref(msg))?;
        Ok(())
    }

    /// Journals then publishes `batch` (write-ahead: whatever a receiver could have
    /// seen is in the journal).
    pub fn send(&mut self, batch: &[Msg<G>]) -> Result<(), AgentError> {
        for chunk in batch.chunks(self.publisher.max_batch()) {
            self.journal.append(chunk)?;
            self.publisher.publish(chunk)?;
        }
        report_observer_fault(&self.publisher);
        Ok(())
    }

    /// As [`Outlet::send`], keeping each state's own send stamp (a gateway's mirror
    /// of another host's agent).
    pub fn forward(&mut self, batch: &[Msg<G>]) -> Result<(), AgentError> {
        for chunk in batch.chunks(self.publisher.max_batch()) {
            self.journal.append(chunk)?;
            self.publisher.forward(chunk)?;
        }
        report_observer_fault(&self.publisher);
        Ok(())
    }

    /// Journals `batch` without publishing it (it must continue the journal).
    pub fn record(&mut self, batch: &[Msg<G>]) -> Result<(), AgentError> {
        Ok(self.journal.append(batch)?)
    }
}

/// The observers' path never stops the run; when it breaks, the agent's log says why
/// (once) and the run goes on without it.
pub(crate) fn report_observer_fault<M: StateSample, S: Service>(publisher: &StatePublisher<M, S>) {
    if let Some(e) = publisher.take_observer_fault() {
        eprintln!("{}: observers switched off: {e}", publisher.service_name());
    }
}
