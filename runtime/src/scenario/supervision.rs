//! Faults to inject and the supervisor's policy (`[[faults]]`, `[supervision]`).

use super::error::Diagnostics;
use super::raw::{RawFault, RawOnCrash, RawSupervision};
use std::collections::HashSet;
use toml::Spanned;

/// The agent ids a fault may name besides the vehicles'.
pub const MONITOR: &str = "monitor";

/// What the supervisor does when an agent's process dies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OnCrash {
    /// Start a new process for the agent, resuming from its last published state.
    Restart,
    /// Attach the dead vehicle's children to its parent (e*_{k,p} = e*_{j,p} e*_{k,j}).
    /// The reference and the monitor are still restarted.
    Reparent,
    /// Stop everything, exit 3.
    Abort,
}

impl OnCrash {
    pub fn name(self) -> &'static str {
        match self {
            OnCrash::Restart => "restart",
            OnCrash::Reparent => "reparent",
            OnCrash::Abort => "abort",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Supervision {
    pub on_crash: OnCrash,
    /// Restarts allowed per agent; one more crash aborts the run.
    pub max_restarts: u32,
    pub restart_backoff_ms: u64,
    /// Deterministic mode: how long an agent that has its input may go without
    /// publishing before it counts as stalled.
    pub stall_timeout_ms: u64,
}

impl Default for Supervision {
    fn default() -> Self {
        Supervision {
            on_crash: OnCrash::Restart,
            max_restarts: 5,
            restart_backoff_ms: 0,
            stall_timeout_ms: 200,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FaultAction {
    /// SIGKILL.
    Kill,
    /// SIGSTOP, then SIGCONT after `duration` seconds of scenario time.
    Stop { duration: f64 },
}

/// A fault against one agent ("reference", "monitor" or a vehicle id) at scenario time `at`.
#[derive(Debug, Clone, PartialEq)]
pub struct Fault {
    pub at: f64,
    pub target: String,
    pub action: FaultAction,
}

impl Fault {
    /// The fault as written on the command line: `v3@2` or `v2@1+0.5`.
    pub fn describe(&self) -> String {
        match self.action {
            FaultAction::Kill => format!("kill {}@{}", self.target, self.at),
            FaultAction::Stop { duration } => {
                format!("stop {}@{}+{duration}", self.target, self.at)
            }
        }
    }
}

/// Validates `[[faults]]` against the agents and the run's time span.
pub(crate) fn check_faults(
    d: &mut Diagnostics,
    raw: &[Spanned<RawFault>],
    vehicle_ids: &HashSet<&str>,
    span: Option<(f64, f64)>,
) -> Option<Vec<Fault>> {
    let mut faults = Vec::with_capacity(raw.len());
    let mut ok = true;
    for (i, f) in raw.iter().enumerate() {
        let n = i + 1;
        let fault = f.get_ref();
        let at = *fault.at.get_ref();
        let target = match (&fault.kill, &fault.stop) {
            (Some(t), None) | (None, Some(t)) => Some(t),
            (Some(_), Some(t)) => {
                d.at(
                    t.span(),
                    format!("fault #{n}: give either kill or stop, not both"),
                );
                None
            }
            (None, None) => {
                d.at(
                    f.span(),
                    format!("fault #{n}: needs kill = \"<agent>\" or stop = \"<agent>\""),
                );
                None
            }
        };
        let mut good = target.is_some();
        if let Some(t) = target {
            let name = t.get_ref().as_str();
            if name != "reference" && name != MONITOR && !vehicle_ids.contains(name) {
                d.at(
                    t.span(),
                    format!(
                        "fault #{n}: {name:?} is not \"reference\", \"monitor\" or a vehicle id"
                    ),
                );
                good = false;
            }
        }
        if !at.is_finite() {
            d.at(
                fault.at.span(),
                format!("fault #{n}: at = {at:?} is not a finite number"),
            );
            good = false;
        } else if let Some((t0, t_end)) = span {
            if at < t0 || at > t_end {
                d.at(
                    fault.at.span(),
                    format!("fault #{n}: at = {at:?} is outside [t0, t_end] = [{t0}, {t_end}]"),
                );
                good = false;
            }
        }
        let action = match (&fault.stop, &fault.duration) {
            (Some(_), Some(dur)) => {
                let v = *dur.get_ref();
                if !(v.is_finite() && v > 0.0) {
                    d.at(
                        dur.span(),
                        format!("fault #{n}: duration = {v:?} must be a positive number"),
                    );
                    good = false;
                }
                FaultAction::Stop { duration: v }
            }
            (Some(s), None) => {
                d.at(
                    s.span(),
                    format!("fault #{n}: stop needs duration = <seconds>"),
                );
                good = false;
                FaultAction::Kill
            }
            (None, Some(dur)) => {
                d.at(
                    dur.span(),
                    format!("fault #{n}: duration is only used with stop"),
                );
                good = false;
                FaultAction::Kill
            }
            (None, None) => FaultAction::Kill,
        };
        if good {
            if let Some(t) = target {
                faults.push(Fault {
                    at,
                    target: t.get_ref().clone(),
                    action,
                });
            }
        }
        ok &= good;
    }
    faults.sort_by(|a, b| a.at.total_cmp(&b.at));
    ok.then_some(faults)
}

/// Validates `[supervision]`, filling defaults.
pub(crate) fn check_supervision(
    d: &mut Diagnostics,
    raw: Option<&Spanned<RawSupervision>>,
) -> Option<Supervision> {
    let mut s = Supervision::default();
    let Some(raw) = raw else { return Some(s) };
    let raw = raw.get_ref();
    if let Some(p) = &raw.on_crash {
        s.on_crash = match p.get_ref() {
            RawOnCrash::Restart => OnCrash::Restart,
            RawOnCrash::Reparent => OnCrash::Reparent,
            RawOnCrash::Abort => OnCrash::Abort,
        };
    }
    if let Some(m) = &raw.max_restarts {
        s.max_restarts = *m.get_ref();
    }
    if let Some(b) = &raw.restart_backoff_ms {
        s.restart_backoff_ms = *b.get_ref();
        if s.restart_backoff_ms > 60_000 {
            d.at(
                b.span(),
                "supervision.restart_backoff_ms must be at most 60000",
            );
            return None;
        }
    }
    if let Some(t) = &raw.stall_timeout_ms {
        s.stall_timeout_ms = *t.get_ref();
        if s.stall_timeout_ms == 0 {
            d.at(
                t.span(),
                "supervision.stall_timeout_ms must be greater than 0",
            );
            return None;
        }
    }
    Some(s)
}
