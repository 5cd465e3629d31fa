//! `formation clean`: removes what dead runs left in /dev/shm and iceoryx2's folders,
//! never touching a run whose launcher (or, for runs without one, any node) lives.

use crate::exit::Exit;
use clap::Args;
use formation_runtime::transport::{RunNamespace, runs_on_machine};

#[derive(Debug, Args)]
pub struct CleanArgs {
    /// Only list what would be removed.
    #[arg(long)]
    pub dry_run: bool,
}

/// What one clean did.
#[derive(Debug, Default)]
pub struct Cleaned {
    pub runs: usize,
    pub files: usize,
    pub kept_alive: usize,
}

/// Wipes every run on this machine whose owner is dead.
pub fn clean_dead_runs(dry_run: bool) -> anyhow::Result<Cleaned> {
    let mut done = Cleaned::default();
    for ns in runs_on_machine() {
        if alive(&ns)? {
            done.kept_alive += 1;
            continue;
        }
        done.runs += 1;
        if dry_run {
            done.files += ns.leftovers().len();
            continue;
        }
        ns.remove_dead_nodes()?;
        done.files += ns.wipe()?;
        ns.release();
    }
    Ok(done)
}

/// A run without an owner record younger than this may still be setting up.
const GRACE: std::time::Duration = std::time::Duration::from_secs(60);

fn alive(ns: &RunNamespace) -> anyhow::Result<bool> {
    Ok(match ns.owner_alive() {
        Some(alive) => alive,
        None => {
            let young = std::fs::metadata(ns.root())
                .and_then(|m| m.modified())
                .is_ok_and(|t| t.elapsed().is_ok_and(|age| age < GRACE));
            young || ns.live_nodes()? > 0
        }
    })
}

pub fn run(args: &CleanArgs) -> anyhow::Result<Exit> {
    let done = clean_dead_runs(args.dry_run)?;
    let verb = if args.dry_run {
        "would remove"
    } else {
        "removed"
    };
    println!(
        "{verb} {} files of {} dead runs; {} runs still alive were left alone",
        done.files, done.runs, done.kept_alive
    );
    Ok(Exit::Passed)
}
