//! `journal/supervision.json`: the supervisor's record while the run lasts (faults
//! so far, restarts per agent), rewritten atomically whenever it changes, for tools
//! that watch a live run (`formation top`). It goes with the journals at the end,
//! when the final record is written as `supervision.json`.

use super::records::SupervisionRecord;
use formation_runtime::record::write_atomic;
use std::io::Write;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Looked at no more often than this (what `formation top` refreshes at), so that a
/// run of a thousand agents does not serialise its record at every wake-up.
pub const EVERY: Duration = Duration::from_millis(100);

/// The file's name inside the run's `journal/` folder.
pub const FILE_NAME: &str = "supervision.json";

/// Writes the record when it differs from what was last written.
#[derive(Debug)]
pub struct LiveRecord {
    path: PathBuf,
    last: String,
    looked: Option<Instant>,
    /// A write failed once: said on stderr, not again.
    warned: bool,
}

impl LiveRecord {
    /// The live record inside `journals` (the run's `journal/` folder).
    pub fn new(journals: &std::path::Path) -> LiveRecord {
        LiveRecord {
            path: journals.join(FILE_NAME),
            last: String::new(),
            looked: None,
            warned: false,
        }
    }

    /// Whether [`EVERY`] has passed since the last look (the caller then builds the
    /// record and calls [`LiveRecord::update`]).
    pub fn due(&self) -> bool {
        self.looked.is_none_or(|t| t.elapsed() >= EVERY)
    }

    /// Writes `record` if it changed. A failure does not touch the run (the final
    /// record does not depend on this file): it is said once.
    pub fn update(&mut self, record: &SupervisionRecord) {
        self.looked = Some(Instant::now());
        let Ok(text) = serde_json::to_string(record) else {
            return;
        };
        if text == self.last {
            return;
        }
        match write_atomic(&self.path, |w| w.write_all(text.as_bytes())) {
            Ok(()) => self.last = text,
            Err(e) if !self.warned => {
                self.warned = true;
                eprintln!("formation: the live supervision record is not kept up: {e}");
            }
            Err(_) => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::launch::records::AgentRecord;

    fn record(restarts: u32) -> SupervisionRecord {
        SupervisionRecord {
            on_crash: formation_runtime::scenario::OnCrash::Restart,
            max_restarts: 5,
            faults: Vec::new(),
            agents: vec![AgentRecord {
                id: "v1".into(),
                restarts,
                ..AgentRecord::default()
            }],
            aborted: None,
        }
    }

    #[test]
    fn the_record_is_written_when_it_changes_only() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join(FILE_NAME);
        let mut live = LiveRecord::new(dir.path());
        assert!(live.due());
        live.update(&record(0));
        assert!(!live.due(), "looked at just now");
        let text = std::fs::read_to_string(&path).expect("written");
        assert!(text.contains("\"restarts\":0"), "{text}");
        // The same record again is not rewritten.
        std::fs::remove_file(&path).expect("remove");
        live.update(&record(0));
        assert!(!path.exists());
        live.update(&record(1));
        let text = std::fs::read_to_string(&path).expect("rewritten");
        assert!(text.contains("\"restarts\":1"), "{text}");
    }
}
