//! The supervisor's record as `formation top` reads it while the run lasts
//! (`journal/supervision.json`, see `launch::live_record`): the faults so far and the
//! restarts per agent.

use crate::launch::live_record;
use crate::launch::records::{AgentRecord, FaultKind, Phase};
use formation_runtime::record::bounded_read::{bounds, read_bytes};
use std::path::{Path, PathBuf};

/// One fault, as the launcher recorded it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Fault {
    pub kind: FaultKind,
    pub agent: String,
    pub phase: Phase,
    /// Scenario time it was planned for (none for a crash).
    #[serde(default)]
    pub at: Option<f64>,
    /// The process signalled (or that died).
    pub pid: u32,
    /// Injected by the launcher (a planned fault), or seen (a crash).
    pub injected: bool,
    #[serde(default)]
    pub detected_after_ms: Option<f64>,
    #[serde(default)]
    pub recovered_after_ms: Option<f64>,
    /// How it ended, worded as `launch` prints it (`pending` while it has not).
    pub outcome: String,
}

#[derive(Debug, Default, serde::Deserialize)]
struct Record {
    faults: Vec<Fault>,
    agents: Vec<AgentRecord>,
}

/// The newest record read.
#[derive(Debug)]
pub struct Supervision {
    path: PathBuf,
    record: Record,
}

impl Supervision {
    /// The live record of the launch in `dir`.
    pub fn of(dir: &Path) -> Supervision {
        Supervision {
            path: dir.join("journal").join(live_record::FILE_NAME),
            record: Record::default(),
        }
    }

    /// Reads the file again (within its bound: never a FIFO, a device or more than a
    /// record can be). The launcher replaces it whole, so a read sees one version or
    /// the other; a missing or unreadable file keeps what was read before.
    pub fn refresh(&mut self) {
        if let Some(record) = read_bytes(&self.path, &bounds::SUPERVISION)
            .ok()
            .and_then(|bytes| serde_json::from_slice(&bytes).ok())
        {
            self.record = record;
        }
    }

    pub fn faults(&self) -> &[Fault] {
        &self.record.faults
    }

    /// Restarts of agent `id` so far.
    pub fn restarts(&self, id: &str) -> u32 {
        self.record
            .agents
            .iter()
            .find(|a| a.id == id)
            .map_or(0, |a| a.restarts)
    }
}
