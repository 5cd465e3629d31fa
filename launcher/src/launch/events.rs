//! What the supervisor hears: lines from the agents' control pipes and deaths from
//! the reaper, on one channel.

use super::children::Ended;
use std::io::{BufRead, BufReader};
use std::process::ChildStdout;
use std::sync::mpsc::Sender;

#[derive(Debug)]
pub enum Event {
    /// A line an agent wrote on its stdout (`ready`, `progress a b`, `done`).
    Line {
        index: usize,
        /// The process that wrote it (an agent's restarts share its index).
        pid: u32,
        line: String,
    },
    Ended {
        index: usize,
        ended: Ended,
    },
}

/// Forwards every line of agent `index`'s stdout until it closes.
pub fn forward_lines(
    index: usize,
    pid: u32,
    stdout: ChildStdout,
    events: Sender<Event>,
) -> std::io::Result<()> {
    std::thread::Builder::new()
        .name(format!("agent-{index}"))
        .stack_size(64 * 1024)
        .spawn(move || {
            for line in BufReader::new(stdout).lines() {
                let Ok(line) = line else { return };
                if events.send(Event::Line { index, pid, line }).is_err() {
                    return;
                }
            }
        })?;
    Ok(())
}
