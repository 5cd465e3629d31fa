//! The run's iceoryx2 namespace, claimed for the launch: whatever way the launch
//! ends, what the run's processes left in it is removed and the claim let go, by
//! [`RunClaim::release`] (which says what could not be removed) or, on an early
//! return, when the claim is dropped.

use anyhow::Context;
use formation_runtime::transport::{OwnerLock, RunNamespace};
use std::path::Path;

/// Wipes again after the first while files of the run remain.
const WIPE_RETRIES: usize = 3;

/// A fresh namespace and the lock on its owner record.
pub struct RunClaim {
    ns: RunNamespace,
    lock: Option<OwnerLock>,
}

impl RunClaim {
    /// Claims a fresh namespace, records the run's output folder in it (where
    /// `formation top` finds the run among this user's live runs) and makes its
    /// shared memory owner-only.
    pub fn fresh(folder: &Path) -> anyhow::Result<RunClaim> {
        let ns = RunNamespace::fresh();
        let lock = ns.claim()?;
        let mut claim = RunClaim {
            ns,
            lock: Some(lock),
        };
        let abs = folder
            .canonicalize()
            .with_context(|| format!("cannot resolve {}", folder.display()))?;
        if let Some(lock) = &mut claim.lock {
            lock.record_folder(&abs)?;
        }
        claim.ns.secure_shared_memory()?;
        Ok(claim)
    }

    pub fn ns(&self) -> &RunNamespace {
        &self.ns
    }

    /// Removes what dead agents left in the namespace, then every file of the run,
    /// then the claim on it; says what could not be removed.
    pub fn release(mut self) -> anyhow::Result<()> {
        self.clean()
    }

    fn clean(&mut self) -> anyhow::Result<()> {
        let Some(lock) = self.lock.take() else {
            return Ok(());
        };
        let ns = &self.ns;
        let nodes = ns
            .remove_dead_nodes()
            .context("cleaning dead agents' resources");
        let mut wiped = ns.wipe().context("removing the run's shared memory");
        // A reader outside the run (an observer) may be creating its files just now:
        // what appears meanwhile goes too.
        for _ in 0..WIPE_RETRIES {
            if wiped.is_err() || ns.leftovers().is_empty() {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(10));
            wiped = ns.wipe().context("removing the run's shared memory");
        }
        ns.release(lock);
        nodes?;
        wiped?;
        let left = ns.leftovers();
        anyhow::ensure!(left.is_empty(), "files of run {} remain: {left:?}", ns.id());
        Ok(())
    }
}

impl Drop for RunClaim {
    /// An early return: the launch's own error is the one reported.
    fn drop(&mut self) {
        let _ = self.clean();
    }
}
