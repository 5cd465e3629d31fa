//! A private copy of this executable for the runs of a benchmark to start.
//!
//! The shared target/ may be rebuilt while a benchmark runs; once the file at
//! `current_exe()` is replaced, that path no longer names this process's binary
//! (Linux shows it as "... (deleted)") and spawning it fails or starts another
//! build. Every launch of one benchmark therefore starts the same copy, taken
//! from /proc/self/exe at the start, and removed at the end, with a copy of the
//! `formation-agent` beside it (if this one has it), which the launches start their
//! agents from.

use std::path::{Path, PathBuf};

use anyhow::Context;
use formation_launcher::launch::spawn::LOCAL_AGENT;

use tempfile::TempDir;

use super::tempdir;

pub struct Exe {
    path: PathBuf,
    _dir: TempDir,
}

impl Exe {
    pub fn pinned() -> anyhow::Result<Exe> {
        let dir = tempdir::new("exe")?;
        let path = dir.path().join("formation");
        std::fs::copy("/proc/self/exe", &path)
            .with_context(|| format!("cannot copy this executable to {}", path.display()))?;
        // The agents' executable, if this one has it beside it (else the launches
        // start their agents as `formation agent`, as a launch from here would).
        let agent = std::env::current_exe()
            .context("cannot find the formation executable")?
            .with_file_name(LOCAL_AGENT);
        if agent.is_file() {
            let copy = path.with_file_name(LOCAL_AGENT);
            std::fs::copy(&agent, &copy).with_context(|| {
                format!("cannot copy {} to {}", agent.display(), copy.display())
            })?;
        }
        Ok(Exe { path, _dir: dir })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }
}
