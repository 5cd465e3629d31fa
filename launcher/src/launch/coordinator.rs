//! What a host's supervisor agrees on with the other hosts of a run: when the run
//! starts, when the record is complete, and whether something failed elsewhere. A
//! single-host run agrees with nobody ([`Alone`]); a multi-host run with the other
//! hosts' launchers over the network (`crate::hosts::control`).

use formation_runtime::transport::monotonic_ns;
use std::time::Duration;

/// Why a multi-host run cannot go on.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum Trouble {
    /// Another host's launcher declared that it gave up (`abort/<host>`).
    #[error("host {0} gave up the run")]
    GaveUp(String),
    /// A host's launcher vanished before the verdict (its session is gone).
    #[error("lost host {0} (its launcher is gone)")]
    Lost(String),
}

pub trait Coordinator {
    /// Called in start-up with whether every local agent is ready: the start instant
    /// (this host's CLOCK_MONOTONIC ns) once the whole run may start.
    fn start(&mut self, locally_ready: bool, margin: Duration) -> anyhow::Result<Option<u64>>;
    /// This host's monitor has recorded every step.
    fn record_complete(&mut self);
    /// Some host's monitor has recorded every step (the agents may tear down).
    fn released(&self) -> bool;
    /// Why the run cannot go on: a host lost or given up.
    fn trouble(&self) -> Option<Trouble>;
    /// Deterministic faults across hosts: the host of the planned fault `index` has
    /// injected it (the reference's host holds its gate until then).
    fn fault_done(&self, index: usize) -> bool;
    /// This host injected the planned fault `index`.
    fn announce_fault(&mut self, index: usize);
}

/// A single-host run: it starts when its agents are ready.
#[derive(Debug, Default)]
pub struct Alone {
    complete: bool,
}

impl Coordinator for Alone {
    fn start(&mut self, locally_ready: bool, margin: Duration) -> anyhow::Result<Option<u64>> {
        Ok(locally_ready.then(|| monotonic_ns() + margin.as_nanos() as u64))
    }

    fn record_complete(&mut self) {
        self.complete = true;
    }

    fn released(&self) -> bool {
        self.complete
    }

    fn trouble(&self) -> Option<Trouble> {
        None
    }

    fn fault_done(&self, _index: usize) -> bool {
        true
    }

    fn announce_fault(&mut self, _index: usize) {}
}
