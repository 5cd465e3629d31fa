//! The launcher's hold on a realtime run's robots (vehicles with a `ros2` key): its
//! own ROS 2 session, on which it waits for every robot's first pose and checks it
//! against the scenario before any agent starts, sends a zero twist on behalf of a
//! vehicle the moment its death is seen, and stops every robot on every way the
//! launch ends (a normal end, an abort, an error, each signal the launcher handles:
//! the [`Drop`] of [`Robots`]). What a SIGKILL of the launcher itself leaves is the
//! robot's own watchdog's (README, "Real robots").

use crate::exit::BadInput;
use formation_agents::ros2::node::node_name;
use formation_agents::ros2::{RobotLink, Ros2Net};
use formation_runtime::RunGroup;
use formation_runtime::scenario::Scenario;
use formation_runtime::transport::monotonic_ns;
use std::time::Duration;

/// How many zero twists each stop sends, and how far apart: a robot whose
/// transport drops one still gets another.
const STOP_REPEATS: usize = 3;
const STOP_SPACING: Duration = Duration::from_millis(5);

/// What the supervisor does when a vehicle dies: its robot is stopped at once.
pub trait RobotStops {
    fn vehicle_died(&self, id: &str);
}

/// A launch without robots.
pub struct NoRobots;

impl RobotStops for NoRobots {
    fn vehicle_died(&self, _: &str) {}
}

/// Every robot of this host's part of a run.
pub struct Robots<G: RunGroup> {
    links: Vec<(String, RobotLink<G>)>,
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
        let mut links = Vec::new();
        for (_, v, r) in &robots {
            let node = format!("formation_launcher_{}", node_name(&v.id));
            let link = RobotLink::open(&session, &node, r)?;
            // At rest before anything else.
            link.stop()?;
            links.push((v.id.clone(), link));
        }
        let this = Robots {
            links,
            _session: session,
        };
        let deadline = monotonic_ns() + timeout.as_nanos() as u64;
        let silent: Vec<String> = this
            .links
            .iter()
            .filter(|(_, link)| link.wait_for_pose(deadline).is_none())
            .map(|(id, link)| format!("{id} (no pose on {})", link.robot().pose_topic()))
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
        for (id, link) in &self.links {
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

    /// The launcher needs no more poses once the run is on its way: only its stops.
    pub fn stop_listening(&mut self) {
        for (_, link) in &mut self.links {
            link.stop_listening();
        }
    }

    /// Stops every robot.
    pub fn stop_all(&self) {
        for _ in 0..STOP_REPEATS {
            for (_, link) in &self.links {
                let _ = link.stop();
            }
            std::thread::sleep(STOP_SPACING);
        }
    }
}

impl<G: RunGroup> RobotStops for Robots<G> {
    fn vehicle_died(&self, id: &str) {
        if let Some((_, link)) = self.links.iter().find(|(v, _)| v == id) {
            let _ = link.stop();
        }
    }
}

impl<G: RunGroup> Drop for Robots<G> {
    fn drop(&mut self) {
        self.stop_all();
    }
}
