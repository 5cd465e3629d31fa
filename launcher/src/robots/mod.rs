//! The launcher's hold on a realtime run's robots (vehicles with a `ros2` key): the
//! host's one ROS 2 session, on which it waits for every robot's first pose and
//! checks it against the scenario before any agent starts, carries the robots' poses
//! to their vehicles and the vehicles' commands to the robots during the run
//! ([`bridge`]), sends a zero twist on behalf of a vehicle the moment its death is
//! seen, and stops every robot on every way the launch ends (a normal end, an abort,
//! an error, each signal the launcher handles: the [`Drop`] of [`Robots`]). What a
//! SIGKILL of the launcher itself leaves is the robot's own watchdog's (README,
//! "Real robots").

mod bridge;

use crate::exit::BadInput;
use bridge::{Bridge, Failure};
use formation_agents::AgentError;
use formation_agents::ros2::record::Heard;
use formation_agents::ros2::robot_link::vehicle_node;
use formation_agents::ros2::{RobotLink, Ros2Net};
use formation_runtime::RunGroup;
use formation_runtime::scenario::Scenario;
use formation_runtime::transport::{RunNamespace, monotonic_ns};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// How many zero twists each stop sends, and how far apart: a robot whose
/// transport drops one still gets another.
const STOP_REPEATS: usize = 3;
const STOP_SPACING: Duration = Duration::from_millis(5);

/// What the supervisor does with the robots: a dead vehicle's robot is stopped at
/// once, and a restarted vehicle's commands are sent again; a failure of the bridge
/// aborts the run.
pub trait RobotStops {
    fn vehicle_died(&self, id: &str);
    fn vehicle_restarting(&self, id: &str);
    /// Why the robots' bridge stopped working, if it did.
    fn failed(&self) -> Option<String>;
}

/// A launch without robots.
pub struct NoRobots;

impl RobotStops for NoRobots {
    fn vehicle_died(&self, _: &str) {}
    fn vehicle_restarting(&self, _: &str) {}
    fn failed(&self) -> Option<String> {
        None
    }
}

/// One robot of the host: its link, and whether its vehicle is dead (its commands
/// are then not sent: the robot was stopped on its behalf).
pub struct Entry<G: RunGroup> {
    pub id: String,
    pub link: RobotLink<G>,
    dead: Mutex<bool>,
}

impl<G: RunGroup> Entry<G> {
    fn dead(&self) -> std::sync::MutexGuard<'_, bool> {
        self.dead.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Stops the robot and sends nothing more of its vehicle's (until a restart).
    pub fn stop_for_good(&self) {
        let mut dead = self.dead();
        *dead = true;
        let _ = self.link.stop();
    }

    /// Sends the vehicle's command `xi` made at `made_rt_ns`, unless the vehicle died
    /// (the check and the send under the lock the supervisor's stop takes).
    pub fn send_for_vehicle(&self, xi: G::Tangent, made_rt_ns: i64) -> Result<(), AgentError> {
        let dead = self.dead();
        if *dead {
            return Ok(());
        }
        self.link.send_stamped(xi, made_rt_ns)
    }
}

/// Every robot of this host's part of a run.
pub struct Robots<G: RunGroup> {
    entries: Arc<[Entry<G>]>,
    bridge: Option<Bridge<G>>,
    failure: Failure,
    _session: zenoh::Session,
}

/// Why the robots could not be started with.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct SilentRobots(pub String);

impl<G: RunGroup> Robots<G> {
    /// Opens the session and a link to each robot among `ids` (this host's vehicles),
    /// and waits up to `timeout` for a pose from every one. `None` without robots.
    pub fn connect(
        net: &Ros2Net,
        s: &Scenario<G>,
        here: impl Fn(&str) -> bool,
        timeout: Duration,
    ) -> anyhow::Result<Option<Robots<G>>> {
        let robots: Vec<_> = s.robots().filter(|(_, v, _)| here(&v.id)).collect();
        if robots.is_empty() {
            return Ok(None);
        }
        let session = net.open()?;
        let mut entries = Vec::new();
        for (_, v, r) in &robots {
            // The vehicle's node, declared here on its behalf.
            let link = RobotLink::open(&session, &vehicle_node(&v.id), r)?;
            // At rest before anything else.
            link.stop()?;
            entries.push(Entry {
                id: v.id.clone(),
                link,
                dead: Mutex::new(false),
            });
        }
        let this = Robots {
            entries: entries.into(),
            bridge: None,
            failure: Failure::default(),
            _session: session,
        };
        let deadline = monotonic_ns() + timeout.as_nanos() as u64;
        let silent: Vec<String> = this
            .entries
            .iter()
            .filter(|e| e.link.wait_for_pose(deadline).is_none())
            .map(|e| format!("{} (no pose on {})", e.id, e.link.robot().pose_topic()))
            .collect();
        if !silent.is_empty() {
            return Err(SilentRobots(format!(
                "robots that never answered within {:.1} s (--join-timeout): {}; connected to {:?}{}",
                timeout.as_secs_f64(),
                silent.join(", "),
                net.connect,
                if net.listen.is_empty() {
                    String::new()
                } else {
                    format!(", listening on {:?}", net.listen)
                }
            ))
            .into());
        }
        Ok(Some(this))
    }

    /// Each robot's first pose against its vehicle's scenario pose: a robot farther
    /// than its `start_tolerance` (the norm of log of the difference) is refused, or,
    /// with `take`, its pose becomes the vehicle's initial pose. Returns the ids of
    /// the vehicles whose poses were taken.
    pub fn check_start(&self, s: &mut Scenario<G>, take: bool) -> anyhow::Result<Vec<String>> {
        let mut taken = Vec::new();
        let mut far = Vec::new();
        for Entry { id, link, .. } in self.entries.iter() {
            let Some(p) = link.newest() else { continue };
            let Some(v) = s.vehicles.iter_mut().find(|v| &v.id == id) else {
                continue;
            };
            let distance = G::norm(v.pose.between(&p.world).log());
            if take {
                v.pose = p.world;
                taken.push(id.clone());
            } else if distance > link.robot().start_tolerance {
                far.push(format!(
                    "robot {id} ({}) is at {}, {distance:.4} from its scenario pose {} \
                     (start_tolerance {})",
                    link.robot().pose_topic(),
                    p.world.describe(),
                    v.pose.describe(),
                    link.robot().start_tolerance
                ));
            }
        }
        if !far.is_empty() {
            return Err(BadInput(format!(
                "{}; move the robots there, or launch with --ros2-take-poses to start from \
                 where they are",
                far.join("; ")
            ))
            .into());
        }
        Ok(taken)
    }

    /// Starts carrying poses to the vehicles and commands to the robots, in the
    /// run's namespace (before any agent starts: a robot's vehicle waits for its
    /// first pose, and for this launcher's subscription to its states).
    /// `interrupted`: whether the launcher got a signal (every robot is then stopped
    /// at once).
    pub fn start_bridge(
        &mut self,
        ns: &RunNamespace,
        s: &Scenario<G>,
        interrupted: fn() -> bool,
    ) -> anyhow::Result<()> {
        let bridge = Bridge::start(
            self.entries.clone(),
            ns,
            s,
            self.failure.clone(),
            interrupted,
        )?;
        self.bridge = Some(bridge);
        Ok(())
    }

    /// Stops the bridge (before the run's namespace goes): nothing more is sent but
    /// the stops.
    pub fn stop_bridge(&mut self) {
        if let Some(mut b) = self.bridge.take() {
            b.stop();
        }
    }

    /// What came on each robot's pose topic, by vehicle id.
    pub fn heard(&self) -> Vec<(String, Heard)> {
        self.entries
            .iter()
            .map(|e| {
                let c = e.link.counts();
                let heard = Heard {
                    poses: c.received,
                    malformed: c.malformed,
                    wrong_type: c.wrong_type,
                    last_problem: c.last_problem,
                };
                (e.id.clone(), heard)
            })
            .collect()
    }

    /// Stops every robot.
    pub fn stop_all(&self) {
        for _ in 0..STOP_REPEATS {
            for e in self.entries.iter() {
                let _ = e.link.stop();
            }
            std::thread::sleep(STOP_SPACING);
        }
    }
}

impl<G: RunGroup> RobotStops for Robots<G> {
    fn vehicle_died(&self, id: &str) {
        if let Some(e) = self.entries.iter().find(|e| e.id == id) {
            e.stop_for_good();
        }
    }

    fn vehicle_restarting(&self, id: &str) {
        if let Some(e) = self.entries.iter().find(|e| e.id == id) {
            *e.dead() = false;
        }
    }

    fn failed(&self) -> Option<String> {
        self.failure
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clone()
    }
}

impl<G: RunGroup> Drop for Robots<G> {
    fn drop(&mut self) {
        self.stop_bridge();
        self.stop_all();
    }
}
