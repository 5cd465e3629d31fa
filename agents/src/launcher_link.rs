//! The agent's side of the launcher's control pipe (stdin/stdout, one line each; the
//! lines are [`AgentLine`] and [`Order`], see [`crate::protocol`]). A closed stdin
//! means the launcher is gone: the agent exits at once.

use crate::AgentError;
pub use crate::protocol::{AgentLine, Order};
use formation_runtime::RunGroup;
use std::io::{BufRead, Write};
use std::sync::mpsc::{self, Receiver};

/// Exit code of an agent whose launcher vanished.
pub const ORPHANED: i32 = 4;

pub struct LauncherLink<G: RunGroup> {
    orders: Receiver<Order<G>>,
}

impl<G: RunGroup> LauncherLink<G> {
    /// Starts reading orders from stdin in a thread of their own.
    pub fn connect() -> Result<LauncherLink<G>, AgentError> {
        let (tx, orders) = mpsc::channel();
        std::thread::Builder::new()
            .name("launcher-link".into())
            .spawn(move || {
                for line in std::io::stdin().lock().lines() {
                    let Ok(line) = line else { break };
                    if let Ok(order) = line.parse::<Order<G>>() {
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
    pub fn ready_then_wait_for_start(
        &self,
        pending: &mut Vec<Order<G>>,
    ) -> Result<u64, AgentError> {
        say(AgentLine::Ready)?;
        loop {
            match self.orders.recv() {
                Ok(Order::Start(ns)) => {
                    crate::cpu::mark_start();
                    return Ok(ns);
                }
                Ok(other) => pending.push(other),
                Err(_) => {
                    return Err(AgentError::Protocol(
                        "the launcher link closed before `start`".into(),
                    ));
                }
            }
        }
    }

    /// Tells the launcher this agent is connected, for an agent that waits for no start
    /// ([`crate::protocol::awaits_start`]; it marks its loop's start itself).
    pub fn ready(&self) -> Result<(), AgentError> {
        say(AgentLine::Ready)
    }

    /// Orders received since the last call.
    pub fn poll(&self) -> Vec<Order<G>> {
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
    pub fn next(&self, timeout: std::time::Duration) -> Option<Order<G>> {
        self.orders.recv_timeout(timeout).ok()
    }
}

/// Writes one line to the launcher.
pub fn say(line: AgentLine) -> Result<(), AgentError> {
    let mut out = std::io::stdout().lock();
    writeln!(out, "{line}")
        .and_then(|()| out.flush())
        .map_err(AgentError::LauncherLink)
}
