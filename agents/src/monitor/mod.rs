//! The monitor process: subscribes to every agent's state, records the run, checks
//! the terminal formation error at tf and writes the outputs. It is the only
//! process that evaluates the formation as a whole.

mod latency;
mod recorder;

use crate::config::{AgentConfig, Mode};
use crate::pacing::Pacer;
use crate::ports::{handshake, Endpoint};
use crate::topology::agents;
use crate::{launcher_link, AgentError};
use formation_runtime::record::{write_outputs, Report, RuntimeStats};
use formation_runtime::scenario::Scenario;
use formation_runtime::transport::{monotonic_ns, raise_fd_limit, StateSubscriber, Waiter};
use recorder::Recorder;
use std::time::{Duration, Instant};

/// Deterministic: how long the monitor waits without any new state before failing.
const STALL_TIMEOUT: Duration = Duration::from_secs(60);
/// Realtime: how long after the last tick the monitor keeps listening for stragglers.
const REALTIME_GRACE_NS: u64 = 1_000_000_000;

pub fn run(config: &AgentConfig, scenario: &Scenario) -> Result<(), AgentError> {
    let _ = raise_fd_limit();
    let endpoint = Endpoint::join(config)?;
    let subs = agents(scenario)
        .map(|a| endpoint.subscriber(scenario, a, config.mode))
        .collect::<Result<Vec<StateSubscriber>, _>>()?;
    let refs: Vec<&StateSubscriber> = subs.iter().collect();
    let waiter = Waiter::new(&endpoint.ns)?;
    handshake(scenario, None, &refs)?;
    let start_ns = launcher_link::ready_then_wait_for_start()?;
    let mut recorder = Recorder::new(scenario, config.mode);
    let end_ns = Pacer::new(config, scenario, start_ns, scenario.depth()).tick_ns(scenario.steps_total)
        + REALTIME_GRACE_NS;
    let mut reported = 0;
    let mut last_progress = Instant::now();
    while !recorder.complete() {
        waiter.wait(&refs, Duration::from_millis(100))?;
        let mut failure = None;
        for (a, sub) in subs.iter().enumerate() {
            sub.drain(|msg| {
                if failure.is_none() {
                    failure = recorder.record(a, msg).err();
                }
            })?;
        }
        if let Some(e) = failure {
            return Err(e);
        }
        let done = recorder.slowest();
        if done > reported {
            reported = done;
            last_progress = Instant::now();
            launcher_link::say(&format!("progress {done} {}", scenario.steps_total + 1))?;
        }
        match config.mode {
            Mode::Realtime if monotonic_ns() > end_ns => break,
            Mode::Deterministic if last_progress.elapsed() > STALL_TIMEOUT => {
                return Err(AgentError::Stalled(format!("no agent progressed for {STALL_TIMEOUT:?}")));
            }
            _ => {}
        }
    }
    let wall_s = (monotonic_ns().saturating_sub(start_ns)) as f64 * 1e-9;
    let missing_states = recorder.fill_gaps();
    let mut report = Report::evaluate(scenario, &recorder.trajectory, config.mode.name());
    report.runtime = Some(RuntimeStats {
        wall_s,
        speed: (config.mode == Mode::Realtime).then_some(config.speed),
        missing_states,
        rejected_states: recorder.rejected,
        edges: match config.mode {
            Mode::Realtime => latency::edges(scenario, &recorder.inputs),
            Mode::Deterministic => Vec::new(),
        },
    });
    write_outputs(&config.out, scenario, &recorder.trajectory, &report)?;
    launcher_link::say("done")
}
