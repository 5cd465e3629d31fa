//! Fault injection: sends the planned SIGKILL / SIGSTOP (then SIGCONT) to an agent
//! by pid at the planned time, or tells a gateway to cut its host off for a while.
//!
//! Realtime: at the wall-clock instant of the fault's scenario time. Deterministic
//! (no clock): the reference is held at a gate; the injector lets the dataflow run up
//! to the fault's step, waits until the target has published that step, and then
//! signals it, so a fault lands at the same step in every run.
//!
//! Across hosts every host knows the whole plan, by index, and injects the faults of
//! its own agents; the reference's host holds its gate at each fault's step until the
//! fault's host says it injected it ([`Plant::fault_done`]).

use super::records::{FaultKind, FaultRecord, Outcome, Phase, Skip};
use super::spawn::RunSpec;
use formation_runtime::RunGroup;
use formation_runtime::scenario::{Fault, FaultAction, Scenario};
use formation_runtime::transport::monotonic_ns;
use rustix::process::Signal;
use std::collections::VecDeque;
use std::time::{Duration, Instant};

/// Deterministic: how long to wait for the target to reach the fault's step.
const REACH_TIMEOUT: Duration = Duration::from_secs(5);
/// Deterministic, across hosts: how long the gate waits for another host's fault,
/// and a host without the gate for its target to reach the fault's step.
const REMOTE_TIMEOUT: Duration = Duration::from_secs(30);

/// What the injector may do to a run (the supervisor implements it).
pub trait Plant {
    /// Sends `signal` to agent `id`'s live process: its pid, or why it was not sent.
    fn signal(&mut self, id: &str, signal: Signal) -> Result<u32, Skip>;
    /// SIGCONT to `pid` if it is still agent `id`'s live process; whether it was.
    fn resume(&mut self, id: &str, pid: u32) -> bool;
    /// Steps agent `id` has published (the monitor: recorded from everyone).
    fn published(&self, id: &str) -> u64;
    /// The agent has finished or left the tree.
    fn gone(&self, id: &str) -> bool;
    /// Deterministic gating: the step the reference may publish up to.
    fn gate(&self) -> Option<u64>;
    fn allow(&mut self, step: u64);
    /// Adds a fault record; its index.
    fn record(&mut self, fault: FaultRecord) -> usize;
    /// Gives a pending record its outcome.
    fn settle(&mut self, fault: usize, outcome: Outcome);
    /// Whether agent `id` runs under this launcher (not on another host).
    fn is_local(&self, id: &str) -> bool;
    /// Tells a gateway to cut its host off for `ms`: its pid, or why not.
    fn cut(&mut self, id: &str, ms: u64) -> Result<u32, Skip>;
    /// Another host injected the planned fault `index`.
    fn fault_done(&self, index: usize) -> bool;
    /// This host injected the planned fault `index`.
    fn announce_fault(&mut self, index: usize);
}

pub struct Injector {
    /// The run's plan, each fault with its index in it.
    pending: VecDeque<(usize, Fault)>,
    /// Deterministic: the fault being approached (with its index), its step, and since when.
    current: Option<(usize, Fault, u64, Instant)>,
    realtime: bool,
    t0: f64,
    dt: f64,
    speed: f64,
    total: u64,
    start: Instant,
    /// SIGCONTs due: (when, fault record, agent, pid).
    conts: Vec<(Instant, usize, String, u32)>,
    /// Cuts that heal: (when, fault record).
    heals: Vec<(Instant, usize)>,
}

impl Injector {
    pub fn new<G: RunGroup>(
        s: &Scenario<G>,
        run: &RunSpec,
        faults: Vec<Fault>,
        start_ns: u64,
    ) -> Injector {
        let ahead = Duration::from_nanos(start_ns.saturating_sub(monotonic_ns()));
        Injector {
            pending: faults.into_iter().enumerate().collect(),
            current: None,
            realtime: run.mode == formation_agents::Mode::Realtime,
            t0: s.t0,
            dt: s.dt,
            speed: run.speed,
            total: s.steps_total,
            start: Instant::now() + ahead,
            conts: Vec::new(),
            heals: Vec::new(),
        }
    }

    fn wall(&self, scenario_time: f64) -> Instant {
        self.start + Duration::from_secs_f64(((scenario_time - self.t0) / self.speed).max(0.0))
    }

    fn step_of(&self, at: f64) -> u64 {
        (((at - self.t0) / self.dt).round().max(0.0) as u64).min(self.total)
    }

    /// When the injector next needs to act.
    pub fn next_deadline(&self) -> Option<Instant> {
        let cont = self.conts.iter().map(|c| c.0).min();
        let heal = self.heals.iter().map(|h| h.0).min();
        let fault = if self.realtime {
            self.pending.front().map(|(_, f)| self.wall(f.at))
        } else {
            None
        };
        [cont, heal, fault].into_iter().flatten().min()
    }

    pub fn advance(&mut self, sup: &mut impl Plant) -> anyhow::Result<()> {
        let now = Instant::now();
        let (due, later): (Vec<_>, Vec<_>) = self.conts.drain(..).partition(|c| c.0 <= now);
        self.conts = later;
        for (_, fault, id, pid) in due {
            // A process that died while stopped has its outcome already.
            if sup.resume(&id, pid) {
                sup.settle(fault, Outcome::Continued);
            }
        }
        let (healed, later): (Vec<_>, Vec<_>) = self.heals.drain(..).partition(|h| h.0 <= now);
        self.heals = later;
        for (_, fault) in healed {
            sup.settle(fault, Outcome::Healed);
        }
        if self.realtime {
            while self
                .pending
                .front()
                .is_some_and(|(_, f)| self.wall(f.at) <= now)
            {
                let (_, fault) = self.pending.pop_front().expect("checked");
                // Another host's fault is that host's to inject, at the same instant.
                if sup.is_local(&fault.target) {
                    self.inject(sup, &fault);
                }
            }
            return Ok(());
        }
        loop {
            if self.current.is_none() {
                match self.pending.pop_front() {
                    Some((index, f)) => {
                        let step = self.step_of(f.at);
                        sup.allow(step);
                        self.current = Some((index, f, step, now));
                    }
                    None => {
                        if sup.gate().is_some_and(|g| g < self.total) {
                            sup.allow(self.total);
                        }
                        return Ok(());
                    }
                }
            }
            let Some((index, fault, step, since)) = self.current.clone() else {
                return Ok(());
            };
            let gating = sup.gate().is_some();
            if sup.is_local(&fault.target) {
                let reached = sup.published(&fault.target) > step;
                let gone = sup.gone(&fault.target);
                let patience = if gating {
                    REACH_TIMEOUT
                } else {
                    REMOTE_TIMEOUT
                };
                if !(reached || gone || since.elapsed() > patience) {
                    return Ok(());
                }
                self.inject(sup, &fault);
                sup.announce_fault(index);
            } else if gating && !(sup.fault_done(index) || since.elapsed() > REMOTE_TIMEOUT) {
                // The gate holds until the fault's host has injected it.
                return Ok(());
            }
            self.current = None;
        }
    }

    fn inject(&mut self, sup: &mut impl Plant, fault: &Fault) {
        let now = Instant::now();
        let now_ns = monotonic_ns();
        let step = (!self.realtime).then(|| sup.published(&fault.target).saturating_sub(1));
        let (sent, kind) = match fault.action {
            FaultAction::Kill => (sup.signal(&fault.target, Signal::KILL), FaultKind::Kill),
            FaultAction::Stop { .. } => (sup.signal(&fault.target, Signal::STOP), FaultKind::Stop),
            FaultAction::Cut { duration } => {
                let ms = (self.wall_seconds(duration) * 1e3).round() as u64;
                (sup.cut(&fault.target, ms), FaultKind::Cut)
            }
        };
        let index = sup.record(FaultRecord {
            kind,
            agent: fault.target.clone(),
            phase: Phase::Running,
            at: Some(fault.at),
            step,
            pid: *sent.as_ref().unwrap_or(&0),
            injected: sent.is_ok(),
            detected_after_ms: None,
            recovered_after_ms: None,
            outcome: match sent {
                Ok(_) => Outcome::Pending,
                Err(why) => Outcome::Skipped(why),
            },
            duration_s: None,
            signalled_ns: Some(now_ns),
        });
        match (sent, fault.action) {
            (Ok(pid), FaultAction::Stop { duration }) => {
                let until = now + Duration::from_secs_f64(self.wall_seconds(duration));
                self.conts.push((until, index, fault.target.clone(), pid));
            }
            (Ok(_), FaultAction::Cut { duration }) => {
                let until = now + Duration::from_secs_f64(self.wall_seconds(duration));
                self.heals.push((until, index));
            }
            _ => {}
        }
    }

    /// Seconds of the wall clock for `duration` seconds of scenario time (realtime
    /// runs scale them with the speed; a deterministic run has no clock: wall seconds).
    fn wall_seconds(&self, duration: f64) -> f64 {
        if self.realtime {
            duration / self.speed
        } else {
            duration
        }
    }
}
