//! What this user's dead runs left in /dev/shm and in iceoryx2's folders, removed: a
//! run is alive while its launcher holds the lock on its owner record (whatever PID
//! namespace it lives in); other users' files are never looked at; odd entries and
//! files that cannot be removed are reported, never fatal. Every launch cleans
//! first; `formation clean` does only this.

use formation_runtime::transport::{
    Liveness, Oddity, RunNamespace, base_dir_problem, runs_of_this_user,
};

/// What one clean did.
#[derive(Debug, Default)]
pub struct Cleaned {
    pub runs: usize,
    pub files: usize,
    pub kept_alive: usize,
    /// Entries left alone, and files that could not be removed, with the reason.
    pub skipped: Vec<Oddity>,
}

impl Cleaned {
    /// One line per entry left alone.
    pub fn report_skipped(&self) -> Vec<String> {
        self.skipped
            .iter()
            .map(|o| format!("left alone: {}: {}", o.path.display(), o.why))
            .collect()
    }
}

/// Wipes every run of this user whose launcher is dead.
pub fn clean_dead_runs(dry_run: bool) -> Cleaned {
    let mut done = Cleaned::default();
    for candidate in runs_of_this_user() {
        let ns = match candidate {
            Ok(ns) => ns,
            Err(odd) => {
                done.skipped.push(odd);
                continue;
            }
        };
        match alive(&ns) {
            Err(odd) => {
                done.skipped.push(odd);
                continue;
            }
            Ok(true) => {
                done.kept_alive += 1;
                continue;
            }
            Ok(false) => {}
        }
        done.runs += 1;
        if dry_run {
            done.files += ns.leftovers().len();
            continue;
        }
        if let Err(e) = ns.remove_dead_nodes() {
            done.skipped.push(Oddity {
                path: ns.root().to_path_buf(),
                why: format!("iceoryx2's cleanup of its dead nodes failed: {e}"),
            });
        }
        let wiped = ns.wipe_all();
        done.files += wiped.removed;
        done.skipped.extend(wiped.failed);
        done.skipped.extend(ns.remove_records());
    }
    let base = formation_runtime::transport::base_dir();
    if !dry_run && base_dir_problem(&base).is_none() {
        // This user's base folder goes too once no run is left in it.
        let _ = std::fs::remove_dir(base);
    }
    done
}

/// A run without an owner record younger than this may still be setting up.
const GRACE: std::time::Duration = std::time::Duration::from_secs(60);

fn alive(ns: &RunNamespace) -> Result<bool, Oddity> {
    Ok(match ns.liveness()? {
        Liveness::Alive => true,
        Liveness::Dead => false,
        Liveness::NoOwner => {
            let young = ns
                .leftovers()
                .iter()
                .filter_map(|p| p.symlink_metadata().ok())
                .filter_map(|m| m.modified().ok())
                .any(|t| t.elapsed().is_ok_and(|age| age < GRACE));
            young || ns.live_nodes().unwrap_or(0) > 0
        }
    })
}
