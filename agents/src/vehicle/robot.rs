//! A realtime vehicle whose body is a ROS 2 robot: each step the law runs on the
//! robot's measured pose (the newest the host's launcher passed on, on
//! `robot/<id>/pose`) and its command, clamped to `max_twist`, is the twist of the
//! state it publishes, which the launcher sends to the robot; a pose older than
//! `stale_after` stops the robot (a zero twist at every step until poses return),
//! and that outage is recorded. The state the vehicle publishes is what it knows:
//! the measured pose and the twist it commanded.

use crate::ros2::RobotPose;
use crate::ros2::record::{Ages, Outage, RobotRecord};
use crate::{AgentError, Msg};
use formation_runtime::RunGroup;
use formation_runtime::plant::Ros2Robot;
use formation_runtime::scenario::Scenario;
use formation_runtime::sim::{Stepped, Stepper};
use formation_runtime::transport::{PoseInlet, monotonic_ns};
use iceoryx2::prelude::*;

/// How long a vehicle waits for its robot's first pose before it says it is ready
/// (the launcher has seen one from every robot before it starts any agent).
pub const FIRST_POSE_WAIT: std::time::Duration = std::time::Duration::from_secs(10);

/// The vehicle's side of its robot over a run.
pub struct RobotDriver<G: RunGroup> {
    inlet: PoseInlet<Msg<G>>,
    robot: Ros2Robot<G>,
    /// The newest pose read.
    newest: Option<RobotPose<G>>,
    /// Poses used by a step.
    used: u64,
    id: String,
    stale_ns: u64,
    /// The twist last sent.
    last_sent: G::Tangent,
    /// The outage going on: the scenario time it began.
    outage_from: Option<f64>,
    outages: Vec<Outage>,
    ages_ns: Vec<u64>,
    /// Each step it stepped and the age of the pose it used (none: stale).
    step_ages: Vec<(u64, Option<u64>)>,
    commands: u64,
    clamped: u64,
    stops: u64,
}

impl<G: RunGroup> RobotDriver<G> {
    pub fn new(inlet: PoseInlet<Msg<G>>, robot: &Ros2Robot<G>, id: &str) -> Self {
        RobotDriver {
            inlet,
            robot: robot.clone(),
            newest: None,
            used: 0,
            stale_ns: (robot.stale_after * 1e9) as u64,
            id: id.to_string(),
            last_sent: G::Tangent::default(),
            outage_from: None,
            outages: Vec::new(),
            ages_ns: Vec::new(),
            step_ages: Vec::new(),
            commands: 0,
            clamped: 0,
            stops: 0,
        }
    }

    /// Reads the newest pose the launcher passed on, if a new one came.
    fn read(&mut self) -> Result<(), AgentError> {
        if let Some(m) = self.inlet.newest()? {
            // A sample that is no pose never reaches the law (the launcher sends only
            // readable ones).
            if let Some(p) = RobotPose::from_msg(&m) {
                self.newest = Some(p);
            }
        }
        Ok(())
    }

    /// Waits for the robot's first pose.
    pub fn wait_for_first_pose(&mut self) -> Result<(), AgentError> {
        let deadline = monotonic_ns() + FIRST_POSE_WAIT.as_nanos() as u64;
        loop {
            self.read()?;
            if self.newest.is_some() {
                return Ok(());
            }
            if monotonic_ns() >= deadline {
                return Err(AgentError::Setup(format!(
                    "robot {}: no pose on {} within {FIRST_POSE_WAIT:?}",
                    self.id,
                    self.robot.pose_topic()
                )));
            }
            std::thread::sleep(std::time::Duration::from_millis(2));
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
        self.read()?;
        let now = monotonic_ns();
        let measured = self.newest.map(|p| p.measured(now, self.last_sent));
        let fresh = measured.filter(|(_, age)| *age <= self.stale_ns);
        self.step_ages
            .push((stepper.next, fresh.map(|(_, age)| age)));
        match fresh {
            Some((m, age)) => {
                if let Some(from) = self.outage_from.take() {
                    self.outages.push(Outage {
                        from_t: from,
                        to_t: t,
                        duration_s: t - from,
                    });
                }
                self.ages_ns.push(age);
                self.used += 1;
                let s = stepper.step_on(&m, parent, parent_twist);
                let xi = clamped(&self.robot, s.state.twist);
                self.clamped += u64::from(xi != s.state.twist);
                self.last_sent = xi;
                self.commands += 1;
                let mut s = s;
                s.state.twist = xi;
                Ok(s)
            }
            _ => {
                self.outage_from.get_or_insert(t);
                let zero = G::Tangent::default();
                self.last_sent = zero;
                self.stops += 1;
                let held = self.newest.map_or_else(|| stepper.pose(), |p| p.world);
                Ok(stepper.hold_on(&held, zero))
            }
        }
    }

    /// The robot's newest pose (world frame), if any.
    pub fn newest_pose(&mut self) -> Result<Option<G>, AgentError> {
        self.read()?;
        Ok(self.newest.map(|p| p.world))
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
        let robot = &self.robot;
        RobotRecord {
            id: self.id.clone(),
            pid: std::process::id(),
            namespace: robot.namespace.clone(),
            cmd_topic: robot.cmd_topic(),
            pose_topic: robot.pose_topic(),
            heard: None,
            poses_used: self.used,
            commands: self.commands,
            clamped: self.clamped,
            stops: self.stops,
            outage_s: self.outages.iter().fold(0.0, |a, o| a + o.duration_s),
            outages: self.outages.clone(),
            stale_at_end,
            pose_age: Ages::of(&mut self.ages_ns),
            step_ages: self.step_ages.clone(),
        }
    }
}

/// `xi` clamped to the robot's `max_twist` (if any), component by component.
pub fn clamped<G: RunGroup>(robot: &Ros2Robot<G>, xi: G::Tangent) -> G::Tangent {
    match robot.max_twist {
        Some(max) => G::tangent_from_fn(|c| {
            let m = G::tangent_coord(max, c);
            G::tangent_coord(xi, c).clamp(-m, m)
        }),
        None => xi,
    }
}

/// Vehicle `k`'s robot, if it is one: the inlet of its poses on `node`. A robot in a
/// deterministic run is refused.
pub fn open<G: RunGroup>(
    config: &crate::AgentConfig,
    scenario: &Scenario<G>,
    k: usize,
    node: &Node<ipc::Service>,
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
    let inlet = PoseInlet::open(node, &config.id)?;
    Ok(Some(RobotDriver::new(inlet, robot, &config.id)))
}
