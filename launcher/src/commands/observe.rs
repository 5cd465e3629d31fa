//! `formation observe RUN_DIR` (hidden): a reader outside a live launch, attached
//! through its `run.json` to the agents' observer services like any iceoryx2 client
//! (`examples/attach.py` in Rust). It prints the states it reads as trajectory.csv
//! rows, or with `--idle` attaches and never reads (the slow reader of
//! tests/observers.rs, which must not hold the run back).

use crate::exit::{BadInput, Exit};
use anyhow::Context;
use clap::Args;
use formation_runtime::record::HEADER;
use formation_runtime::transport::{
    Attachment, ObserverSubscriber, RunNamespace, StateMsg, TransportError, iceoryx2,
};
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
    /// Stop after this many seconds (default: when the run ends).
    #[arg(long, value_name = "S")]
    pub seconds: Option<f64>,
    /// Only this agent (repeatable).
    #[arg(long, value_name = "ID")]
    pub agent: Vec<String>,
}

/// The part of run.json a reader needs.
#[derive(Debug, serde::Deserialize)]
struct RunFile {
    run_id: String,
    iceoryx2: Attachment,
}

/// How often the observer looks at its queues and for services not yet there.
const POLL: Duration = Duration::from_millis(1);

pub fn run(args: &ObserveArgs) -> anyhow::Result<Exit> {
    let path = args.run_dir.join("run.json");
    let text = std::fs::read_to_string(&path)
        .map_err(|e| BadInput(format!("{}: {e} (not a launch's folder?)", path.display())))?;
    let run: RunFile =
        serde_json::from_str(&text).map_err(|e| BadInput(format!("{}: {e}", path.display())))?;
    let ns =
        RunNamespace::new(&run.run_id).map_err(|e| BadInput(format!("{}: {e}", path.display())))?;
    let att = &run.iceoryx2;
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
    let wanted: Vec<&str> = att
        .agents
        .iter()
        .filter(|a| a.services.observer.is_some())
        .map(|a| a.id.as_str())
        .filter(|id| args.agent.is_empty() || args.agent.iter().any(|w| w == id))
        .collect();
    if wanted.is_empty() {
        return Err(BadInput(format!(
            "{}: no observer service to attach to (launch --observers 0, or no such agent)",
            path.display()
        ))
        .into());
    }
    if !ns.root().is_dir() {
        return Err(BadInput(format!(
            "{}: run {} is not live (it has ended, or not begun)",
            path.display(),
            run.run_id
        ))
        .into());
    }
    // The run's files are removed at its end, possibly before this reader lets go of
    // them; iceoryx2 would warn about each one it finds gone.
    iceoryx2::prelude::set_log_level(iceoryx2::prelude::LogLevel::Error);
    let node = ns.attach_node("observe").context("attaching to the run")?;
    let mut ports: Vec<Option<ObserverSubscriber>> = wanted.iter().map(|_| None).collect();
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    if !args.idle {
        writeln!(out, "{HEADER}")?;
    }
    let began = Instant::now();
    let limit = args.seconds.map(Duration::from_secs_f64);
    while ns.root().is_dir() && limit.is_none_or(|l| began.elapsed() < l) {
        for (id, port) in wanted.iter().zip(&mut ports) {
            if port.is_none() {
                let opened = match ObserverSubscriber::open(&node, id) {
                    Ok(opened) => opened,
                    // An agent creates its observer service when it starts.
                    Err(TransportError::OpenService { .. }) => continue,
                    Err(e) => {
                        return Err(anyhow::Error::new(e).context(format!(
                            "attaching to {id} (every one of the run's {} observer slots taken?)",
                            att.observers
                        )));
                    }
                };
                eprintln!("observe: attached to {id}");
                *port = Some(opened);
            }
            if let (Some(port), false) = (port.as_ref(), args.idle) {
                port.drain(|m| {
                    let _ = writeln!(out, "{}", row(id, m));
                })?;
            }
        }
        out.flush()?;
        std::thread::sleep(POLL);
    }
    if args.idle {
        // What the queues hold now: their last samples, if they filled up.
        for (id, port) in wanted.iter().zip(&ports) {
            let Some(port) = port else { continue };
            let (mut states, mut last) = (0, None);
            let samples = port.drain(|m| {
                states += 1;
                last = Some(m.step);
            })?;
            let last = last.map_or("-".to_string(), |s| s.to_string());
            eprintln!("observe: {id} queued {samples} samples, {states} states, last step {last}");
        }
    }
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
