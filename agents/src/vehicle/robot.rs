//! A realtime vehicle whose body is a ROS 2 robot: each step the law runs on the
//! robot's measured pose and its command goes to the robot; a pose older than
//! `stale_after` stops the robot (a zero twist at every step until poses return),
//! and that outage is recorded. The state the vehicle publishes is what it knows:
//! the measured pose and the twist it sent.

use crate::AgentError;
use crate::ros2::RobotLink;
use crate::ros2::record::{Ages, Outage, RobotRecord};
use formation_runtime::RunGroup;
use formation_runtime::scenario::Scenario;
use formation_runtime::sim::{Stepped, Stepper};
use formation_runtime::transport::monotonic_ns;

/// How long a vehicle waits for its robot's first pose before it says it is ready
/// (the launcher has seen one from every robot before it starts any agent).
pub const FIRST_POSE_WAIT: std::time::Duration = std::time::Duration::from_secs(10);

/// The vehicle's side of its robot over a run.
pub struct RobotDriver<G: RunGroup> {
    link: RobotLink<G>,
    id: String,
    stale_ns: u64,
    /// The twist last sent.
    last_sent: G::Tangent,
    /// The outage going on: the scenario time it began.
    outage_from: Option<f64>,
    outages: Vec<Outage>,
    ages_ns: Vec<u64>,
    commands: u64,
    clamped: u64,
    stops: u64,
}

impl<G: RunGroup> RobotDriver<G> {
    pub fn new(link: RobotLink<G>, id: &str) -> Self {
        let stale_ns = (link.robot().stale_after * 1e9) as u64;
        RobotDriver {
            link,
            id: id.to_string(),
            stale_ns,
            last_sent: G::Tangent::default(),
            outage_from: None,
            outages: Vec::new(),
            ages_ns: Vec::new(),
            commands: 0,
            clamped: 0,
            stops: 0,
        }
    }

    /// Waits for the robot's first pose.
    pub fn wait_for_first_pose(&self) -> Result<(), AgentError> {
        let deadline = monotonic_ns() + FIRST_POSE_WAIT.as_nanos() as u64;
        match self.link.wait_for_pose(deadline) {
            Some(_) => Ok(()),
            None => Err(AgentError::Setup(format!(
                "robot {}: no pose on {} within {FIRST_POSE_WAIT:?}",
                self.id,
                self.link.robot().pose_topic()
            ))),
        }
    }

    /// Step `stepper.next` at time `t`: the law on the measured pose, its command
    /// sent; or, without a fresh pose, a zero twist sent and the last pose held.
    pub fn step(
        &mut self,
        stepper: &mut Stepper<G>,
        t: f64,
        parent: &G,
        parent_twist: G::Tangent,
    ) -> Result<Stepped<G>, AgentError> {
        let now = monotonic_ns();
        match self.link.measured(now, self.last_sent) {
            Some((m, age)) if age <= self.stale_ns => {
                if let Some(from) = self.outage_from.take() {
                    self.outages.push(Outage {
                        from_t: from,
                        to_t: t,
                        duration_s: t - from,
                    });
                }
                self.ages_ns.push(age);
                let s = stepper.step_on(&m, parent, parent_twist);
                let xi = self.link.clamped(s.state.twist);
                self.clamped += u64::from(xi != s.state.twist);
                self.link.send(xi)?;
                self.last_sent = xi;
                self.commands += 1;
                let mut s = s;
                s.state.twist = xi;
                Ok(s)
            }
            _ => {
                self.outage_from.get_or_insert(t);
                let zero = G::Tangent::default();
                self.link.stop()?;
                self.last_sent = zero;
                self.stops += 1;
                let held = self
                    .link
                    .newest()
                    .map_or_else(|| stepper.pose(), |p| p.world);
                Ok(stepper.hold_on(&held, zero))
            }
        }
    }

    /// The robot's newest pose (world frame), if any.
    pub fn newest_pose(&self) -> Option<G> {
        self.link.newest().map(|p| p.world)
    }

    /// Sends the zero twist.
    pub fn stop(&mut self) -> Result<(), AgentError> {
        self.last_sent = G::Tangent::default();
        self.link.stop()
    }

    /// The record of the run so far, an outage still going on ending at `t_end`.
    pub fn record(&mut self, t_end: f64) -> RobotRecord {
        let stale_at_end = self.outage_from.is_some();
        if let Some(from) = self.outage_from.take() {
            self.outages.push(Outage {
                from_t: from,
                to_t: t_end,
                duration_s: t_end - from,
            });
        }
        let counts = self.link.counts();
        let robot = self.link.robot();
        RobotRecord {
            id: self.id.clone(),
            pid: std::process::id(),
            namespace: robot.namespace.clone(),
            cmd_topic: robot.cmd_topic(),
            pose_topic: robot.pose_topic(),
            poses: counts.received,
            malformed: counts.malformed,
            wrong_type: counts.wrong_type,
            last_problem: counts.last_problem,
            commands: self.commands,
            clamped: self.clamped,
            stops: self.stops,
            outage_s: self.outages.iter().fold(0.0, |a, o| a + o.duration_s),
            outages: self.outages.clone(),
            stale_at_end,
            pose_age: Ages::of(&mut self.ages_ns),
        }
    }
}

/// Vehicle `k`'s link to its robot, if it is one: its ROS 2 session opened and a
/// zero twist sent before anything else (a restarted vehicle's robot may still
/// hold its last command). A robot in a deterministic run is refused.
pub fn open<G: RunGroup>(
    config: &crate::AgentConfig,
    scenario: &Scenario<G>,
    k: usize,
) -> Result<Option<RobotDriver<G>>, AgentError> {
    let Some(robot) = scenario.vehicles[k].ros2.as_ref() else {
        return Ok(None);
    };
    if config.mode != crate::Mode::Realtime {
        return Err(AgentError::Setup(format!(
            "vehicle {} is a ROS 2 robot: it runs in realtime launches only",
            config.id
        )));
    }
    let net = config.ros2.clone().unwrap_or_default();
    let (_session, link) = crate::ros2::robot_link::open_vehicle_link(&net, &config.id, robot)?;
    link.stop()?;
    Ok(Some(RobotDriver::new(link, &config.id)))
}
