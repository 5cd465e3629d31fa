//! The monitor process: subscribes to every agent's state, records the run, checks
//! the terminal formation error at tf and writes the outputs. It is the only
//! process that evaluates the formation as a whole.
//!
//! It records from shared memory and, for anything shared memory did not deliver
//! (a restarted sender, or a restarted monitor), from the senders' journals, so that
//! no state is missing from the record.

mod latency;
mod recorder;
pub mod stalls;

use crate::agent_plan::Feed;
use crate::config::{AgentConfig, Mode};
use crate::cpu::{StartupPhase, mark_phase};
use crate::inbox::Inbox;
use crate::launcher_link::{AgentLine, LauncherLink, Order};
use crate::pacing::Pacer;
use crate::ports::{Endpoint, Mailbox, handshake, warm_up};
use crate::topology::agent_of;
use crate::{AgentError, Msg, launcher_link};
use formation_runtime::RunGroup;
use formation_runtime::record::{Report, RuntimeStats, write_outputs, write_realtime_outputs};
use formation_runtime::scenario::{Parent, Scenario};
use formation_runtime::sim;
use formation_runtime::transport::{
    JournalReader, StateSubscriber, Waiter, journal_path, monotonic_ns, raise_fd_limit,
};
use recorder::Recorder;
use stalls::StallClock;
use std::time::{Duration, Instant};

/// Deterministic: how long the monitor waits without any new state before failing.
const NO_PROGRESS_TIMEOUT: Duration = Duration::from_secs(120);
/// Realtime: how long after the last tick the monitor keeps listening for stragglers.
const REALTIME_GRACE_NS: u64 = 1_000_000_000;
/// Realtime: a stream is stalled after this many periods without a sample.
const REALTIME_STALL_PERIODS: f64 = 5.0;
/// Wake up at least this often (journals, orders, stalls).
const POLL: Duration = Duration::from_millis(50);
/// Realtime: progress lines to the launcher at most this often.
const PROGRESS_EVERY: Duration = Duration::from_millis(100);

pub fn run<G: RunGroup>(config: &AgentConfig, scenario: &Scenario<G>) -> Result<(), AgentError> {
    let _ = raise_fd_limit();
    // What the loop records into (the trajectory of a long run is hundreds of MB) is
    // allocated and first touched here, while the other agents start, not in the
    // run's time.
    let mut recorder = Recorder::<G>::new(scenario, config.mode == Mode::Realtime)?;
    let link = LauncherLink::<G>::connect()?;
    let endpoint = Endpoint::join(config)?;
    let feeds = Feed::every(scenario, config.mode);
    let subs = feeds
        .iter()
        .map(|feed| endpoint.monitor_subscriber(scenario, feed))
        .collect::<Result<Vec<StateSubscriber<Msg<G>>>, _>>()?;
    let refs: Vec<&StateSubscriber<Msg<G>>> = subs.iter().collect();
    let waiter = Waiter::new()?;
    mark_phase(StartupPhase::Ports);
    if !config.resume {
        let mailbox = endpoint.mailbox(scenario, Mailbox::Monitor)?;
        let publishers = subs
            .iter()
            .zip(&feeds)
            .map(|(sub, feed)| Ok((sub, endpoint.mailbox(scenario, Mailbox::Agent(feed.agent))?)))
            .collect::<Result<Vec<_>, AgentError>>()?;
        handshake(None, publishers, &mailbox)?;
    }
    mark_phase(StartupPhase::Handshake);
    warm_up(None, &refs)?;
    let mut judged = scenario.clone();
    let mut lost = vec![false; subs.len()];
    let journals = config.journal_dir();
    let mut inboxes: Vec<Inbox<Msg<G>>> = feeds
        .iter()
        .map(|feed| {
            Inbox::new(
                scenario.parent_id(feed.agent),
                &journals,
                0,
                scenario.dt,
                feed.initial,
            )
        })
        .collect();
    let mut clocks = vec![StallClock::default(); subs.len()];
    // The states one drain takes from one sender (its whole queue at most): made and
    // first touched here, as the epoll set over the senders' listeners, not in the
    // run's first wake-ups.
    let queue = feeds
        .iter()
        .map(|f| f.limits.queued_states())
        .max()
        .unwrap_or(0);
    let mut buffer: Vec<Msg<G>> =
        crate::prefault::vec(crate::prefault::states_of_run(queue, scenario.steps_total));
    if config.mode == Mode::Deterministic {
        waiter.prepare(&refs)?;
    }
    mark_phase(StartupPhase::Ready);
    let mut orders = Vec::new();
    let start_ns = link.ready_then_wait_for_start(&mut orders)?;
    let pacer = Pacer::new(config, scenario, start_ns, scenario.depth());
    let end_ns = pacer.tick_ns(scenario.steps_total) + REALTIME_GRACE_NS;
    let stall_limit = match config.mode {
        Mode::Deterministic => Duration::from_millis(scenario.supervision.stall_timeout_ms),
        Mode::Realtime => Duration::from_nanos((pacer.period_ns() * REALTIME_STALL_PERIODS) as u64),
    };
    let mut reported = 0;
    let mut last_progress = Instant::now();
    let tick = Waiter::new()?;
    let mut last_said = Instant::now();
    let drain_every = (pacer.period_ns() as u64).max(1);
    let mut next_drain = pacer.tick_ns(0);
    loop {
        for order in orders.drain(..).chain(link.poll()) {
            apply(&order, &mut judged, &mut lost);
        }
        let woken = match config.mode {
            Mode::Deterministic => waiter.wait(&refs, POLL)?,
            // Realtime: one wake-up per period on the monitor's own clock, then every
            // subscriber is drained (not a wake-up per arriving sample: 65 per tick
            // with 64 vehicles; its subscribers have no listeners). The queues hold
            // far more than a period's samples.
            Mode::Realtime => {
                let now = monotonic_ns();
                next_drain = next_drain.max(now);
                tick.wait_until::<Msg<G>>(&[], next_drain)?;
                next_drain += drain_every;
                false
            }
        };
        let now = Instant::now();
        // Realtime: when the states of this drain were taken, on the scenario's
        // timeline in ns (t0 >= 0 whenever a record is written).
        let taken_ns = (scenario.t0.max(0.0) * 1e9
            + monotonic_ns().saturating_sub(start_ns) as f64 * config.speed)
            .round() as u64;
        for (a, sub) in subs.iter().enumerate() {
            let before = recorder.counts[a];
            let mut failure = None;
            sub.drain(|msg| match config.mode {
                Mode::Deterministic => {
                    if failure.is_none() {
                        failure = inboxes[a].accept(msg, &mut buffer).err();
                    }
                }
                Mode::Realtime => recorder.record_received(a, msg, taken_ns),
            })?;
            if let Some(e) = failure {
                return Err(e);
            }
            if config.mode == Mode::Deterministic && (!woken || config.resume) {
                inboxes[a].catch_up(&mut buffer)?;
            }
            for msg in buffer.drain(..) {
                recorder.record(a, &msg);
            }
            if recorder.counts[a] > before {
                clocks[a].progressed(now);
            } else if !recorder.complete(a)
                && !lost[a]
                && could_publish(&judged, &recorder, a, config.mode, &pacer)
            {
                clocks[a].idle(now, stall_limit);
            }
        }
        let done = recorder.slowest((0..subs.len()).filter(|&a| !lost[a]));
        if config.resume && reported == 0 && done > 0 {
            launcher_link::say(AgentLine::Resumed {
                step: done,
                at_ns: monotonic_ns(),
            })?;
        }
        let all_in = (0..subs.len()).all(|a| lost[a] || recorder.complete(a));
        // Realtime: at most PROGRESS_EVERY (the launcher wakes for each line).
        // Deterministic: at every wake-up but the one that completes the record,
        // whose line waits for the last look at the queues below: it releases every
        // agent's teardown (64 processes unmapping and unlinking their memory), which
        // must not compete with that look for the cores.
        let due = config.mode == Mode::Deterministic
            || done == scenario.steps_total + 1
            || now.duration_since(last_said) >= PROGRESS_EVERY;
        let held = config.mode == Mode::Deterministic && all_in;
        if done > reported && due && !held {
            reported = done;
            last_progress = now;
            last_said = now;
            launcher_link::say(AgentLine::Progress {
                done,
                total: scenario.steps_total + 1,
            })?;
        }
        match config.mode {
            Mode::Deterministic if all_in => {
                // The record may have come from the journals before the live queues
                // were read: a late live copy is still checked against the state
                // taken (a sample that went backwards is counted).
                for (a, sub) in subs.iter().enumerate() {
                    let mut failure = None;
                    sub.drain(|msg| {
                        if failure.is_none() {
                            failure = inboxes[a].accept(msg, &mut buffer).err();
                        }
                    })?;
                    if let Some(e) = failure {
                        return Err(e);
                    }
                    buffer.clear();
                }
                break;
            }
            Mode::Realtime if all_in || monotonic_ns() > end_ns => break,
            Mode::Deterministic if last_progress.elapsed() > NO_PROGRESS_TIMEOUT => {
                return Err(AgentError::Stalled(format!(
                    "no agent progressed for {NO_PROGRESS_TIMEOUT:?}"
                )));
            }
            _ => {}
        }
    }
    crate::cpu::mark_loop_end();
    let finished = Instant::now();
    let wall_s = (monotonic_ns().saturating_sub(start_ns)) as f64 * 1e-9;
    let done = recorder.slowest((0..subs.len()).filter(|&a| !lost[a]));
    if done > reported {
        launcher_link::say(AgentLine::Progress {
            done,
            total: scenario.steps_total + 1,
        })?;
    }
    let mut missing_states = 0;
    for (a, clock) in clocks.iter_mut().enumerate() {
        let id = recorder.trajectory.ids[a].clone();
        fill_from_journal(&mut recorder, a, &journals, &id)?;
        missing_states += recorder.coast_gaps(a);
        clock.finish(finished);
    }
    // Vehicles with bodies published what they measured: their true poses follow from
    // their commands.
    let bodies = sim::true_from_published(&judged, &mut recorder.trajectory)?;
    let mut report = Report::evaluate(&judged, &recorder.trajectory, config.mode.name());
    if let Some(bodies) = &bodies {
        report.add_bodies(&judged, &recorder.trajectory, bodies);
    }
    for (k, v) in report.vehicles.iter_mut().enumerate() {
        let a = k + 1;
        v.lost = lost[a];
        v.stalls = clocks[a].stalls;
        v.stall_s = clocks[a].stalled.as_secs_f64();
        v.rejected = rejected_from(&inboxes, &recorder, a);
    }
    report.rejudge();
    report.runtime = Some(RuntimeStats {
        wall_s,
        speed: (config.mode == Mode::Realtime).then_some(config.speed),
        missing_states,
        rejected_states: recorder.rejected.iter().sum::<u64>()
            + inboxes.iter().map(|i| i.rejected).sum::<u64>(),
        edges: match config.mode {
            Mode::Realtime => latency::edges(&judged, &recorder.inputs)?,
            Mode::Deterministic => Vec::new(),
        },
    });
    match config.mode {
        Mode::Deterministic => write_outputs(
            &config.out,
            &judged,
            &recorder.trajectory,
            bodies.as_ref(),
            &report,
        )?,
        Mode::Realtime => write_realtime_outputs(
            &config.out,
            &judged,
            &recorder.trajectory,
            bodies.as_ref(),
            &recorder,
            &report,
        )?,
    }
    launcher_link::say(AgentLine::Done)
}

/// Samples of agent `a` rejected by the monitor.
fn rejected_from<G: RunGroup>(inboxes: &[Inbox<Msg<G>>], recorder: &Recorder<G>, a: usize) -> u64 {
    inboxes[a].rejected + recorder.rejected[a]
}

/// Whether agent `a` should have published more than it has. Realtime: its tick for
/// a newer step has passed. Deterministic: its parent is ahead of it, and none of its
/// subscribers lags behind it (which would mean it is blocked by back-pressure, not
/// stalled itself).
fn could_publish<G: RunGroup>(
    s: &Scenario<G>,
    r: &Recorder<G>,
    a: usize,
    mode: Mode,
    pacer: &Pacer,
) -> bool {
    if mode == Mode::Realtime {
        // Its clock says it should have published a newer step than it has.
        let due = pacer.due_step(monotonic_ns()).map(|d| d.min(s.steps_total));
        return due.is_some_and(|due| r.newest[a].is_none_or(|n| n < due));
    }
    let agent = if a == 0 {
        Parent::Reference
    } else {
        Parent::Vehicle(a - 1)
    };
    let input_ahead = match agent {
        Parent::Reference => true,
        Parent::Vehicle(k) => r.counts[s.vehicles[k].parent.agent()] > r.counts[a],
    };
    let children_caught_up = s.children(agent).all(|c| r.counts[c + 1] >= r.counts[a]);
    input_ahead && children_caught_up
}

/// Applies a supervisor's order to the tree the monitor judges.
fn apply<G: RunGroup>(order: &Order<G>, judged: &mut Scenario<G>, lost: &mut [bool]) {
    match order {
        Order::Lost(id) => {
            if let Some(Parent::Vehicle(k)) = agent_of(judged, id) {
                lost[k + 1] = true;
            }
        }
        Order::Reparent {
            vehicle,
            parent,
            desired,
        } => {
            if let (Some(Parent::Vehicle(k)), Some(p)) =
                (agent_of(judged, vehicle), agent_of(judged, parent))
            {
                judged.vehicles[k].parent = p;
                judged.vehicles[k].desired = *desired;
            }
        }
        Order::Start(_) | Order::Allow(_) | Order::Finish | Order::Cut(_) => {}
    }
}

/// Records from agent `a`'s journal every step the monitor has not received.
fn fill_from_journal<G: RunGroup>(
    r: &mut Recorder<G>,
    a: usize,
    dir: &std::path::Path,
    id: &str,
) -> Result<(), AgentError> {
    let mut journal = JournalReader::<Msg<G>>::new(&journal_path(dir, id));
    let missing: Vec<u64> = r.missing(a).collect();
    for step in missing {
        if let Some(msg) = journal.read(step, 1)?.first() {
            r.record(a, msg);
        }
    }
    Ok(())
}
