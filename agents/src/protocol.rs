//! The one-line protocol between the launcher and its agents, as types: what an
//! agent tells the launcher on its stdout ([`AgentLine`]) and what the launcher
//! orders on the agent's stdin ([`Order`]). Each is written with `Display` and read
//! with `FromStr`; floats round-trip bit for bit.

use crate::{Mode, Role};
use formation_runtime::RunGroup;
use std::fmt;
use std::str::FromStr;

/// Agent to launcher.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AgentLine {
    /// Ports connected: the agent waits for `start` (unless [`awaits_start`] says it
    /// needs none).
    Ready,
    /// A restarted agent published again: its step, and when (CLOCK_MONOTONIC ns,
    /// stamped by the agent, so the launcher's own delays do not count).
    Resumed { step: u64, at_ns: u64 },
    /// The monitor has recorded `done` of `total` steps.
    Progress { done: u64, total: u64 },
    /// The monitor wrote the outputs.
    Done,
}

/// Launcher to agent.
#[derive(Debug, Clone, PartialEq)]
pub enum Order<G: RunGroup> {
    /// The common CLOCK_MONOTONIC start instant.
    Start(u64),
    /// `vehicle` now follows `parent` with desired configuration `desired`.
    Reparent {
        vehicle: String,
        parent: String,
        desired: G,
    },
    /// `id` died for good (reparent policy).
    Lost(String),
    /// Deterministic fault injection: the reference may publish up to this step.
    Allow(u64),
    /// The monitor has every state: the agent may tear down and exit.
    Finish,
    /// Gateway: drop all traffic with the other hosts, both ways, for this many
    /// milliseconds (a partition).
    Cut(u64),
}

/// Whether an agent's process waits for [`Order::Start`] after it says
/// [`AgentLine::Ready`]: every one but the first process of a deterministic vehicle.
/// That one is a dataflow stage whose parent's first state starts it, so the launcher
/// sends it no start: 64 vehicles woken at the start instant only to read a line they
/// do not use would take the cores from the stages the run is waiting for. A restarted
/// vehicle (`resume`) does wait, so that the launcher's orders since (the tree as it
/// now is) come before its loop.
pub fn awaits_start(role: Role, mode: Mode, resume: bool) -> bool {
    !(role == Role::Vehicle && mode == Mode::Deterministic && !resume)
}

/// A line that is not part of the protocol.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("not a protocol line: {0:?}")]
pub struct BadLine(pub String);

impl fmt::Display for AgentLine {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AgentLine::Ready => write!(f, "ready"),
            AgentLine::Resumed { step, at_ns } => write!(f, "resumed {step} {at_ns}"),
            AgentLine::Progress { done, total } => write!(f, "progress {done} {total}"),
            AgentLine::Done => write!(f, "done"),
        }
    }
}

impl FromStr for AgentLine {
    type Err = BadLine;

    fn from_str(line: &str) -> Result<Self, BadLine> {
        let mut words = line.split_whitespace();
        let head = words.next();
        let numbers: Vec<Option<u64>> = words.map(|w| w.parse().ok()).collect();
        let pair = match numbers.as_slice() {
            [Some(a), Some(b)] => Some((*a, *b)),
            _ => None,
        };
        let parsed = match (head, numbers.is_empty()) {
            (Some("ready"), true) => Some(AgentLine::Ready),
            (Some("done"), true) => Some(AgentLine::Done),
            (Some("resumed"), _) => pair.map(|(step, at_ns)| AgentLine::Resumed { step, at_ns }),
            (Some("progress"), _) => pair.map(|(done, total)| AgentLine::Progress { done, total }),
            _ => None,
        };
        parsed.ok_or_else(|| BadLine(line.to_string()))
    }
}

impl<G: RunGroup> fmt::Display for Order<G> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Order::Start(ns) => write!(f, "start {ns}"),
            Order::Reparent {
                vehicle,
                parent,
                desired,
            } => {
                write!(f, "reparent {vehicle} {parent}")?;
                desired
                    .pose_fields()
                    .iter()
                    .try_for_each(|c| write!(f, " {c}"))
            }
            Order::Lost(id) => write!(f, "lost {id}"),
            Order::Allow(step) => write!(f, "allow {step}"),
            Order::Finish => write!(f, "finish"),
            Order::Cut(ms) => write!(f, "cut {ms}"),
        }
    }
}

impl<G: RunGroup> FromStr for Order<G> {
    type Err = BadLine;

    fn from_str(line: &str) -> Result<Self, BadLine> {
        let bad = || BadLine(line.to_string());
        let mut words = line.split_whitespace();
        let order = match words.next() {
            Some("start") => words.next().and_then(|w| w.parse().ok()).map(Order::Start),
            Some("lost") => words.next().map(|id| Order::Lost(id.to_string())),
            Some("allow") => words.next().and_then(|w| w.parse().ok()).map(Order::Allow),
            Some("finish") => Some(Order::Finish),
            Some("cut") => words.next().and_then(|w| w.parse().ok()).map(Order::Cut),
            Some("reparent") => (|| {
                let vehicle = words.next()?.to_string();
                let parent = words.next()?.to_string();
                let fields: Option<Vec<f64>> = words.map(|w| w.parse::<f64>().ok()).collect();
                Some(Order::Reparent {
                    vehicle,
                    parent,
                    desired: G::from_pose_fields(&fields?)?,
                })
            })(),
            _ => None,
        };
        order.ok_or_else(bad)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use formation_runtime::lie::Se2;

    #[test]
    fn orders_round_trip_bit_for_bit() {
        let e = Se2::new(-1.25, 2.0 / 3.0, 0.1149);
        let orders = [
            Order::Reparent {
                vehicle: "v4".into(),
                parent: "v1".into(),
                desired: e,
            },
            Order::Start(123),
            Order::Lost("v3".into()),
            Order::Allow(42),
            Order::Finish,
            Order::Cut(1000),
        ];
        for order in orders {
            assert_eq!(order.to_string().parse::<Order<Se2>>(), Ok(order));
        }
        assert!("reparent v4 v1 1 2".parse::<Order<Se2>>().is_err());
        assert!("start soon".parse::<Order<Se2>>().is_err());
        assert!("bogus".parse::<Order<Se2>>().is_err());
    }

    #[test]
    fn agent_lines_round_trip() {
        let lines = [
            AgentLine::Ready,
            AgentLine::Done,
            AgentLine::Resumed {
                step: 7,
                at_ns: u64::MAX,
            },
            AgentLine::Progress {
                done: 10,
                total: 1001,
            },
        ];
        for line in lines {
            assert_eq!(line.to_string().parse::<AgentLine>(), Ok(line));
        }
        assert_eq!(
            "resumed 7".parse::<AgentLine>(),
            Err(BadLine("resumed 7".into()))
        );
        assert!("progress 1".parse::<AgentLine>().is_err());
        assert!("hello".parse::<AgentLine>().is_err());
    }
}
