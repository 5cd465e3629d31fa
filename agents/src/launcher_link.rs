//! The agent's side of the launcher's control pipe (stdin/stdout, one line each).
//!
//! Agent to launcher: `ready` once its ports are connected, `resumed <step>` after a
//! restarted agent published again, `progress <done> <total>` (monitor), `done`.
//! Launcher to agent: `start <ns>` (the common CLOCK_MONOTONIC start instant),
//! `reparent <vehicle> <parent> <x> <y> <cos> <sin>` (new parent and e*), `lost <id>`.
//! A closed stdin means the launcher is gone: the agent exits at once.

use crate::AgentError;
use formation_runtime::lie::Se2;
use std::io::{BufRead, Write};
use std::sync::mpsc::{self, Receiver};

/// What the launcher tells a running agent.
#[derive(Debug, Clone, PartialEq)]
pub enum Order {
    Start(u64),
    /// `vehicle` now follows `parent` with desired configuration `desired`.
    Reparent {
        vehicle: String,
        parent: String,
        desired: Se2,
    },
    /// `id` died for good (reparent policy).
    Lost(String),
    /// Deterministic fault injection: the reference may publish up to this step.
    Allow(u64),
    /// The monitor has every state: the agent may tear down and exit.
    Finish,
}

/// Exit code of an agent whose launcher vanished.
pub const ORPHANED: i32 = 4;

pub struct LauncherLink {
    orders: Receiver<Order>,
}

impl LauncherLink {
    /// Starts reading orders from stdin in a thread of their own.
    pub fn connect() -> Result<LauncherLink, AgentError> {
        let (tx, orders) = mpsc::channel();
        std::thread::Builder::new()
            .name("launcher-link".into())
            .spawn(move || {
                for line in std::io::stdin().lock().lines() {
                    let Ok(line) = line else { break };
                    if let Some(order) = parse(&line) {
                        if tx.send(order).is_err() {
                            return;
                        }
                    }
                }
                // The launcher closed our stdin: it is gone, and so are we.
                std::process::exit(ORPHANED);
            })
            .map_err(|e| AgentError::Setup(format!("cannot start the launcher link: {e}")))?;
        Ok(LauncherLink { orders })
    }

    /// Tells the launcher this agent is connected and waits for the common start instant.
    pub fn ready_then_wait_for_start(&self, pending: &mut Vec<Order>) -> Result<u64, AgentError> {
        say("ready")?;
        loop {
            match self.orders.recv() {
                Ok(Order::Start(ns)) => return Ok(ns),
                Ok(other) => pending.push(other),
                Err(_) => {
                    return Err(AgentError::Protocol(
                        "the launcher link closed before `start`".into(),
                    ));
                }
            }
        }
    }

    /// Orders received since the last call.
    pub fn poll(&self) -> Vec<Order> {
        self.orders.try_iter().collect()
    }

    /// After its last state, an agent keeps its ports (and the CPU free of its
    /// teardown) until the monitor has recorded everything, or `timeout`.
    pub fn linger(&self, timeout: std::time::Duration) {
        let until = std::time::Instant::now() + timeout;
        while let Some(left) = until.checked_duration_since(std::time::Instant::now()) {
            match self.orders.recv_timeout(left) {
                Ok(Order::Finish) | Err(_) => return,
                Ok(_) => {}
            }
        }
    }

    /// Waits up to `timeout` for the next order.
    pub fn next(&self, timeout: std::time::Duration) -> Option<Order> {
        self.orders.recv_timeout(timeout).ok()
    }
}

fn parse(line: &str) -> Option<Order> {
    let mut words = line.split_whitespace();
    match words.next()? {
        "start" => words.next()?.parse().ok().map(Order::Start),
        "lost" => words.next().map(|id| Order::Lost(id.to_string())),
        "allow" => words.next()?.parse().ok().map(Order::Allow),
        "finish" => Some(Order::Finish),
        "reparent" => {
            let vehicle = words.next()?.to_string();
            let parent = words.next()?.to_string();
            let mut n = || words.next().and_then(|w| w.parse::<f64>().ok());
            let (x, y, cos, sin) = (n()?, n()?, n()?, n()?);
            Some(Order::Reparent {
                vehicle,
                parent,
                desired: Se2 { cos, sin, x, y },
            })
        }
        _ => None,
    }
}

/// The `reparent` line for the launcher to send (floats round-trip exactly).
pub fn reparent_line(vehicle: &str, parent: &str, desired: &Se2) -> String {
    format!(
        "reparent {vehicle} {parent} {} {} {} {}",
        desired.x, desired.y, desired.cos, desired.sin
    )
}

/// Writes one line to the launcher.
pub fn say(line: &str) -> Result<(), AgentError> {
    let mut out = std::io::stdout().lock();
    writeln!(out, "{line}")
        .and_then(|()| out.flush())
        .map_err(AgentError::LauncherLink)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reparent_orders_round_trip_bit_for_bit() {
        let e = Se2::new(-1.25, 2.0 / 3.0, 0.1149);
        let order = parse(&reparent_line("v4", "v1", &e)).expect("parses");
        assert_eq!(
            order,
            Order::Reparent {
                vehicle: "v4".into(),
                parent: "v1".into(),
                desired: e
            }
        );
        assert_eq!(parse("start 123"), Some(Order::Start(123)));
        assert_eq!(parse("lost v3"), Some(Order::Lost("v3".into())));
        assert_eq!(parse("allow 42"), Some(Order::Allow(42)));
        assert_eq!(parse("reparent v4 v1 1 2"), None);
        assert_eq!(parse("bogus"), None);
    }
}
