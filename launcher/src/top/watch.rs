//! A live run as `formation top` follows it: one observer port per agent, what each
//! agent's states say ([`Track`]), each vehicle's formation error against its
//! parent at the same step, and the supervisor's live record. Written once over the
//! group ([`TopGroup`]): SE(2) and SE(3) runs are watched alike.

use super::faults::Supervision;
use super::group::TopGroup;
use super::snapshot::{AgentView, Progress, Snapshot};
use super::track::Track;
use crate::attach::{LiveRun, ObserverPorts};
use crate::exit::BadInput;
use anyhow::Context;
use formation_agents::{Mode, Role};
use formation_runtime::control::kinematics::formation_error;
use formation_runtime::scenario::Scenario;
use formation_runtime::transport::{StateSample, iceoryx2};
use iceoryx2::prelude::{Node, ipc};
use std::time::{Duration, Instant};

/// Realtime: a stream is stalled after this many periods without a state (the
/// monitor's rule).
const REALTIME_STALL_PERIODS: f64 = 5.0;
/// How far back a vehicle's states are searched for one whose parent state of the
/// same step is still kept.
const ERROR_SEARCH: usize = 64;

/// One agent of the run.
#[derive(Debug)]
struct Watched<G: TopGroup> {
    id: String,
    role: Role,
    /// Its parent's index among the watched agents (a vehicle whose parent is
    /// watched), and e*.
    judged: Option<(usize, G)>,
    parent: Option<String>,
    track: Track<G>,
    /// (step, |log(e*^-1 g_parent^-1 g)|) at the newest step both states are known.
    error: Option<(u64, f64)>,
}

/// Everything `top` holds of one run.
pub struct Watch<G: TopGroup> {
    pub run: LiveRun,
    scenario: Scenario<G>,
    agents: Vec<Watched<G>>,
    // The ports before the node they were opened in: fields drop in declaration order.
    ports: ObserverPorts<G::Msg>,
    node: Node<ipc::Service>,
    supervision: Supervision,
    stall_limit: Duration,
    ended: bool,
}

impl<G: TopGroup> Watch<G> {
    /// Attaches to the live run in `run`'s folder, whose scenario.toml, read as
    /// `scenario`, gives the tree and e*. Nothing is opened yet: [`Watch::poll`] opens
    /// the ports.
    pub fn attach(run: LiveRun, scenario: Scenario<G>) -> anyhow::Result<Watch<G>> {
        let file = scenario.source.clone();
        let att = &run.attachment;
        let mut agents: Vec<Watched<G>> = Vec::new();
        for a in att.agents.iter().filter(|a| a.services.observer.is_some()) {
            let role = if a.parent.is_none() {
                Role::Reference
            } else {
                Role::Vehicle
            };
            agents.push(Watched {
                id: a.id.clone(),
                role,
                judged: None,
                parent: a.parent.clone(),
                track: Track::default(),
                error: None,
            });
        }
        if agents.is_empty() {
            return Err(BadInput(format!(
                "{}: no observer service to attach to (launched with --observers 0)",
                run.file().display()
            ))
            .into());
        }
        for i in 0..agents.len() {
            let Some(v) = scenario.vehicles.iter().find(|v| v.id == agents[i].id) else {
                continue;
            };
            let parent = scenario.parent_id(v.parent);
            agents[i].judged = agents
                .iter()
                .position(|a| a.id == parent)
                .map(|p| (p, v.desired));
            if agents[i].parent.as_deref() != Some(parent) {
                return Err(BadInput(format!(
                    "{}: {} follows {}, but {} says it follows {parent}",
                    run.file().display(),
                    agents[i].id,
                    agents[i].parent.as_deref().unwrap_or("nobody"),
                    file.display()
                ))
                .into());
            }
        }
        run.ensure_live()?;
        // The run's files are removed at its end, possibly before this reader lets go
        // of them; iceoryx2 would warn about each one it finds gone.
        iceoryx2::prelude::set_log_level(iceoryx2::prelude::LogLevel::Error);
        let node = run.ns.attach_node("top").context("attaching to the run")?;
        let ports = ObserverPorts::new(agents.iter().map(|a| a.id.as_str()), att.observers);
        let stall_limit = match run.mode {
            Some(Mode::Deterministic) => {
                Duration::from_millis(scenario.supervision.stall_timeout_ms)
            }
            _ => Duration::from_secs_f64(
                REALTIME_STALL_PERIODS * scenario.dt / run.speed.unwrap_or(1.0),
            ),
        };
        let supervision = Supervision::of(&run.dir);
        Ok(Watch {
            run,
            scenario,
            agents,
            ports,
            node,
            supervision,
            stall_limit,
            ended: false,
        })
    }

    /// Opens the ports not open yet and reads every queue. Returns whether the run
    /// goes on (once it has ended, what the open ports still held has been read and
    /// nothing more is).
    pub fn poll(&mut self) -> anyhow::Result<bool> {
        if self.ended {
            return Ok(false);
        }
        // Once the launcher has removed the run's folder no port is opened, but the
        // ports already open are read once more: their queues hold the run's last
        // steps, sent before the end (the mapped memory outlives the files).
        let live = self.run.ns.root().is_dir();
        if live {
            if let Err(e) = self.ports.attach(&self.node) {
                if self.run.ns.root().is_dir() {
                    return Err(e);
                }
            }
        }
        let now = Instant::now();
        let mut took = vec![false; self.agents.len()];
        // Input ages and deadline misses mean something in realtime only.
        let realtime = self.run.mode != Some(Mode::Deterministic);
        for (i, a) in self.agents.iter_mut().enumerate() {
            let paced = realtime && a.role == Role::Vehicle;
            let track = &mut a.track;
            self.ports.drain(i, |m| took[i] |= track.take(m, paced));
        }
        let newest = |a: &Watched<G>| a.track.newest.map(|m| m.step());
        let furthest = self.agents.iter().filter_map(newest).max();
        for i in 0..self.agents.len() {
            let own = newest(&self.agents[i]);
            let ahead = if realtime {
                furthest
            } else {
                self.agents[i]
                    .judged
                    .and_then(|(p, _)| newest(&self.agents[p]))
            };
            let due = ahead.is_some_and(|a| own.is_none_or(|o| o < a));
            let limit = self.stall_limit;
            self.agents[i].track.clock(took[i], due, now, limit);
            if took[i] || self.agents[i].judged.is_some_and(|(p, _)| took[p]) {
                self.agents[i].error = self.error_of(i).or(self.agents[i].error);
            }
        }
        if !live {
            self.end();
        }
        Ok(live)
    }

    /// Vehicle `i`'s error at the newest of its recent steps whose parent state is kept.
    fn error_of(&self, i: usize) -> Option<(u64, f64)> {
        let (p, desired) = self.agents[i].judged?;
        let parent = &self.agents[p].track;
        self.agents[i]
            .track
            .steps_newest_first()
            .take(ERROR_SEARCH)
            .find_map(|(step, own)| {
                let at = parent.pose_at(step)?;
                Some((step, formation_error(&desired, &at, &own)))
            })
    }

    /// Whether the run has ended (seen by [`Watch::poll`] or [`Watch::refresh`]).
    pub fn ended(&self) -> bool {
        self.ended
    }

    /// Whether every agent has been seen at least once, and every vehicle judged
    /// (its state and its parent's of one step read: it has an error).
    pub fn complete(&self) -> bool {
        self.agents
            .iter()
            .all(|a| a.track.states > 0 && (a.judged.is_none() || a.error.is_some()))
    }

    /// Looks whether the run is still live and reads the supervisor's record again.
    pub fn refresh(&mut self) {
        self.supervision.refresh();
        if !self.run.is_live() {
            // What the queues still hold was sent before the end (the last steps):
            // read it before the ports go. A failure here only loses those states.
            let _ = self.poll();
            self.end();
        }
    }

    /// The run ended: every port and the node go (the launcher removes the run's
    /// folder; a node kept would leave its files behind).
    fn end(&mut self) {
        self.ended = true;
        self.ports.close();
    }

    /// What is known now.
    pub fn snapshot(&self) -> Snapshot {
        let s = &self.scenario;
        let step = self
            .agents
            .iter()
            .filter_map(|a| a.track.newest.map(|m| m.step()))
            .max();
        let t = step.map(|i| s.time(i));
        let share = |until: f64| t.map_or(0.0, |t| ((t - s.t0) / (until - s.t0)).clamp(0.0, 1.0));
        let agents = self
            .agents
            .iter()
            .enumerate()
            .map(|(i, a)| {
                let ages = a.track.age_percentiles();
                AgentView {
                    id: a.id.clone(),
                    role: a.role,
                    parent: a.parent.clone(),
                    port: self.ports.state(i),
                    step: a.track.newest.map(|m| m.step()),
                    t: a.track.newest.map(|m| m.t()),
                    twist: a.track.twist().map(G::body_twist),
                    error: a.error.map(|(_, e)| e),
                    error_step: a.error.map(|(step, _)| step),
                    input_age_p50_ns: ages.map(|(p50, _)| p50),
                    input_age_p99_ns: ages.map(|(_, p99)| p99),
                    deadline_misses: a.track.deadline_misses,
                    states: a.track.states,
                    rejected: a.track.rejected,
                    restarts: self.supervision.restarts(&a.id),
                    stalls: a.track.stalls.stalls,
                    publisher_returns: self.ports.returns(i),
                }
            })
            .collect();
        Snapshot {
            run_dir: self.run.dir.display().to_string(),
            run_id: self.run.ns.id().to_string(),
            scenario: s.name.clone(),
            mode: self.run.mode,
            speed: self.run.speed,
            complete: self.complete(),
            ended: self.ended,
            tolerance: s.tolerance,
            twist_columns: G::TWIST_COLUMNS,
            progress: Progress {
                step,
                t,
                t0: s.t0,
                tf: s.tf,
                t_end: s.t_end,
                steps_total: s.steps_total,
                to_tf: share(s.tf),
                to_t_end: share(s.t_end),
            },
            agents,
            faults: self.supervision.faults().to_vec(),
        }
    }
}

impl<G: TopGroup> Drop for Watch<G> {
    fn drop(&mut self) {
        self.ports.close();
    }
}
