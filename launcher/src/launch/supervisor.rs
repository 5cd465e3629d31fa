//! The supervisor loop: start every agent, wait for all to be ready, broadcast the
//! start, then wait for them to finish; on any failure stop everyone.

use super::children::{Children, Ended};
use super::events::{forward_lines, Event};
use super::progress::Progress;
use super::spawn::{spawn, AgentSpec, RunSpec};
use super::{agents_file, interrupt};
use anyhow::{anyhow, Context};
use formation_runtime::transport::monotonic_ns;
use std::io::Write;
use std::process::ChildStdin;
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::{Duration, Instant};

/// How long all agents may take to connect.
const STARTUP_TIMEOUT: Duration = Duration::from_secs(120);
/// Realtime: how far ahead of "all ready" the common start instant is set.
const START_MARGIN: Duration = Duration::from_millis(50);

/// What a supervised run produced.
#[derive(Debug)]
pub struct Outcome {
    /// From the first spawn to every agent ready.
    pub startup: Duration,
    /// From the start broadcast to the last agent's exit.
    pub run: Duration,
}

pub fn supervise(run: &RunSpec, agents: &[AgentSpec], progress: &mut Progress) -> anyhow::Result<Outcome> {
    let exe = std::env::current_exe().context("cannot find the formation executable")?;
    let children = Children::default();
    let (tx, rx) = mpsc::channel();
    let launched = Instant::now();
    let mut stdins: Vec<ChildStdin> = Vec::with_capacity(agents.len());
    let mut table = Vec::with_capacity(agents.len());
    progress.phase(&format!("starting {} processes", agents.len()));
    let mut logs = Vec::with_capacity(agents.len());
    let result = (|| -> anyhow::Result<Outcome> {
        for (index, agent) in agents.iter().enumerate() {
            let spawned = spawn(&exe, run, agent)?;
            children.add(spawned.pid, index);
            if index == 0 {
                children.spawn_reaper(tx.clone());
            }
            forward_lines(index, spawned.stdout, tx.clone())?;
            stdins.push(spawned.stdin);
            logs.push(spawned.log);
            table.push((agent.clone(), spawned.pid));
        }
        agents_file::write(&run.out.join("agents.json"), &table)?;
        let mut ready = 0;
        let mut done = vec![false; agents.len()];
        let mut ended = 0;
        let fail = |index: usize, why: String| -> anyhow::Error {
            let tail = log_tail(&logs[index]);
            anyhow!("{} {} {why}{tail}", agents[index].role, agents[index].id)
        };
        while ready < agents.len() {
            match next_event(&rx, launched, STARTUP_TIMEOUT)? {
                Event::Line { line, .. } if line == "ready" => ready += 1,
                Event::Line { .. } => {}
                Event::Ended { index, ended } => return Err(fail(index, format!("{ended} during start-up"))),
            }
        }
        let startup = launched.elapsed();
        let start_ns = monotonic_ns() + START_MARGIN.as_nanos() as u64;
        for (index, stdin) in stdins.iter_mut().enumerate() {
            writeln!(stdin, "start {start_ns}").map_err(|e| fail(index, format!("did not take the start: {e}")))?;
        }
        progress.phase("running");
        let started = Instant::now();
        while ended < agents.len() {
            match next_event(&rx, started, Duration::MAX)? {
                Event::Line { line, .. } => {
                    if let Some(rest) = line.strip_prefix("progress ") {
                        let mut it = rest.split(' ').filter_map(|n| n.parse::<u64>().ok());
                        if let (Some(a), Some(b)) = (it.next(), it.next()) {
                            progress.steps(a, b);
                        }
                    }
                }
                Event::Ended { index, ended: how } => {
                    ended += 1;
                    done[index] = true;
                    if how != Ended::Exited(0) {
                        return Err(fail(index, how.to_string()));
                    }
                }
            }
        }
        Ok(Outcome { startup, run: started.elapsed() })
    })();
    progress.finish();
    if result.is_err() {
        stop_all(&children);
    }
    result
}

/// The next event, failing on a timeout or an interrupt of the launcher.
fn next_event(rx: &mpsc::Receiver<Event>, since: Instant, limit: Duration) -> anyhow::Result<Event> {
    loop {
        if let Some(signal) = interrupt::received() {
            anyhow::bail!("interrupted by signal {signal}; stopping every agent");
        }
        if since.elapsed() > limit {
            anyhow::bail!("agents did not start within {limit:?}");
        }
        match rx.recv_timeout(Duration::from_millis(100)) {
            Ok(event) => return Ok(event),
            Err(RecvTimeoutError::Timeout) => continue,
            Err(RecvTimeoutError::Disconnected) => anyhow::bail!("lost track of the agents"),
        }
    }
}

/// SIGKILLs every child still alive and waits (bounded) until the reaper saw them go.
fn stop_all(children: &Children) {
    children.signal_all(libc::SIGKILL);
    let began = Instant::now();
    while children.alive() > 0 && began.elapsed() < Duration::from_secs(5) {
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// The last lines of an agent's log, to show why it failed.
fn log_tail(path: &std::path::Path) -> String {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let lines: Vec<&str> = text.lines().rev().take(5).collect();
    if lines.is_empty() {
        return String::new();
    }
    let shown: Vec<&str> = lines.into_iter().rev().collect();
    format!("\n  {} says:\n    {}", path.display(), shown.join("\n    "))
}
