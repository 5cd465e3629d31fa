//! The supervisor: start every agent, wait for all to be ready, broadcast the start,
//! then follow the run. It learns of every death from waitpid at once, removes the
//! dead node's iceoryx2 resources, and restarts, reparents or aborts as the
//! scenario's `[supervision]` says ([`decide`]), in start-up as while running; it
//! also injects the planned faults through the narrow [`Plant`] interface.

use super::children::{Children, Ended};
use super::coordinator::Coordinator;
use super::events::{Event, forward_lines};
use super::injector::{Injector, Plant};
use super::live_record::LiveRecord;
use super::policy::{Decision, History, decide};
use super::progress::Progress;
use super::records::{
    AgentRecord, FaultKind, FaultRecord, Outcome as FaultOutcome, Phase, Skip, SupervisionRecord,
};
use super::spawn::{AgentExe, AgentSpec, RunSpec, spawn};
use super::{agents_file, interrupt};
use crate::robots::RobotStops;
use anyhow::{Context, anyhow};
use formation_agents::Role;
use formation_agents::launcher_link::{AgentLine, Order};
use formation_agents::protocol::awaits_start;
use formation_runtime::RunGroup;
use formation_runtime::record::bounded_read::{bounds, read_tail};
use formation_runtime::scenario::{MONITOR, Parent, Scenario};
use formation_runtime::transport::{
    JournalReader, RunNamespace, StateSample, journal_path, monotonic_ns,
};
use rustix::process::Signal;
use std::io::Write;
use std::path::PathBuf;
use std::process::ChildStdin;
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::time::{Duration, Instant};

/// How long all agents may take to connect.
const STARTUP_TIMEOUT: Duration = Duration::from_secs(120);
/// Realtime: how far ahead of "all ready" the common start instant is set.
const START_MARGIN: Duration = Duration::from_millis(50);
/// The supervisor wakes at least this often in start-up (timers, interrupts).
const TICK: Duration = Duration::from_millis(5);
/// While running it wakes for its events (deaths, lines), its timers (restarts,
/// faults) and at least this often (interrupts, the other hosts), not every few ms:
/// in a realtime run its own wake-ups cost every tick.
const RUNNING_TICK: Duration = Duration::from_millis(50);

/// What a supervised run produced.
#[derive(Debug)]
pub struct Outcome {
    /// From the first spawn to every agent ready.
    pub startup: Duration,
    /// From the start broadcast to the last agent's exit.
    pub run: Duration,
    /// The launcher's own getrusage(RUSAGE_SELF) at the start broadcast and after the
    /// last agent's exit (`bench tree` reads them from launch.json).
    pub cpu_start: formation_agents::cpu::Usage,
    pub cpu_end: formation_agents::cpu::Usage,
}

/// Where an agent is in its life.
enum Life {
    /// A process runs (or has died and is not reaped yet).
    Up {
        pid: u32,
        stdin: ChildStdin,
        /// The launcher sent it SIGKILL: its death is coming.
        killed: bool,
    },
    /// Dead; a new process is due at this instant.
    Down { respawn_at: Instant },
    /// Exited 0 after its last state (the process that did, whose last lines may
    /// still be on their way: the reaper and the line readers are separate threads).
    Finished { pid: u32 },
    /// Dropped from the tree (reparent policy).
    Lost,
    /// Died, and the run is being aborted.
    Dead,
}

/// One agent as the supervisor follows it.
struct Agent {
    spec: AgentSpec,
    life: Life,
    log: PathBuf,
    /// Said `ready` (this process; a death clears it).
    ready: bool,
    /// CLOCK_MONOTONIC ns of the death that took it down, until it publishes again.
    down_since_ns: Option<u64>,
    /// Faults whose recovery time is the next `resumed`.
    recovering: Vec<usize>,
    /// When the current process was spawned (CLOCK_MONOTONIC ns).
    spawned_ns: u64,
    /// The current process waits for the start instant after it is ready
    /// ([`awaits_start`]).
    awaits_start: bool,
    record: AgentRecord,
}

impl Agent {
    fn pid(&self) -> Option<u32> {
        match self.life {
            Life::Up { pid, .. } => Some(pid),
            _ => None,
        }
    }

    fn gone(&self) -> bool {
        matches!(self.life, Life::Finished { .. } | Life::Lost | Life::Dead)
    }
}

pub(super) struct Supervisor<'a, G: RunGroup> {
    run: &'a RunSpec,
    scenario: &'a Scenario<G>,
    ns: &'a RunNamespace,
    exe: AgentExe,
    children: Children,
    tx: Sender<Event>,
    rx: Receiver<Event>,
    agents: Vec<Agent>,
    faults: Vec<FaultRecord>,
    /// The tree as it now is: each vehicle's parent and desired configuration.
    tree: Vec<(Parent, G)>,
    start_ns: Option<u64>,
    /// Deterministic fault injection holds the reference at this step.
    gate: Option<u64>,
    gated: bool,
    /// Index of the monitor among `agents` (none on a host without it).
    monitor: Option<usize>,
    /// Index of the reference among `agents` (none on a host without it).
    reference: Option<usize>,
    coordinator: &'a mut dyn Coordinator,
    /// A dead vehicle's robot is stopped at once (see [`crate::robots`]).
    robots: &'a dyn RobotStops,
    monitor_steps: u64,
    /// The monitor has recorded every step.
    record_complete: bool,
    journals: PathBuf,
    /// The record as it goes, for tools watching the run.
    live: LiveRecord,
}

/// What the supervisor answers to beyond its processes: the other hosts (or none)
/// and the robots it stops when a vehicle dies (or none).
pub struct Around<'a> {
    pub coordinator: &'a mut dyn Coordinator,
    pub robots: &'a dyn RobotStops,
}

/// Runs the agents of `specs` (reference first, monitor last) to completion; also
/// returns what the supervisor did, whether the run succeeded or not.
pub fn supervise<G: RunGroup>(
    run: &RunSpec,
    scenario: &Scenario<G>,
    ns: &RunNamespace,
    specs: &[AgentSpec],
    faults: Vec<formation_runtime::scenario::Fault>,
    progress: &mut Progress,
    around: Around<'_>,
) -> (anyhow::Result<Outcome>, SupervisionRecord) {
    let Around {
        coordinator,
        robots,
    } = around;
    let (tx, rx) = mpsc::channel();
    let reference = specs.iter().position(|a| a.role == Role::Reference);
    // Deterministic faults hold the reference at a gate (on the reference's host).
    let gated = run.mode == formation_agents::Mode::Deterministic
        && !faults.is_empty()
        && reference.is_some();
    let exe = match AgentExe::current() {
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
        monitor: specs.iter().position(|a| a.role == Role::Monitor),
        reference,
        coordinator,
        robots,
        monitor_steps: 0,
        record_complete: false,
        journals: run.out.join("journal"),
        live: LiveRecord::new(&run.out.join("journal")),
    };
    let result = sup.run_all(specs, faults, progress);
    progress.finish();
    if result.is_err() {
        sup.stop_all();
    }
    sup.children.finish();
    let mut record = sup.record(result.as_ref().err().map(|e| format!("{e:#}")));
    record.settle();
    (result, record)
}

impl<G: RunGroup> Supervisor<'_, G> {
    fn run_all(
        &mut self,
        specs: &[AgentSpec],
        faults: Vec<formation_runtime::scenario::Fault>,
        progress: &mut Progress,
    ) -> anyhow::Result<Outcome> {
        let launched = Instant::now();
        progress.phase(&format!("starting {} processes", specs.len()));
        self.children.spawn_reaper(self.tx.clone());
        for spec in specs {
            self.spawn_agent(spec.clone(), false)?;
        }
        self.write_agents_file()?;
        progress.phase(&self.describe_processes());
        let spawned = launched.elapsed();
        // Realtime processes need a moment to receive the start before it comes;
        // the deterministic dataflow starts at once.
        let margin = if self.run.mode == formation_agents::Mode::Realtime {
            START_MARGIN
        } else {
            Duration::ZERO
        };
        // Start-up: every agent still in the tree must be ready (and, across hosts,
        // every host); one that dies on the way is handled by the policy like any
        // other death.
        let start_ns = loop {
            if let Some(start) = self.coordinator.start(self.all_ready(), margin)? {
                break start;
            }
            if let Some(trouble) = self.coordinator.trouble() {
                return Err(trouble.into());
            }
            self.respawn_due()?;
            let wake = (Instant::now() + TICK).min(launched + STARTUP_TIMEOUT);
            match self.next_event(Some(wake))? {
                Some(event) => self.on_event(event, progress)?,
                None if launched.elapsed() >= STARTUP_TIMEOUT => {
                    anyhow::bail!("the agents did not all start within {STARTUP_TIMEOUT:?}")
                }
                None => {}
            }
            self.update_live_record();
        };
        let startup = launched.elapsed();
        progress.phase(&format!(
            "all {} processes spawned in {:.2} s, connected in {:.2} s",
            self.agents.len(),
            spawned.as_secs_f64(),
            startup.as_secs_f64()
        ));
        let cpu_start = formation_agents::cpu::Usage::now();
        self.start_ns = Some(start_ns);
        for index in 0..self.agents.len() {
            if self.agents[index].awaits_start {
                self.send(index, &Order::Start(start_ns));
            }
        }
        let mut injector = Injector::new(self.scenario, self.run, faults, start_ns);
        progress.phase("running");
        let started = Instant::now();
        loop {
            injector.advance(self)?;
            self.respawn_due()?;
            if self.agents.iter().all(Agent::gone) {
                break;
            }
            if let Some(trouble) = self.coordinator.trouble() {
                return Err(trouble.into());
            }
            if self.coordinator.released() {
                self.release_agents();
            }
            let wake = [injector.next_deadline(), self.next_respawn()]
                .into_iter()
                .flatten()
                .fold(Instant::now() + RUNNING_TICK, Instant::min);
            if let Some(event) = self.next_event(Some(wake))? {
                self.on_event(event, progress)?;
            }
            self.update_live_record();
        }
        Ok(Outcome {
            startup,
            run: started.elapsed(),
            cpu_start,
            cpu_end: formation_agents::cpu::Usage::now(),
        })
    }

    fn all_ready(&self) -> bool {
        self.agents.iter().all(|a| a.ready || a.gone())
    }

    fn phase(&self) -> Phase {
        if self.start_ns.is_some() {
            Phase::Running
        } else {
            Phase::StartUp
        }
    }

    fn on_event(&mut self, event: Event, progress: &mut Progress) -> anyhow::Result<()> {
        match event {
            Event::Line { index, pid, line } => {
                // A line of a process that has since died or been replaced is stale;
                // one of a process that exited 0 may arrive after its exit was seen.
                let current = match self.agents[index].life {
                    Life::Up { pid: p, .. } | Life::Finished { pid: p } => Some(p),
                    _ => None,
                };
                if current == Some(pid) {
                    if let Ok(line) = line.parse::<AgentLine>() {
                        self.on_line(index, line, progress);
                    }
                }
                Ok(())
            }
            Event::Ended { index, ended } => {
                let agent = &self.agents[index].spec;
                if agent.role == Role::Vehicle {
                    self.robots.vehicle_died(&agent.id);
                }
                self.on_ended(index, ended)
            }
        }
    }

    fn record(&self, aborted: Option<String>) -> SupervisionRecord {
        SupervisionRecord {
            on_crash: self.scenario.supervision.on_crash,
            max_restarts: self.scenario.supervision.max_restarts,
            faults: self.faults.clone(),
            agents: self.agents.iter().map(|a| a.record.clone()).collect(),
            aborted,
        }
    }

    /// Rewrites `journal/supervision.json` if the record changed.
    fn update_live_record(&mut self) {
        if !self.live.due() {
            return;
        }
        // The inherent record (the `Plant`'s `record` adds a fault).
        let record = Supervisor::record(self, None);
        self.live.update(&record);
    }

    /// Spawns `spec` (a new agent, or a new process of a known one).
    fn spawn_agent(&mut self, spec: AgentSpec, resume: bool) -> anyhow::Result<usize> {
        let gated = self.gated && spec.role == Role::Reference;
        if spec.role == Role::Vehicle {
            self.robots.vehicle_restarting(&spec.id);
        }
        let index = self
            .agents
            .iter()
            .position(|a| a.spec.id == spec.id)
            .unwrap_or(self.agents.len());
        let waits = awaits_start(spec.role, self.run.mode, resume);
        let (exe, run) = (&self.exe, self.run);
        let (pid, spawned) = self.children.spawn_registered(index, || {
            let s = spawn(exe, run, &spec, resume, gated)?;
            Ok((s.pid, s))
        })?;
        forward_lines(index, pid, spawned.stdout, self.tx.clone())?;
        let life = Life::Up {
            pid,
            stdin: spawned.stdin,
            killed: false,
        };
        if index == self.agents.len() {
            self.agents.push(Agent {
                record: AgentRecord {
                    id: spec.id.clone(),
                    ..AgentRecord::default()
                },
                spec,
                life,
                log: spawned.log,
                ready: false,
                down_since_ns: None,
                recovering: Vec::new(),
                spawned_ns: monotonic_ns(),
                awaits_start: waits,
            });
        } else {
            let agent = &mut self.agents[index];
            agent.life = life;
            agent.log = spawned.log;
            agent.ready = false;
            agent.spawned_ns = monotonic_ns();
            agent.awaits_start = waits;
        }
        Ok(index)
    }

    /// `processes: monitor (pid 10), reference (pid 11), v1 (pid 12), ... -> agents.json`.
    fn describe_processes(&self) -> String {
        const SHOWN: usize = 8;
        let mut parts: Vec<String> = self
            .agents
            .iter()
            .take(SHOWN)
            .map(|a| format!("{} (pid {})", a.spec.id, a.pid().unwrap_or(0)))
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
            .filter(|a| !matches!(a.life, Life::Lost))
            .filter_map(|a| a.pid().map(|pid| (a.spec.clone(), pid)))
            .collect();
        agents_file::write(&self.run.out.join("agents.json"), &table)
    }

    /// Writes one order to an agent (a dead one simply misses it).
    fn send(&mut self, index: usize, order: &Order<G>) {
        if let Life::Up { stdin, .. } = &mut self.agents[index].life {
            // One line, one write: formatted straight into the pipe, each piece of it
            // would be a write of its own (three for `start <ns>`), each a wake-up
            // of the agent's reader.
            let _ = stdin.write_all(format!("{order}\n").as_bytes());
        }
    }

    fn on_line(&mut self, index: usize, line: AgentLine, progress: &mut Progress) {
        match line {
            AgentLine::Ready => {
                self.agents[index].ready = true;
                match self.start_ns {
                    // A restart in start-up: up again once it is connected.
                    None => self.recovered(index, monotonic_ns()),
                    // A restarted agent: give it the run's start instant and what
                    // changed since.
                    Some(start) => {
                        if self.agents[index].awaits_start {
                            self.send(index, &Order::Start(start));
                        }
                        self.resend_tree(index);
                        if let (true, Some(gate)) = (Some(index) == self.reference, self.gate) {
                            self.send(index, &Order::Allow(gate));
                        }
                        if self.record_complete && Some(index) != self.monitor {
                            self.send(index, &Order::Finish);
                        }
                    }
                }
            }
            AgentLine::Progress { done, total } => {
                self.monitor_steps = done;
                progress.steps(done, total);
                if done == total {
                    self.coordinator.record_complete();
                    self.release_agents();
                }
            }
            // The outputs are written (also when some states never came).
            AgentLine::Done if Some(index) == self.monitor => {
                self.coordinator.record_complete();
                self.release_agents();
            }
            AgentLine::Done => {}
            AgentLine::Resumed { at_ns, .. } => self.recovered(index, at_ns),
        }
    }

    /// Agent `index` is up again at `at_ns`: its downtime and the recovery time of
    /// the faults that took it down.
    fn recovered(&mut self, index: usize, at_ns: u64) {
        let agent = &mut self.agents[index];
        if let Some(since) = agent.down_since_ns.take() {
            agent.record.downtime_s += at_ns.saturating_sub(since) as f64 * 1e-9;
        }
        for f in std::mem::take(&mut agent.recovering) {
            let fault = &mut self.faults[f];
            if let Some(t) = fault.signalled_ns {
                fault.recovered_after_ms = Some(at_ns.saturating_sub(t) as f64 * 1e-6);
            }
        }
    }

    /// The record is complete: the agents that linger after their last state may
    /// tear down now (not before, so that their teardown does not compete for the CPU
    /// with the agents still computing).
    fn release_agents(&mut self) {
        if !self.record_complete {
            self.record_complete = true;
            let monitor = self.monitor;
            for i in (0..self.agents.len()).filter(|&i| Some(i) != monitor) {
                self.send(i, &Order::Finish);
            }
        }
    }

    /// After a restart of a vehicle or the monitor, repeats the reparenting orders.
    fn resend_tree(&mut self, index: usize) {
        let id = self.agents[index].spec.id.clone();
        let mut orders: Vec<Order<G>> = self
            .scenario
            .vehicles
            .iter()
            .enumerate()
            .filter(|(k, v)| self.tree[*k] != (v.parent, v.desired))
            .filter(|(_, v)| Some(index) == self.monitor || v.id == id)
            .map(|(k, v)| Order::Reparent {
                vehicle: v.id.clone(),
                parent: self.scenario.parent_id(self.tree[k].0).to_string(),
                desired: self.tree[k].1,
            })
            .collect();
        if Some(index) == self.monitor {
            orders.extend(
                self.agents
                    .iter()
                    .filter(|a| matches!(a.life, Life::Lost))
                    .map(|a| Order::Lost(a.spec.id.clone())),
            );
        }
        for order in orders {
            self.send(index, &order);
        }
    }

    /// When the process of agent `index` last showed a sign of life, never before it
    /// was spawned and never after `now_ns`: in a realtime run the tick of the last
    /// state in its journal (each state is journaled as it is published, at or after
    /// its step's tick), otherwise the journal's modification time, which a
    /// deterministic agent's appends set (at most every 50 ms, see `JournalWriter`).
    /// An agent killed from outside while the launcher was held up died about then,
    /// not when the launcher saw it.
    fn last_sign_of_life(&self, index: usize, now_ns: u64) -> u64 {
        let agent = &self.agents[index];
        let path = journal_path(&self.journals, &agent.spec.id);
        let seen = match (self.run.mode, self.start_ns) {
            (formation_agents::Mode::Realtime, Some(start_ns)) => {
                let mut journal = JournalReader::<G::Msg>::new(&path);
                let last = journal.records().checked_sub(1);
                last.and_then(|i| journal.read(i, 1).ok())
                    .and_then(|states| states.first().map(|s| s.step()))
                    .map(|step| {
                        let period_ns = self.scenario.dt / self.run.speed * 1e9;
                        start_ns + (step as f64 * period_ns) as u64
                    })
            }
            _ => std::fs::metadata(&path)
                .and_then(|m| m.modified())
                .ok()
                .and_then(|m| std::time::SystemTime::now().duration_since(m).ok())
                .map(|ago| now_ns.saturating_sub(ago.as_nanos() as u64)),
        };
        seen.unwrap_or(now_ns)
            .clamp(agent.spawned_ns.min(now_ns), now_ns)
    }

    fn on_ended(&mut self, index: usize, ended: Ended) -> anyhow::Result<()> {
        let now = monotonic_ns();
        let Life::Up { pid, killed, .. } = self.agents[index].life else {
            return Ok(());
        };
        if ended == Ended::Exited(0) {
            self.agents[index].life = Life::Finished { pid };
            return Ok(());
        }
        let id = self.agents[index].spec.id.clone();
        let role = self.agents[index].spec.role;
        self.agents[index].ready = false;
        // Free what the dead node holds, so that publishers blocked on its queue go on.
        self.ns
            .remove_dead_nodes()
            .context("cleaning the dead agent's resources")?;
        // A stop still waiting for its SIGCONT will never get it.
        for f in self.faults.iter_mut().filter(|f| {
            f.agent == id
                && f.pid == pid
                && f.kind == FaultKind::Stop
                && f.outcome == FaultOutcome::Pending
        }) {
            f.outcome = FaultOutcome::DiedWhileStopped;
        }
        let planned = killed
            .then(|| {
                self.faults.iter().rposition(|f| {
                    f.agent == id
                        && f.pid == pid
                        && f.kind == FaultKind::Kill
                        && f.outcome == FaultOutcome::Pending
                })
            })
            .flatten();
        let fault = match planned {
            Some(f) => {
                let record = &mut self.faults[f];
                record.detected_after_ms = record
                    .signalled_ns
                    .map(|t| now.saturating_sub(t) as f64 * 1e-6);
                f
            }
            None => {
                let died = self.last_sign_of_life(index, now);
                self.faults.push(FaultRecord {
                    kind: FaultKind::Crash,
                    agent: id.clone(),
                    phase: self.phase(),
                    at: None,
                    step: None,
                    pid,
                    injected: false,
                    detected_after_ms: None,
                    recovered_after_ms: None,
                    outcome: FaultOutcome::Pending,
                    duration_s: None,
                    signalled_ns: Some(died),
                });
                self.faults.len() - 1
            }
        };
        let died_ns = self.faults[fault].signalled_ns.unwrap_or(now);
        let history = History {
            restarts: self.agents[index].record.restarts,
            in_start_up: self.start_ns.is_none(),
        };
        match decide(&self.scenario.supervision, history, role) {
            Decision::Abort(reason) => {
                self.faults[fault].outcome = FaultOutcome::Aborted;
                self.agents[index].life = Life::Dead;
                let phase = if self.start_ns.is_none() {
                    " during start-up"
                } else {
                    ""
                };
                Err(self.failure(index, format!("{ended}{phase}; {reason}")))
            }
            Decision::Reparent => {
                self.faults[fault].outcome = FaultOutcome::Reparented;
                let agent = &mut self.agents[index];
                agent.life = Life::Lost;
                agent.ready = false;
                agent.record.lost = true;
                self.reparent_children_of(&id);
                self.write_agents_file()
            }
            Decision::Restart { backoff } => {
                self.faults[fault].outcome = FaultOutcome::Restarted;
                let agent = &mut self.agents[index];
                agent.record.restarts += 1;
                agent.down_since_ns.get_or_insert(died_ns);
                agent.recovering.push(fault);
                agent.life = Life::Down {
                    respawn_at: Instant::now() + backoff,
                };
                Ok(())
            }
        }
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
        let index_of = |id: &str, agents: &[Agent]| agents.iter().position(|a| a.spec.id == id);
        for k in orphans {
            let desired = formation_agents::vehicle::composed(&parent_desired, &self.tree[k].1);
            self.tree[k] = (grandparent, desired);
            let parent_id = self.scenario.parent_id(grandparent).to_string();
            let child = index_of(&self.scenario.vehicles[k].id, &self.agents);
            if let Some(c) = child {
                self.agents[c].spec.parent = Some(parent_id.clone());
            }
            let order = Order::Reparent {
                vehicle: self.scenario.vehicles[k].id.clone(),
                parent: parent_id,
                desired,
            };
            if let Some(c) = child {
                self.send(c, &order);
            }
            if let Some(m) = monitor {
                self.send(m, &order);
            }
        }
        if let Some(m) = monitor {
            self.send(m, &Order::Lost(dead.to_string()));
        }
    }

    /// When the next restart is due.
    fn next_respawn(&self) -> Option<Instant> {
        self.agents
            .iter()
            .filter_map(|a| match a.life {
                Life::Down { respawn_at } => Some(respawn_at),
                _ => None,
            })
            .min()
    }

    fn respawn_due(&mut self) -> anyhow::Result<()> {
        let now = Instant::now();
        let due: Vec<usize> = (0..self.agents.len())
            .filter(
                |&i| matches!(self.agents[i].life, Life::Down { respawn_at } if respawn_at <= now),
            )
            .collect();
        for index in due {
            let spec = self.agents[index].spec.clone();
            // Before the start nobody has published: a restart is a fresh start (with
            // the start-up handshake); afterwards it resumes from its journal.
            let resume = self.start_ns.is_some();
            self.spawn_agent(spec, resume)?;
            self.write_agents_file()?;
        }
        Ok(())
    }

    /// The next event, or `None` at `until`; fails on a signal to the launcher.
    fn next_event(&self, until: Option<Instant>) -> anyhow::Result<Option<Event>> {
        loop {
            if let Some(signal) = interrupt::received() {
                anyhow::bail!(
                    "interrupted by {}; stopping every agent",
                    interrupt::name(signal)
                );
            }
            if let Some(why) = self.robots.failed() {
                anyhow::bail!("the robots' bridge failed: {why}; stopping every agent");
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
        self.children.signal_all(Signal::CONT);
        self.children.signal_all(Signal::KILL);
        let began = Instant::now();
        // Bounded, but long enough for a thousand processes to be reaped.
        let limit = Duration::from_secs(5) + Duration::from_millis(20) * self.agents.len() as u32;
        while self.children.alive() > 0 && began.elapsed() < limit {
            std::thread::sleep(Duration::from_millis(5));
        }
    }
}

/// What the fault injector may do to the run, and nothing more.
impl<G: RunGroup> Plant for Supervisor<'_, G> {
    fn signal(&mut self, id: &str, signal: Signal) -> Result<u32, Skip> {
        let Some(agent) = self.agents.iter_mut().find(|a| a.spec.id == id) else {
            return Err(Skip::Lost);
        };
        match &mut agent.life {
            Life::Up { killed: true, .. } => Err(Skip::AlreadyKilled),
            Life::Up { pid, killed, .. } => {
                if !self.children.signal(*pid, signal) {
                    // Dead and reaped; the supervisor has not heard of it yet.
                    return Err(Skip::Restarting);
                }
                *killed |= signal == Signal::KILL;
                Ok(*pid)
            }
            Life::Down { .. } => Err(Skip::Restarting),
            Life::Finished { .. } => Err(Skip::Finished),
            Life::Lost | Life::Dead => Err(Skip::Lost),
        }
    }

    fn resume(&mut self, id: &str, pid: u32) -> bool {
        let same = self.agents.iter().any(|a| {
            a.spec.id == id && matches!(a.life, Life::Up { pid: p, killed: false, .. } if p == pid)
        });
        same && self.children.signal(pid, Signal::CONT)
    }

    fn published(&self, id: &str) -> u64 {
        if id == MONITOR {
            return self.monitor_steps;
        }
        let gateway = |a: &Agent| a.spec.id == id && a.spec.role == Role::Gateway;
        if self.agents.iter().any(gateway) {
            // A gateway has no journal of its own: how far the streams it carries
            // have come on this host (its mirrors, and the local agents it sends out).
            return self
                .gateway_streams()
                .iter()
                .map(|s| JournalReader::<G::Msg>::new(&journal_path(&self.journals, s)).records())
                .max()
                .unwrap_or(0);
        }
        JournalReader::<G::Msg>::new(&journal_path(&self.journals, id)).records()
    }

    fn is_local(&self, id: &str) -> bool {
        self.agents.iter().any(|a| a.spec.id == id)
    }

    fn cut(&mut self, id: &str, ms: u64) -> Result<u32, Skip> {
        let Some(index) = self.agents.iter().position(|a| a.spec.id == id) else {
            return Err(Skip::Lost);
        };
        match &self.agents[index].life {
            Life::Up {
                pid, killed: false, ..
            } => {
                let pid = *pid;
                self.send(index, &Order::Cut(ms));
                Ok(pid)
            }
            Life::Up { .. } => Err(Skip::AlreadyKilled),
            Life::Down { .. } => Err(Skip::Restarting),
            Life::Finished { .. } => Err(Skip::Finished),
            Life::Lost | Life::Dead => Err(Skip::Lost),
        }
    }

    fn fault_done(&self, index: usize) -> bool {
        self.coordinator.fault_done(index)
    }

    fn announce_fault(&mut self, index: usize) {
        self.coordinator.announce_fault(index);
    }

    fn gone(&self, id: &str) -> bool {
        self.agents
            .iter()
            .find(|a| a.spec.id == id)
            .is_none_or(Agent::gone)
    }

    fn gate(&self) -> Option<u64> {
        self.gate
    }

    fn allow(&mut self, step: u64) {
        if self.gate.is_some() {
            self.gate = Some(step);
            if let Some(r) = self.reference {
                self.send(r, &Order::Allow(step));
            }
        }
    }

    fn record(&mut self, mut fault: FaultRecord) -> usize {
        fault.phase = self.phase();
        self.faults.push(fault);
        self.faults.len() - 1
    }

    fn settle(&mut self, fault: usize, outcome: FaultOutcome) {
        if let Some(f) = self.faults.get_mut(fault) {
            if f.outcome == FaultOutcome::Pending {
                f.outcome = outcome;
            }
        }
    }
}

impl<G: RunGroup> Supervisor<'_, G> {
    /// The agents whose states this host's gateway carries (in or out).
    fn gateway_streams(&self) -> Vec<String> {
        let Some(net) = &self.run.net else {
            return Vec::new();
        };
        let Some(host) = self
            .scenario
            .placement
            .hosts()
            .iter()
            .position(|h| *h == net.host)
        else {
            return Vec::new();
        };
        let c = formation_agents::gateway::plan::crossings(self.scenario, host);
        c.inbound
            .iter()
            .chain(&c.outbound)
            .map(|&a| self.scenario.parent_id(a).to_string())
            .collect()
    }
}

/// The last lines of an agent's log (of its last [`bounds::LOG_TAIL`] bytes), to show
/// why it failed.
fn log_tail(path: &std::path::Path) -> String {
    let tail = read_tail(path, "the agent's log", bounds::LOG_TAIL).unwrap_or_default();
    let text = String::from_utf8_lossy(&tail);
    let lines: Vec<&str> = text.lines().rev().take(5).collect();
    if lines.is_empty() {
        return String::new();
    }
    let shown: Vec<&str> = lines.into_iter().rev().collect();
    format!("\n  {} says:\n    {}", path.display(), shown.join("\n    "))
}
