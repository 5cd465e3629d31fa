//! `formation observe RUN_DIR` (hidden): a reader outside a live launch, attached
//! through its `run.json` to the agents' observer services like any iceoryx2 client
//! (`examples/attach.py` in Rust). It prints the states it reads as trajectory.csv
//! rows, or with `--idle` attaches and never reads (the slow reader of
//! tests/observers.rs, which must not hold the run back). With `--until-step N` it
//! ends once every agent it follows has published step N (a test's or a script's
//! wait for a run to get there).

use crate::attach::{LiveRun, ObserverPorts};
use crate::exit::{BadInput, Exit};
use anyhow::Context;
use clap::Args;
use formation_runtime::record::HEADER;
use formation_runtime::transport::{StateMsg, iceoryx2};
use std::io::Write;
use std::path::PathBuf;
use std::time::{Duration, Instant};

#[derive(Debug, Args)]
pub struct ObserveArgs {
    /// The launch's output folder (with run.json).
    pub run_dir: PathBuf,
    /// Attach to every observer service but never read.
    #[arg(long)]
    pub idle: bool,
    /// Stop after this many seconds (default: when the run ends; at most a day).
    #[arg(long, value_name = "S", value_parser = super::bounds::wait_seconds)]
    pub seconds: Option<f64>,
    /// Only this agent (repeatable).
    #[arg(long, value_name = "ID")]
    pub agent: Vec<String>,
    /// Stop once every agent followed has published this step or a later one (what a
    /// script waits for instead of sleeping).
    #[arg(long, value_name = "STEP", conflicts_with = "idle")]
    pub until_step: Option<u64>,
}

/// How often the observer looks at its queues and for services not yet there.
const POLL: Duration = Duration::from_millis(1);

pub fn run(args: &ObserveArgs) -> anyhow::Result<Exit> {
    let run = LiveRun::read(&args.run_dir)?;
    let att = &run.attachment;
    let wanted = att
        .agents
        .iter()
        .filter(|a| a.services.observer.is_some())
        .map(|a| a.id.as_str())
        .filter(|id| args.agent.is_empty() || args.agent.iter().any(|w| w == id));
    let mut ports = ObserverPorts::<StateMsg>::new(wanted, att.observers);
    if ports.is_empty() {
        return Err(BadInput(format!(
            "{}: no observer service to attach to (launch --observers 0, or no such agent)",
            run.file().display()
        ))
        .into());
    }
    run.ensure_live()?;
    // The run's files are removed at its end, possibly before this reader lets go of
    // them; iceoryx2 would warn about each one it finds gone.
    iceoryx2::prelude::set_log_level(iceoryx2::prelude::LogLevel::Error);
    let node = run
        .ns
        .attach_node("observe")
        .context("attaching to the run")?;
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    if !args.idle {
        writeln!(out, "{HEADER}")?;
    }
    let began = Instant::now();
    let limit = args.seconds.map(Duration::from_secs_f64);
    let mut newest: Vec<Option<u64>> = vec![None; ports.len()];
    let reached = |newest: &[Option<u64>]| {
        args.until_step
            .is_some_and(|n| newest.iter().all(|s| s.is_some_and(|s| s >= n)))
    };
    while run.ns.root().is_dir() && limit.is_none_or(|l| began.elapsed() < l) {
        for i in ports.attach(&node)? {
            eprintln!("observe: attached to {}", ports.id(i));
        }
        if !args.idle {
            for (i, newest) in newest.iter_mut().enumerate() {
                let id = ports.id(i).to_string();
                ports.drain(i, |m| {
                    *newest = (*newest).max(Some(m.step));
                    let _ = writeln!(out, "{}", row(&id, m));
                });
            }
        }
        out.flush()?;
        if reached(&newest) {
            break;
        }
        std::thread::sleep(POLL);
    }
    if args.idle {
        // What the queues hold now: their last samples, if they filled up.
        for i in 0..ports.len() {
            let (mut states, mut last) = (0, None);
            let samples = ports.drain(i, |m| {
                states += 1;
                last = Some(m.step);
            });
            let last = last.map_or("-".to_string(), |s| s.to_string());
            eprintln!(
                "observe: {} queued {samples} samples, {states} states, last step {last}",
                ports.id(i)
            );
        }
    }
    ports.close();
    Ok(Exit::Passed)
}

/// State `m` of agent `id` as a trajectory.csv row.
fn row(id: &str, m: &StateMsg) -> String {
    let (p, w) = (m.pose(), m.twist());
    format!(
        "{},{},{id},{},{},{},{},{},{}",
        m.step,
        m.t,
        p.x,
        p.y,
        p.theta(),
        w.vx,
        w.vy,
        w.omega
    )
}
