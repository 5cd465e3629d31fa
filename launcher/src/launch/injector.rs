//! Fault injection: sends the planned SIGKILL / SIGSTOP (then SIGCONT) to an agent
//! by pid at the planned time.
//!
//! Realtime: at the wall-clock instant of the fault's scenario time. Deterministic
//! (no clock): the reference is held at a gate; the injector lets the dataflow run up
//! to the fault's step, waits until the target has published that step, and then
//! signals it, so a fault lands at the same step in every run.

use super::records::FaultRecord;
use super::spawn::RunSpec;
use super::supervisor::Supervisor;
use crate::commands::agent::ModeArg;
use formation_runtime::scenario::{Fault, FaultAction, MONITOR, Scenario};
use formation_runtime::transport::{JournalReader, journal_path, monotonic_ns};
use std::collections::VecDeque;
use std::time::{Duration, Instant};

/// Deterministic: how long to wait for the target to reach the fault's step.
const REACH_TIMEOUT: Duration = Duration::from_secs(5);

pub struct Injector {
    pending: VecDeque<Fault>,
    /// Deterministic: the fault being approached, its step, and since when.
    current: Option<(Fault, u64, Instant)>,
    realtime: bool,
    t0: f64,
    dt: f64,
    speed: f64,
    total: u64,
    start: Instant,
    journals: std::path::PathBuf,
    /// SIGCONTs due: (when, agent index, pid).
    conts: Vec<(Instant, usize, u32)>,
}

impl Injector {
    pub fn new(s: &Scenario, run: &RunSpec, faults: Vec<Fault>, start_ns: u64) -> Injector {
        let ahead = Duration::from_nanos(start_ns.saturating_sub(monotonic_ns()));
        Injector {
            pending: faults.into(),
            current: None,
            realtime: run.mode == ModeArg::Realtime,
            t0: s.t0,
            dt: s.dt,
            speed: run.speed,
            total: s.steps_total,
            start: Instant::now() + ahead,
            journals: run.out.join("journal"),
            conts: Vec::new(),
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
        let fault = if self.realtime {
            self.pending.front().map(|f| self.wall(f.at))
        } else {
            None
        };
        [cont, fault].into_iter().flatten().min()
    }

    pub fn advance(&mut self, sup: &mut Supervisor) -> anyhow::Result<()> {
        let now = Instant::now();
        let (due, later): (Vec<_>, Vec<_>) = self.conts.drain(..).partition(|c| c.0 <= now);
        self.conts = later;
        for (_, index, pid) in due {
            if sup.agents[index].pid == pid {
                sup.signal(index, libc::SIGCONT);
            }
        }
        if self.realtime {
            while self.pending.front().is_some_and(|f| self.wall(f.at) <= now) {
                let fault = self.pending.pop_front().expect("checked");
                self.inject(sup, &fault);
            }
            return Ok(());
        }
        loop {
            if self.current.is_none() {
                match self.pending.pop_front() {
                    Some(f) => {
                        let step = self.step_of(f.at);
                        sup.allow(step);
                        self.current = Some((f, step, now));
                    }
                    None => {
                        if sup.gate.is_some_and(|g| g < self.total) {
                            sup.allow(self.total);
                        }
                        return Ok(());
                    }
                }
            }
            let Some((fault, step, since)) = self.current.clone() else {
                return Ok(());
            };
            let reached = self.progress(sup, &fault.target) > step;
            let gone = sup
                .index_of(&fault.target)
                .is_none_or(|i| sup.agents[i].finished || sup.agents[i].lost);
            if !(reached || gone || since.elapsed() > REACH_TIMEOUT) {
                return Ok(());
            }
            self.current = None;
            self.inject(sup, &fault);
        }
    }

    /// Steps the agent has published (the monitor: recorded by all).
    fn progress(&self, sup: &Supervisor, id: &str) -> u64 {
        if id == MONITOR {
            return sup.monitor_steps;
        }
        JournalReader::new(&journal_path(&self.journals, id)).records()
    }

    fn inject(&mut self, sup: &mut Supervisor, fault: &Fault) {
        let now = Instant::now();
        let signal = match fault.action {
            FaultAction::Kill => libc::SIGKILL,
            FaultAction::Stop { .. } => libc::SIGSTOP,
        };
        let step = (!self.realtime).then(|| self.progress(sup, &fault.target).saturating_sub(1));
        let index = sup.index_of(&fault.target);
        let pid = index.and_then(|i| sup.signal(i, signal));
        let kind = match fault.action {
            FaultAction::Kill => "kill",
            FaultAction::Stop { .. } => "stop",
        };
        let outcome = match (pid, fault.action) {
            (None, _) => "none: the agent was not running".to_string(),
            (Some(_), FaultAction::Stop { .. }) => "continued".to_string(),
            (Some(_), FaultAction::Kill) => String::new(),
        };
        if let (Some(i), Some(p), FaultAction::Stop { duration }) = (index, pid, fault.action) {
            self.conts
                .push((now + Duration::from_secs_f64(duration / self.speed), i, p));
        }
        sup.faults.push(FaultRecord {
            kind,
            agent: fault.target.clone(),
            at: Some(fault.at),
            step,
            pid: pid.unwrap_or(0),
            injected: pid.is_some(),
            detected_after_ms: None,
            recovered_after_ms: None,
            outcome,
            signalled: Some(now),
        });
    }
}
