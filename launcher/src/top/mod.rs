//! `formation top [RUN_DIR]`: a live view of a running launch. It attaches read-only
//! through the run's `run.json` to every agent's observer service (one slot each; the
//! service drops for a reader that falls behind, so it never slows the run), follows
//! the agents across their restarts, and shows at 10 Hz per agent its parent, step,
//! formation error, twist, input ages, deadline misses, restarts and stalls, the run's
//! progress and its latest faults. It exits 0 when the run ends.
//!
//! SE(2) and SE(3) runs alike: the run's scenario.toml names the group, dispatched on
//! once ([`view`] and what it calls are generic over [`TopGroup`]). The table's twist
//! columns are `vx, vy, omega` on SE(2) and the speeds `|v|, |w|` on SE(3); `--json`
//! prints the group's twist fields.
//!
//! - [`watch`]: the attached run; [`track`]: what is kept of one agent;
//!   [`group`]: what a group's twist shows;
//!   [`faults`]: the supervisor's live record.
//! - [`snapshot`]: what is known at one moment (the `--json` output).
//! - [`screen`]: the screen drawn from a snapshot; [`terminal`]: the interactive loop;
//!   [`keys`]: its keys, and a terminal that hangs up.

mod faults;
mod group;
mod keys;
mod screen;
mod snapshot;
mod terminal;
mod track;
mod watch;

use crate::attach::{LiveRun, newest_live_run};
use crate::exit::{BadInput, Exit};
use crate::launch::interrupt;
use clap::Args;
use formation_runtime::scenario;
use group::TopGroup;
use snapshot::{Snapshot, SortBy};
use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::time::{Duration, Instant};
use watch::Watch;

/// How often the queues are read.
const POLL: Duration = Duration::from_millis(20);
/// How often the screen (or a `--json` line) is refreshed.
const REFRESH: Duration = Duration::from_millis(100);

#[derive(Debug, Args)]
pub struct TopArgs {
    /// The launch's output folder (default: this user's newest live launch).
    pub run_dir: Option<PathBuf>,
    /// Print one snapshot and exit: once every agent has been seen and every vehicle
    /// judged (an error), or after --timeout (exit 3 then, naming the agents missing).
    #[arg(long)]
    pub once: bool,
    /// Print snapshots as JSON: one with --once, else one line per refresh (10 Hz)
    /// until the run ends.
    #[arg(long)]
    pub json: bool,
    /// With --once: how long to wait for a state of every agent, in seconds (at most a
    /// day).
    #[arg(long, value_name = "S", default_value_t = 5.0, value_parser = crate::commands::bounds::wait_seconds)]
    pub timeout: f64,
    /// The rows' order (on the screen, the keys e, a and t change it).
    #[arg(long, value_enum, default_value_t = SortBy::Tree)]
    pub sort: SortBy,
}

pub fn run(args: &TopArgs) -> anyhow::Result<Exit> {
    let interactive = !args.once && !args.json;
    if interactive && !std::io::stdout().is_terminal() {
        return Err(BadInput(
            "formation top draws on a terminal: use --once or --json to print snapshots".into(),
        )
        .into());
    }
    let dir = match &args.run_dir {
        Some(dir) => dir.clone(),
        None => newest_live_run().ok_or_else(|| {
            BadInput(format!(
                "no live run of this user (uid {}) to watch: start one with `formation launch`, \
                 or name a launch's folder",
                rustix::process::geteuid().as_raw()
            ))
        })?,
    };
    let run = LiveRun::read(&dir)?;
    let any = scenario::load_any(&run.dir.join("scenario.toml"))?;
    formation_runtime::on_group!(any, s => view(Watch::attach(run, s)?, args))
}

/// Watches the attached run as `args` say, on its group.
fn view<G: TopGroup>(mut watch: Watch<G>, args: &TopArgs) -> anyhow::Result<Exit> {
    // A signal ends the view cleanly (its ports let go): exit 3, naming it.
    interrupt::install();
    let exit = if args.once {
        once(&mut watch, args)
    } else if args.json {
        stream(&mut watch)
    } else {
        match terminal::run(&mut watch, args.sort)? {
            terminal::Ended::Run => {
                println!("formation top: run {} ended", watch.run.ns.id());
                Ok(Exit::Passed)
            }
            terminal::Ended::Quit => Ok(Exit::Passed),
            // Nothing can be said on a terminal that hung up (SIGHUP, or its end of
            // file): exit 3 at once, quietly.
            terminal::Ended::Gone => return Ok(Exit::RuntimeFailure),
        }
    };
    interrupted()?;
    exit
}

/// One snapshot: once every agent has been seen, the run ended, or the timeout.
fn once<G: TopGroup>(watch: &mut Watch<G>, args: &TopArgs) -> anyhow::Result<Exit> {
    let limit = Duration::from_secs_f64(args.timeout);
    let began = Instant::now();
    while watch.poll()? && !watch.complete() && began.elapsed() < limit {
        interrupted()?;
        std::thread::sleep(POLL);
    }
    watch.refresh();
    let snap = watch.snapshot();
    let mut out = std::io::stdout().lock();
    if args.json {
        writeln!(out, "{}", serde_json::to_string_pretty(&snap)?)?;
    } else {
        write!(out, "{}", screen::text(&snap, args.sort))?;
    }
    out.flush()?;
    if snap.complete {
        return Ok(Exit::Passed);
    }
    let unseen: Vec<&str> = snap
        .agents
        .iter()
        .filter(|a| {
            a.states == 0 || (a.role == formation_agents::Role::Vehicle && a.error.is_none())
        })
        .map(|a| a.id.as_str())
        .collect();
    let why = if snap.ended {
        "the run ended first".to_string()
    } else {
        format!("within {} s", args.timeout)
    };
    eprintln!(
        "formation top: no state (or no error) of {} ({why})",
        unseen.join(", ")
    );
    Ok(Exit::RuntimeFailure)
}

/// A JSON line per refresh until the run ends (the last one says `"ended": true`).
fn stream<G: TopGroup>(watch: &mut Watch<G>) -> anyhow::Result<Exit> {
    let mut out = std::io::stdout().lock();
    let mut last: Option<Instant> = None;
    loop {
        let live = watch.poll()?;
        if !live || last.is_none_or(|t| t.elapsed() >= REFRESH) {
            watch.refresh();
            let snap: Snapshot = watch.snapshot();
            writeln!(out, "{}", serde_json::to_string(&snap)?)?;
            out.flush()?;
            last = Some(Instant::now());
            if snap.ended {
                return Ok(Exit::Passed);
            }
        }
        interrupted()?;
        std::thread::sleep(POLL);
    }
}

/// A signal received ends the view with exit 3.
fn interrupted() -> anyhow::Result<()> {
    match interrupt::received() {
        Some(s) => anyhow::bail!("interrupted by {}", interrupt::name(s)),
        None => Ok(()),
    }
}
