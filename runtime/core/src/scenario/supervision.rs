//! Faults to inject and the supervisor's policy (`[[faults]]`, `[supervision]`).

use super::error::Diagnostics;
use super::hosts::GATEWAY_PREFIX;
use super::magnitudes::{Magnitude, within};
use super::raw::{RawFault, RawOnCrash, RawSupervision};
use std::collections::HashSet;
use toml::Spanned;

/// The agent ids a fault may name besides the vehicles'.
pub const MONITOR: &str = "monitor";

/// What the supervisor does when an agent's process dies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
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

#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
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

#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum FaultAction {
    /// SIGKILL.
    Kill,
    /// SIGSTOP, then SIGCONT after `duration` seconds of scenario time.
    Stop { duration: f64 },
    /// A partition of the target gateway's host (`cut = "HOST"`): the gateway drops
    /// all traffic with the other hosts, both ways, for `duration` seconds of
    /// scenario time.
    Cut { duration: f64 },
}

/// A fault against one agent ("reference", "monitor", a vehicle id, or a host's
/// gateway `gateway-<host>`) at scenario time `at`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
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
            FaultAction::Cut { duration } => {
                let host = self
                    .target
                    .strip_prefix(GATEWAY_PREFIX)
                    .unwrap_or(&self.target);
                format!("cut {host}@{}+{duration}", self.at)
            }
        }
    }
}

/// Validates `[[faults]]` against the agents, the hosts of a multi-host scenario
/// (`hosts`: their names; gateways and `cut` only there) and the run's time span.
pub(crate) fn check_faults(
    d: &mut Diagnostics,
    raw: &[Spanned<RawFault>],
    vehicle_ids: &HashSet<&str>,
    hosts: Option<&[String]>,
    span: Option<(f64, f64)>,
) -> Option<Vec<Fault>> {
    let mut faults = Vec::with_capacity(raw.len());
    let mut ok = true;
    for (i, f) in raw.iter().enumerate() {
        let n = i + 1;
        let fault = f.get_ref();
        let at = *fault.at.get_ref();
        let given: Vec<&Spanned<String>> = [&fault.kill, &fault.stop, &fault.cut]
            .into_iter()
            .flatten()
            .collect();
        let target = match given.as_slice() {
            [t] => Some(*t),
            [_, t, ..] => {
                d.at(
                    t.span(),
                    format!("fault #{n}: give one of kill, stop or cut, not several"),
                );
                None
            }
            [] => {
                d.at(
                    f.span(),
                    format!(
                        "fault #{n}: needs kill = \"<agent>\", stop = \"<agent>\" or cut = \"<host>\""
                    ),
                );
                None
            }
        };
        let mut good = target.is_some();
        let is_host = |h: &str| hosts.is_some_and(|hs| hs.iter().any(|x| x == h));
        if let (Some(t), true) = (target, fault.cut.is_some()) {
            let name = t.get_ref().as_str();
            if !is_host(name) {
                let why = match hosts {
                    Some(hs) => format!("is not a host of the scenario ({})", hs.join(", ")),
                    None => "needs a scenario whose agents name more than one host".into(),
                };
                d.at(t.span(), format!("fault #{n}: cut = {name:?} {why}"));
                good = false;
            }
        } else if let Some(t) = target {
            let name = t.get_ref().as_str();
            let gateway = name.strip_prefix(GATEWAY_PREFIX).is_some_and(is_host);
            if name != "reference" && name != MONITOR && !gateway && !vehicle_ids.contains(name) {
                let gateways = if hosts.is_some() {
                    ", a gateway (gateway-<host>)"
                } else {
                    ""
                };
                d.at(
                    t.span(),
                    format!(
                        "fault #{n}: {name:?} is not \"reference\", \"monitor\"{gateways} or a vehicle id"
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
        let timed = fault
            .stop
            .as_ref()
            .map(|s| ("stop", s))
            .or(fault.cut.as_ref().map(|c| ("cut", c)));
        let action = match (timed, &fault.duration) {
            (Some((what, _)), Some(dur)) => {
                let v = *dur.get_ref();
                if !(v.is_finite() && v > 0.0) {
                    d.at(
                        dur.span(),
                        format!("fault #{n}: duration = {v:?} must be a positive number"),
                    );
                    good = false;
                } else if within(
                    d,
                    &format!("fault #{n}: duration"),
                    dur.span(),
                    v,
                    Magnitude::Time,
                )
                .is_none()
                {
                    good = false;
                }
                if what == "stop" {
                    FaultAction::Stop { duration: v }
                } else {
                    FaultAction::Cut { duration: v }
                }
            }
            (Some((what, s)), None) => {
                d.at(
                    s.span(),
                    format!("fault #{n}: {what} needs duration = <seconds>"),
                );
                good = false;
                FaultAction::Kill
            }
            (None, Some(dur)) => {
                d.at(
                    dur.span(),
                    format!("fault #{n}: duration is only used with stop and cut"),
                );
                good = false;
                FaultAction::Kill
            }
            (None, None) => FaultAction::Kill,
        };
        if good {
            if let Some(t) = target {
                let name = t.get_ref().clone();
                let target = if fault.cut.is_some() {
                    format!("{GATEWAY_PREFIX}{name}")
                } else {
                    name
                };
                faults.push(Fault { at, target, action });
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
