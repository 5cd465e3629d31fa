//! The supervisor: start every agent, wait for all to be ready, broadcast the start,
//! then follow the run. It learns of every death from waitpid at once, removes the
//! dead node's iceoryx2 resources, and restarts, reparents or aborts as the
//! scenario's `[supervision]` says; it also injects the planned faults.

use super::children::{Children, Ended};
use super::events::{Event, forward_lines};
use super::injector::Injector;
use super::progress::Progress;
use super::records::{AgentRecord, FaultRecord, SupervisionRecord};
use super::spawn::{AgentSpec, RunSpec, spawn};
use super::{agents_file, interrupt};
use anyhow::{Context, anyhow};
use formation_agents::launcher_link::reparent_line;
use formation_runtime::lie::Se2;
use formation_runtime::scenario::{Fault, OnCrash, Parent, Scenario};
use formation_runtime::transport::{RunNamespace, monotonic_ns};
use std::io::Write;
use std::path::PathBuf;
use std::process::ChildStdin;
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::time::{Duration, Instant};

/// How long all agents may take to connect.
const STARTUP_TIMEOUT: Duration = Duration::from_secs(120);
/// Realtime: how far ahead of "all ready" the common start instant is set.
const START_MARGIN: Duration = Duration::from_millis(50);
/// The supervisor wakes at least this often (timers, interrupts).
const TICK: Duration = Duration::from_millis(5);

/// What a supervised run produced.
#[derive(Debug)]
pub struct Outcome {
    /// From the first spawn to every agent ready.
    pub startup: Duration,
    /// From the start broadcast to the last agent's exit.
    pub run: Duration,
}

/// One agent as the supervisor follows it.
pub(super) struct Agent {
    pub spec: AgentSpec,
    pub pid: u32,
    stdin: Option<ChildStdin>,
    log: PathBuf,
    pub finished: bool,
    pub lost: bool,
    pub record: AgentRecord,
    down_since: Option<Instant>,
    respawn_at: Option<Instant>,
}

pub(super) struct Supervisor<'a> {
    run: &'a RunSpec,
    scenario: &'a Scenario,
    ns: &'a RunNamespace,
    exe: PathBuf,
    children: Children,
    tx: Sender<Event>,
    rx: Receiver<Event>,
    pub agents: Vec<Agent>,
    pub faults: Vec<FaultRecord>,
    /// The tree as it now is: each vehicle's parent and desired configuration.
    tree: Vec<(Parent, Se2)>,
    start_ns: Option<u64>,
    /// Deterministic fault injection holds the reference at this step.
    pub gate: Option<u64>,
    gated: bool,
    /// Index of the monitor among `agents` (the last one).
    monitor: usize,
    pub monitor_steps: u64,
    /// The monitor has recorded every step.
    record_complete: bool,
}

/// Runs the agents of `specs` (reference first, monitor last) to completion; also
/// returns what the supervisor did, whether the run succeeded or not.
pub fn supervise(
    run: &RunSpec,
    scenario: &Scenario,
    ns: &RunNamespace,
    specs: &[AgentSpec],
    faults: Vec<Fault>,
    progress: &mut Progress,
) -> (anyhow::Result<Outcome>, SupervisionRecord) {
    let (tx, rx) = mpsc::channel();
    let gated = run.mode == crate::commands::agent::ModeArg::Deterministic && !faults.is_empty();
    let exe = match std::env::current_exe().context("cannot find the formation executable") {
        Ok(exe) => exe,
        Err(e) => return (Err(e), SupervisionRecord::empty(scenario)),
    };
    let mut sup = Supervisor {
        run,
        scenario,
        ns,
        exe,
        children: Children::default(),
        tx,
        rx,
        agents: Vec::with_capacity(specs.len()),
        faults: Vec::new(),
        tree: scenario
            .vehicles
            .iter()
            .map(|v| (v.parent, v.desired))
            .collect(),
        start_ns: None,
        gate: gated.then_some(0),
        gated,
        monitor: specs.len() - 1,
        monitor_steps: 0,
        record_complete: false,
    };
    let result = sup.run_all(specs, faults, progress);
    progress.finish();
    if result.is_err() {
        sup.stop_all();
    }
    sup.children.finish();
    let record = sup.record(result.as_ref().err().map(|e| format!("{e:#}")));
    (result, record)
}

impl Supervisor<'_> {
    fn run_all(
        &mut self,
        specs: &[AgentSpec],
        faults: Vec<Fault>,
        progress: &mut Progress,
    ) -> anyhow::Result<Outcome> {
        let launched = Instant::now();
        progress.phase(&format!("starting {} processes", specs.len()));
        for spec in specs {
            self.spawn_agent(spec.clone(), false)?;
        }
        self.children.spawn_reaper(self.tx.clone());
        self.write_agents_file()?;
        progress.phase(&self.describe_processes());
        let spawned = launched.elapsed();
        let mut ready = 0;
        while ready < self.agents.len() {
            match self.next_event(Some(launched + STARTUP_TIMEOUT))? {
                Some(Event::Line { line, .. }) if line == "ready" => ready += 1,
                Some(Event::Ended { index, ended }) => {
                    return Err(self.failure(index, format!("{ended} during start-up")));
                }
                Some(Event::Line { .. }) => {}
                None => anyhow::bail!("the agents did not all start within {STARTUP_TIMEOUT:?}"),
            }
        }
        let startup = launched.elapsed();
        progress.phase(&format!(
            "all {} processes spawned in {:.2} s, connected in {:.2} s",
            self.agents.len(),
            spawned.as_secs_f64(),
            startup.as_secs_f64()
        ));
        // Realtime processes need a moment to receive the start before it comes;
        // the deterministic dataflow starts at once.
        let margin = if self.run.mode == crate::commands::agent::ModeArg::Realtime {
            START_MARGIN
        } else {
            Duration::ZERO
        };
        let start_ns = monotonic_ns() + margin.as_nanos() as u64;
        self.start_ns = Some(start_ns);
        for index in 0..self.agents.len() {
            self.send(index, &format!("start {start_ns}"));
        }
        let mut injector = Injector::new(self.scenario, self.run, faults, start_ns);
        progress.phase("running");
        let started = Instant::now();
        loop {
            injector.advance(self)?;
            self.respawn_due()?;
            if self.agents.iter().all(|a| a.finished || a.lost) {
                break;
            }
            let wake = injector
                .next_deadline()
                .map_or(Instant::now() + TICK, |d| d.min(Instant::now() + TICK));
            match self.next_event(Some(wake))? {
                None => {}
                Some(Event::Line { index, line }) => self.on_line(index, &line, progress),
                Some(Event::Ended { index, ended }) => self.on_ended(index, ended)?,
            }
        }
        Ok(Outcome {
            startup,
            run: started.elapsed(),
        })
    }

    pub(super) fn record(&self, aborted: Option<String>) -> SupervisionRecord {
        SupervisionRecord {
            on_crash: self.scenario.supervision.on_crash.name(),
            max_restarts: self.scenario.supervision.max_restarts,
            faults: self.faults.clone(),
            agents: self
                .agents
                .iter()
                .map(|a| AgentRecord {
                    lost: a.lost,
                    ..a.record.clone()
                })
                .collect(),
            aborted,
        }
    }

    fn spawn_agent(&mut self, spec: AgentSpec, resume: bool) -> anyhow::Result<usize> {
        let gated = self.gated && spec.role == "reference";
        let spawned = spawn(&self.exe, self.run, &spec, resume, gated)?;
        let index = match self.agents.iter().position(|a| a.spec.id == spec.id) {
            Some(i) => i,
            None => {
                self.agents.push(Agent {
                    record: AgentRecord {
                        id: spec.id.clone(),
                        ..AgentRecord::default()
                    },
                    spec,
                    pid: 0,
                    stdin: None,
                    log: spawned.log.clone(),
                    finished: false,
                    lost: false,
                    down_since: None,
                    respawn_at: None,
                });
                self.agents.len() - 1
            }
        };
        self.children.add(spawned.pid, index);
        forward_lines(index, spawned.stdout, self.tx.clone())?;
        let agent = &mut self.agents[index];
        agent.pid = spawned.pid;
        agent.stdin = Some(spawned.stdin);
        agent.log = spawned.log;
        Ok(index)
    }

    /// `processes: reference (pid 10), v1 (pid 11), ..., monitor (pid 15) -> agents.json`.
    fn describe_processes(&self) -> String {
        const SHOWN: usize = 8;
        let mut parts: Vec<String> = self
            .agents
            .iter()
            .take(SHOWN)
            .map(|a| format!("{} (pid {})", a.spec.id, a.pid))
            .collect();
        if self.agents.len() > SHOWN {
            parts.push(format!("... {} more", self.agents.len() - SHOWN));
        }
        format!(
            "processes: {} -> {}",
            parts.join(", "),
            self.run.out.join("agents.json").display()
        )
    }

    fn write_agents_file(&self) -> anyhow::Result<()> {
        let table: Vec<(AgentSpec, u32)> = self
            .agents
            .iter()
            .filter(|a| !a.lost)
            .map(|a| (a.spec.clone(), a.pid))
            .collect();
        agents_file::write(&self.run.out.join("agents.json"), &table)
    }

    /// Writes one line to an agent (a dead one simply misses it).
    fn send(&mut self, index: usize, line: &str) {
        if let Some(stdin) = self.agents[index].stdin.as_mut() {
            let _ = writeln!(stdin, "{line}");
        }
    }

    fn on_line(&mut self, index: usize, line: &str, progress: &mut Progress) {
        if line == "ready" {
            // A restarted agent: give it the run's start instant and what changed since.
            if let Some(start) = self.start_ns {
                self.send(index, &format!("start {start}"));
                self.resend_tree(index);
                if let (true, Some(gate)) = (index == 0, self.gate) {
                    self.send(0, &format!("allow {gate}"));
                }
                if self.record_complete && index != self.monitor {
                    self.send(index, "finish");
                }
            }
        } else if let Some(rest) = line.strip_prefix("progress ") {
            let mut it = rest.split(' ').filter_map(|n| n.parse::<u64>().ok());
            if let (Some(done), Some(total)) = (it.next(), it.next()) {
                self.monitor_steps = done;
                progress.steps(done, total);
                if done == total {
                    self.release_agents();
                }
            }
        } else if line == "done" && index == self.monitor {
            // The outputs are written (also when some states never came).
            self.release_agents();
        } else if line.starts_with("resumed") {
            let now = Instant::now();
            let agent = &mut self.agents[index];
            if let Some(since) = agent.down_since.take() {
                agent.record.downtime_s += (now - since).as_secs_f64();
            }
            let id = agent.spec.id.clone();
            if let Some(f) = self.faults.iter_mut().rev().find(|f| {
                f.agent == id && f.recovered_after_ms.is_none() && f.outcome == "restarted"
            }) {
                if let Some(t) = f.signalled {
                    f.recovered_after_ms = Some((now - t).as_secs_f64() * 1e3);
                }
            }
        }
    }

    /// The record is complete: the agents that linger after their last state may
    /// tear down now (not before, so that their teardown does not compete for the CPU
    /// with the agents still computing).
    fn release_agents(&mut self) {
        if !self.record_complete {
            self.record_complete = true;
            for i in 0..self.monitor {
                self.send(i, "finish");
            }
        }
    }

    /// After a restart of a vehicle or the monitor, repeats the reparenting orders.
    fn resend_tree(&mut self, index: usize) {
        let id = self.agents[index].spec.id.clone();
        let lines: Vec<String> = self
            .scenario
            .vehicles
            .iter()
            .enumerate()
            .filter(|(k, v)| self.tree[*k] != (v.parent, v.desired))
            .filter(|(_, v)| index == self.monitor || v.id == id)
            .map(|(k, v)| {
                reparent_line(
                    &v.id,
                    self.scenario.parent_id(self.tree[k].0),
                    &self.tree[k].1,
                )
            })
            .collect();
        for line in lines {
            self.send(index, &line);
        }
        if index == self.monitor {
            let lost: Vec<String> = self
                .agents
                .iter()
                .filter(|a| a.lost)
                .map(|a| format!("lost {}", a.spec.id))
                .collect();
            for line in lost {
                self.send(index, &line);
            }
        }
    }

    fn on_ended(&mut self, index: usize, ended: Ended) -> anyhow::Result<()> {
        let now = Instant::now();
        let agent = &mut self.agents[index];
        agent.stdin = None;
        if ended == Ended::Exited(0) {
            agent.finished = true;
            return Ok(());
        }
        let id = agent.spec.id.clone();
        let pid = agent.pid;
        // Free what the dead node holds, so that publishers blocked on its queue go on.
        self.ns
            .remove_dead_nodes()
            .context("cleaning the dead agent's resources")?;
        let record = match self
            .faults
            .iter_mut()
            .rev()
            .find(|f| f.agent == id && f.pid == pid && f.kind == "kill")
        {
            Some(f) => {
                f.detected_after_ms = f.signalled.map(|t| (now - t).as_secs_f64() * 1e3);
                f
            }
            None => {
                self.faults.push(FaultRecord {
                    kind: "crash",
                    agent: id.clone(),
                    at: None,
                    step: None,
                    pid,
                    injected: false,
                    detected_after_ms: None,
                    recovered_after_ms: None,
                    outcome: String::new(),
                    signalled: Some(now),
                });
                self.faults.last_mut().expect("just pushed")
            }
        };
        let policy = self.scenario.supervision;
        let agent = &mut self.agents[index];
        let is_vehicle = agent.spec.role == "vehicle";
        if policy.on_crash == OnCrash::Abort {
            record.outcome = "aborted".into();
            return Err(self.failure(index, format!("{ended}; supervision.on_crash = \"abort\"")));
        }
        if policy.on_crash == OnCrash::Reparent && is_vehicle {
            record.outcome = "reparented".into();
            agent.lost = true;
            agent.record.lost = true;
            self.reparent_children_of(&id);
            self.write_agents_file()?;
            return Ok(());
        }
        if agent.record.restarts >= policy.max_restarts {
            record.outcome = "aborted".into();
            let why = format!(
                "{ended} after {} restarts (supervision.max_restarts = {})",
                agent.record.restarts, policy.max_restarts
            );
            return Err(self.failure(index, why));
        }
        record.outcome = "restarted".into();
        agent.record.restarts += 1;
        agent.down_since = Some(record.signalled.unwrap_or(now));
        agent.respawn_at = Some(now + Duration::from_millis(policy.restart_backoff_ms));
        Ok(())
    }

    /// Reparent policy: the dead vehicle's children follow its parent with the
    /// composed desired configuration, and the monitor judges the survivors.
    fn reparent_children_of(&mut self, dead: &str) {
        let Some(j) = self.scenario.vehicles.iter().position(|v| v.id == dead) else {
            return;
        };
        let (grandparent, parent_desired) = self.tree[j];
        let orphans: Vec<usize> = (0..self.tree.len())
            .filter(|&k| self.tree[k].0 == Parent::Vehicle(j))
            .collect();
        let monitor = self.monitor;
        for k in orphans {
            let desired = formation_agents::vehicle::composed(&parent_desired, &self.tree[k].1);
            self.tree[k] = (grandparent, desired);
            let parent_id = self.scenario.parent_id(grandparent).to_string();
            self.agents[k + 1].spec.parent = Some(parent_id.clone());
            let line = reparent_line(&self.scenario.vehicles[k].id, &parent_id, &desired);
            self.send(k + 1, &line);
            self.send(monitor, &line);
        }
        self.send(monitor, &format!("lost {dead}"));
    }

    fn respawn_due(&mut self) -> anyhow::Result<()> {
        let now = Instant::now();
        let due: Vec<usize> = (0..self.agents.len())
            .filter(|&i| self.agents[i].respawn_at.is_some_and(|t| t <= now))
            .collect();
        for index in due {
            self.agents[index].respawn_at = None;
            let spec = self.agents[index].spec.clone();
            self.spawn_agent(spec, true)?;
            self.write_agents_file()?;
        }
        Ok(())
    }

    /// Sends `signal` to agent `index`'s live process; its pid if it was alive.
    pub(super) fn signal(&self, index: usize, signal: i32) -> Option<u32> {
        let a = &self.agents[index];
        (!a.finished && !a.lost && a.respawn_at.is_none() && self.children.signal(a.pid, signal))
            .then_some(a.pid)
    }

    pub(super) fn index_of(&self, id: &str) -> Option<usize> {
        self.agents.iter().position(|a| a.spec.id == id)
    }

    pub(super) fn allow(&mut self, step: u64) {
        if self.gate.is_some() {
            self.gate = Some(step);
            self.send(0, &format!("allow {step}"));
        }
    }

    /// The next event, or `None` at `until`; fails on an interrupt of the launcher.
    fn next_event(&self, until: Option<Instant>) -> anyhow::Result<Option<Event>> {
        loop {
            if let Some(signal) = interrupt::received() {
                anyhow::bail!("interrupted by signal {signal}; stopping every agent");
            }
            let now = Instant::now();
            let wait = until.map_or(TICK, |u| {
                u.saturating_duration_since(now)
                    .min(Duration::from_millis(100))
            });
            match self.rx.recv_timeout(wait) {
                Ok(event) => return Ok(Some(event)),
                Err(RecvTimeoutError::Timeout) => {
                    if until.is_some_and(|u| Instant::now() >= u) {
                        return Ok(None);
                    }
                }
                Err(RecvTimeoutError::Disconnected) => anyhow::bail!("lost track of the agents"),
            }
        }
    }

    fn failure(&self, index: usize, why: String) -> anyhow::Error {
        let a = &self.agents[index];
        anyhow!("{} {} {why}{}", a.spec.role, a.spec.id, log_tail(&a.log))
    }

    /// SIGKILLs every child still alive and waits (bounded) until the reaper saw them go.
    fn stop_all(&self) {
        // Stopped agents must run again to die promptly.
        self.children.signal_all(libc::SIGCONT);
        self.children.signal_all(libc::SIGKILL);
        let began = Instant::now();
        // Bounded, but long enough for a thousand processes to be reaped.
        let limit = Duration::from_secs(5) + Duration::from_millis(20) * self.agents.len() as u32;
        while self.children.alive() > 0 && began.elapsed() < limit {
            std::thread::sleep(Duration::from_millis(5));
        }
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
