//! A launch's `run.json` as a reader outside the run takes it: which namespace, which
//! launcher, which mode, and how to attach (`iceoryx2`). Every problem with the folder
//! is bad input (exit 2), naming the file (but memory that runs out while run.json is
//! read: exit 3).

use crate::exit::BadInput;
use formation_agents::Mode;
use formation_runtime::record::bounded_read::{ReadError, bounds, read_string};
use formation_runtime::transport::{Attachment, Liveness, RunNamespace};
use std::path::{Path, PathBuf};

/// The part of run.json a reader needs.
#[derive(Debug, serde::Deserialize)]
struct RunFile {
    run_id: String,
    launcher_pid: u32,
    /// Absent in run.json of older launches: deterministic or realtime unknown.
    #[serde(default)]
    mode: Option<Mode>,
    #[serde(default)]
    speed: Option<f64>,
    iceoryx2: Attachment,
}

/// A launch's folder and what its run.json says.
#[derive(Debug)]
pub struct LiveRun {
    pub dir: PathBuf,
    pub ns: RunNamespace,
    pub launcher_pid: u32,
    pub mode: Option<Mode>,
    pub speed: Option<f64>,
    pub attachment: Attachment,
}

impl LiveRun {
    /// Reads `dir/run.json` (within its bound) and checks that it names a run of this
    /// user.
    pub fn read(dir: &Path) -> anyhow::Result<LiveRun> {
        let path = dir.join("run.json");
        let text = read_string(&path, &bounds::RUN_FILE).map_err(|e| match e {
            ReadError::Unreadable { source, .. } => anyhow::Error::from(BadInput(format!(
                "{}: {source} (not a launch's folder?)",
                path.display()
            ))),
            e => e.into(),
        })?;
        let run: RunFile = serde_json::from_str(&text)
            .map_err(|e| BadInput(format!("{}: {e}", path.display())))?;
        let ns = RunNamespace::new(&run.run_id)
            .map_err(|e| BadInput(format!("{}: {e}", path.display())))?;
        let att = run.iceoryx2;
        if att.prefix != ns.prefix() || att.root_path != ns.root_path() {
            return Err(BadInput(format!(
                "{}: run {} is not this user's (prefix {}, root path {})",
                path.display(),
                run.run_id,
                att.prefix,
                att.root_path
            ))
            .into());
        }
        Ok(LiveRun {
            dir: dir.to_path_buf(),
            ns,
            launcher_pid: run.launcher_pid,
            mode: run.mode,
            speed: run.speed,
            attachment: att,
        })
    }

    /// The run.json file.
    pub fn file(&self) -> PathBuf {
        self.dir.join("run.json")
    }

    /// Whether the run goes on: its iceoryx2 folder exists and its launcher holds the
    /// run's owner record. (The launcher removes the folder first at the end.)
    pub fn is_live(&self) -> bool {
        self.ns.root().is_dir() && matches!(self.ns.liveness(), Ok(Liveness::Alive))
    }

    /// Bad input unless the run is live.
    pub fn ensure_live(&self) -> Result<(), BadInput> {
        if self.is_live() {
            Ok(())
        } else {
            Err(BadInput(format!(
                "{}: run {} is not live (it has ended, or not begun)",
                self.file().display(),
                self.ns.id()
            )))
        }
    }
}
