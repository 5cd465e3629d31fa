//! A private copy of this executable for the runs of a benchmark to start.
//!
//! The shared target/ may be rebuilt while a benchmark runs; once the file at
//! `current_exe()` is replaced, that path no longer names this process's binary
//! (Linux shows it as "... (deleted)") and spawning it fails or starts another
//! build. Every launch of one benchmark therefore starts the same copy, taken
//! from /proc/self/exe at the start, and removed at the end.

use std::path::{Path, PathBuf};

use anyhow::Context;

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
        Ok(Exe { path, _dir: dir })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }
}
