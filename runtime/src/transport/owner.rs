//! Which process owns a run: `BASE_DIR/<run id>.owner` holds the launcher's pid and
//! its start time (so that a recycled pid is not mistaken for the owner), and the
//! list of every run on this machine, for `formation clean`.

use super::namespace::{BASE_DIR, SHM_DIR};
use super::{RunNamespace, TransportError};
use std::path::{Path, PathBuf};

fn owner_file(run_id: &str) -> PathBuf {
    Path::new(BASE_DIR).join(format!("{run_id}.owner"))
}

/// The kernel's start time of `pid` (field 22 of /proc/<pid>/stat), if it lives.
fn start_time(pid: u32) -> Option<u64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The command name (field 2) may hold spaces; fields after it follow the last ')'.
    let after = stat.rsplit_once(')')?.1;
    after.split_whitespace().nth(19)?.parse().ok()
}

impl RunNamespace {
    /// Records this process as the run's owner.
    pub fn claim(&self) -> Result<(), TransportError> {
        let pid = std::process::id();
        let started = start_time(pid).unwrap_or(0);
        let path = owner_file(self.id());
        let write = || {
            std::fs::create_dir_all(BASE_DIR)
                .and_then(|()| std::fs::write(&path, format!("{pid} {started}\n")))
        };
        // Another run's release may remove the (then empty) base folder in between: once more.
        write()
            .or_else(|_| write())
            .map_err(|source| TransportError::Wipe {
                path: path.clone(),
                source,
            })
    }

    /// Makes every shared-memory file of the run owner-only. iceoryx2 creates one of
    /// them, the 16-byte global management segment (a node counter), readable and
    /// writable by everyone; the launcher creates it first, through a node of its own,
    /// and restricts it before any agent starts.
    pub fn restrict_permissions(&self) -> Result<(), TransportError> {
        drop(self.create_node("launcher")?);
        use std::os::unix::fs::PermissionsExt;
        for path in super::cleanup::shm_files(self.prefix()) {
            std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o600)).map_err(
                |source| TransportError::Wipe {
                    path: path.clone(),
                    source,
                },
            )?;
        }
        Ok(())
    }

    /// Removes the owner record (after the run's files are wiped), and the base folder
    /// if no other run uses it.
    pub fn release(&self) {
        let _ = std::fs::remove_file(owner_file(self.id()));
        let _ = std::fs::remove_dir(BASE_DIR);
    }

    /// Whether the run's owner is alive; `None` when the run has no owner record.
    pub fn owner_alive(&self) -> Option<bool> {
        let text = std::fs::read_to_string(owner_file(self.id())).ok()?;
        let mut words = text
            .split_whitespace()
            .filter_map(|w| w.parse::<u64>().ok());
        let (pid, started) = (words.next()?, words.next()?);
        Some(start_time(pid as u32).is_some_and(|s| s == started))
    }
}

/// Every run that has anything on this machine: folders and owner records under
/// BASE_DIR, and `fm<id>_` prefixes in /dev/shm.
pub fn runs_on_machine() -> Vec<RunNamespace> {
    let mut ids: Vec<String> = Vec::new();
    if let Ok(entries) = std::fs::read_dir(BASE_DIR) {
        for e in entries.filter_map(Result::ok) {
            let name = e.file_name().to_string_lossy().to_string();
            ids.push(name.strip_suffix(".owner").unwrap_or(&name).to_string());
        }
    }
    if let Ok(entries) = std::fs::read_dir(SHM_DIR) {
        for e in entries.filter_map(Result::ok) {
            let name = e.file_name().to_string_lossy().to_string();
            if let Some(id) = name
                .strip_prefix("fm")
                .and_then(|rest| rest.split_once('_'))
                .map(|(id, _)| id)
            {
                ids.push(id.to_string());
            }
        }
    }
    ids.sort();
    ids.dedup();
    ids.iter()
        .filter_map(|id| RunNamespace::new(id).ok())
        .collect()
}
