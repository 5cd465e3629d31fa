//! `formation clean`: removes what this user's dead runs left in /dev/shm and in
//! iceoryx2's folders (see [`crate::launch::dead_runs`]; odd entries, such as
//! symbolic links, folders named like shared memory and unparsable records, and
//! files that cannot be removed are reported, never fatal).

use crate::exit::Exit;
use crate::launch::dead_runs::clean_dead_runs;
use clap::Args;

#[derive(Debug, Args)]
pub struct CleanArgs {
    /// Only list what would be removed.
    #[arg(long)]
    pub dry_run: bool,
}

pub fn run(args: &CleanArgs) -> anyhow::Result<Exit> {
    let done = clean_dead_runs(args.dry_run);
    let verb = if args.dry_run {
        "would remove"
    } else {
        "removed"
    };
    for line in done.report_skipped() {
        println!("{line}");
    }
    println!(
        "{verb} {} files of {} dead runs; {} runs still alive were left alone; {} entries left alone",
        done.files,
        done.runs,
        done.kept_alive,
        done.skipped.len()
    );
    Ok(Exit::Passed)
}
