//! The agent's side of the launcher's control pipe (stdin/stdout, one line each):
//! the agent says `ready` once its ports are connected, waits for `start <ns>`, and
//! the monitor reports `progress <steps done>` and `done`.

use crate::AgentError;
use std::io::{BufRead, Write};

/// Tells the launcher this agent is connected and waits for the common start instant
/// (CLOCK_MONOTONIC ns). A closed stdin means the launcher is gone.
pub fn ready_then_wait_for_start() -> Result<u64, AgentError> {
    say("ready")?;
    let mut line = String::new();
    std::io::stdin().lock().read_line(&mut line).map_err(AgentError::LauncherLink)?;
    let start = line
        .strip_prefix("start ")
        .and_then(|rest| rest.trim().parse::<u64>().ok());
    start.ok_or_else(|| AgentError::Protocol(format!("expected `start <ns>`, got {line:?}")))
}

/// Writes one line to the launcher.
pub fn say(line: &str) -> Result<(), AgentError> {
    let mut out = std::io::stdout().lock();
    writeln!(out, "{line}").and_then(|()| out.flush()).map_err(AgentError::LauncherLink)
}
