//! One simulated robot: commands in, the plant integrated, its pose out.

use super::RobotPace;
use formation_agents::AgentError;
use formation_agents::ros2::node::{Received, Ros2Subscription, node_name, realtime_ns};
use formation_agents::ros2::{Ros2Node, Ros2Publisher};
use formation_runtime::RunGroup;
use formation_runtime::plant::{Actuator, CmdType, PoseType, Ros2Robot};
use formation_runtime::ros2::{
    Header, Odometry, PoseStamped, PoseWithCovariance, Time, Twist, TwistStamped,
    TwistWithCovariance,
};
use formation_runtime::scenario::Vehicle;
use formation_runtime::transport::monotonic_ns;
use serde::Serialize;
use std::sync::{Arc, Mutex};

/// What reached the robot, for its report.
#[derive(Debug, Clone, Default)]
struct Inbox<T> {
    /// The last command and when it arrived (CLOCK_MONOTONIC ns).
    last: Option<(T, u64)>,
    commands: u64,
    malformed: u64,
    wrong_type: u64,
    /// CLOCK_MONOTONIC / CLOCK_REALTIME of the last nonzero command, and of the first
    /// zero command after it.
    last_nonzero: Option<(u64, i64)>,
    first_zero_after: Option<(u64, i64)>,
    /// Every time a zero command followed a nonzero one (the first [`MAX_STOPS`]).
    stops: Vec<(u64, i64)>,
    /// Each command's CLOCK_REALTIME receipt minus its attachment's source timestamp
    /// (ns; the first [`MAX_LATENCIES`]): its latency, for a robot on the
    /// commander's machine.
    latencies: Vec<i64>,
}

/// How many command latencies a robot keeps.
const MAX_LATENCIES: usize = 1_000_000;

/// How many stops a robot's report lists.
const MAX_STOPS: usize = 1000;

enum Poses {
    Odometry(Ros2Publisher<Odometry>),
    Stamped(Ros2Publisher<PoseStamped>),
}

/// A robot's account of its run (`formation robot --report`).
#[derive(Debug, Clone, Serialize)]
pub struct RobotReport {
    pub id: String,
    pub namespace: String,
    pub commands: u64,
    pub malformed: u64,
    pub wrong_type: u64,
    /// Times the watchdog stopped the robot (its last command too old).
    pub watchdog_stops: u64,
    pub poses_published: u64,
    /// CLOCK_MONOTONIC and CLOCK_REALTIME ns of the last nonzero command received,
    /// and of the first zero command received after it (`null`: none).
    pub last_nonzero_ns: Option<(u64, i64)>,
    pub first_zero_after_ns: Option<(u64, i64)>,
    /// Every zero command received after a nonzero one (a stop), as above.
    pub stops_ns: Vec<(u64, i64)>,
    /// The world pose at the end, as SE(2) `(x, y, theta)` or SE(3) text.
    pub final_pose: String,
}

/// One simulated robot.
pub struct SimRobot<G: RunGroup> {
    id: String,
    robot: Ros2Robot<G>,
    actuator: Actuator<G>,
    /// The body's disturbance, which its odometry reports as motion.
    disturbance: G::Tangent,
    inbox: Arc<Mutex<Inbox<G::Tangent>>>,
    poses: Poses,
    pace: RobotPace,
    watchdog_stops: u64,
    stopped_by_watchdog: bool,
    published: u64,
    pose: G,
    _commands: Ros2Subscription,
    _node: Ros2Node,
}

fn keep<T: Copy + PartialEq + Default>(inbox: &Mutex<Inbox<T>>, r: Received<T>) {
    let mut i = inbox.lock().unwrap_or_else(|e| e.into_inner());
    match r {
        Received::Message {
            msg,
            received_ns,
            attachment,
        } => {
            i.commands += 1;
            let times = (received_ns, realtime_ns());
            if i.latencies.len() < MAX_LATENCIES {
                i.latencies.push(times.1 - attachment.source_timestamp);
            }
            if msg == T::default() {
                if i.last_nonzero.is_some() && i.first_zero_after.is_none() {
                    i.first_zero_after = Some(times);
                    if i.stops.len() < MAX_STOPS {
                        i.stops.push(times);
                    }
                }
            } else {
                i.last_nonzero = Some(times);
                i.first_zero_after = None;
            }
            i.last = Some((msg, received_ns));
        }
        Received::Malformed(_) => i.malformed += 1,
        Received::WrongType(_) => i.wrong_type += 1,
    }
}

impl<G: RunGroup> SimRobot<G> {
    /// Vehicle `v`'s robot at its scenario pose, at rest.
    pub fn new(
        session: &zenoh::Session,
        v: &Vehicle<G>,
        robot: &Ros2Robot<G>,
        pace: RobotPace,
    ) -> Result<Self, AgentError> {
        let node = Ros2Node::declare(
            session,
            robot.domain,
            &robot.namespace,
            &format!("robot_{}", node_name(&v.id)),
            robot.keys,
        )?;
        let inbox: Arc<Mutex<Inbox<G::Tangent>>> = Arc::default();
        let cmd = robot.cmd_topic();
        let commands = match robot.cmd_type {
            CmdType::Twist => {
                let inbox = inbox.clone();
                node.subscribe::<Twist>(&cmd, move |r| {
                    keep(&inbox, r.map(|t| G::from_ros_twist(t)))
                })?
            }
            CmdType::TwistStamped => {
                let inbox = inbox.clone();
                node.subscribe::<TwistStamped>(&cmd, move |r| {
                    keep(&inbox, r.map(|t| G::from_ros_twist(&t.twist)))
                })?
            }
        };
        let pose_topic = robot.pose_topic();
        let poses = match robot.pose_type {
            PoseType::Odometry => Poses::Odometry(node.publisher(&pose_topic)?),
            PoseType::PoseStamped => Poses::Stamped(node.publisher(&pose_topic)?),
        };
        let dt = 1.0 / pace.rate;
        Ok(SimRobot {
            id: v.id.clone(),
            robot: robot.clone(),
            actuator: Actuator::new(v.plant, &v.id, v.pose, dt),
            disturbance: v.plant.disturbance,
            inbox,
            poses,
            pace,
            watchdog_stops: 0,
            stopped_by_watchdog: false,
            published: 0,
            pose: v.pose,
            _commands: commands,
            _node: node,
        })
    }

    /// One period: the pose now published, then the command (or zero, if the last
    /// one is older than the watchdog allows) applied over the period.
    pub fn tick(&mut self) -> Result<(), AgentError> {
        let now = monotonic_ns();
        let timeout_ns = (self.pace.cmd_timeout * 1e9) as u64;
        let last = self.inbox.lock().unwrap_or_else(|e| e.into_inner()).last;
        let command = match last {
            Some((xi, at)) if now.saturating_sub(at) <= timeout_ns => {
                self.stopped_by_watchdog = false;
                xi
            }
            Some((xi, _)) => {
                // A robot already told to stop is not stopped by its watchdog.
                if !self.stopped_by_watchdog && xi != G::Tangent::default() {
                    self.watchdog_stops += 1;
                    self.stopped_by_watchdog = true;
                }
                G::Tangent::default()
            }
            None => G::Tangent::default(),
        };
        let applied = self.actuator.apply(command);
        self.pose = applied.pose;
        let moving = applied.applied + self.disturbance;
        self.publish(&applied.pose, moving)?;
        Ok(())
    }

    fn publish(&mut self, world: &G, twist: G::Tangent) -> Result<(), AgentError> {
        let odom = self.robot.to_odom(world).to_ros_pose();
        let header = Header {
            stamp: Time::from_ns(realtime_ns()),
            frame_id: "odom".into(),
        };
        match &self.poses {
            Poses::Odometry(p) => p.put(&Odometry {
                header,
                child_frame_id: "base_link".into(),
                pose: PoseWithCovariance {
                    pose: odom,
                    ..PoseWithCovariance::default()
                },
                twist: TwistWithCovariance {
                    twist: G::to_ros_twist(twist),
                    ..TwistWithCovariance::default()
                },
            })?,
            Poses::Stamped(p) => p.put(&PoseStamped { header, pose: odom })?,
        }
        self.published += 1;
        Ok(())
    }

    /// Its account so far.
    pub fn report(&self) -> RobotReport {
        let i = self.inbox.lock().unwrap_or_else(|e| e.into_inner());
        RobotReport {
            id: self.id.clone(),
            namespace: self.robot.namespace.clone(),
            commands: i.commands,
            malformed: i.malformed,
            wrong_type: i.wrong_type,
            watchdog_stops: self.watchdog_stops,
            poses_published: self.published,
            last_nonzero_ns: i.last_nonzero,
            first_zero_after_ns: i.first_zero_after,
            stops_ns: i.stops.clone(),
            final_pose: self.pose.describe(),
        }
    }

    /// Each command's latency so far (ns, see [`Inbox`]).
    pub fn command_latencies(&self) -> Vec<i64> {
        self.inbox
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .latencies
            .clone()
    }

    pub fn id(&self) -> &str {
        &self.id
    }

    pub fn robot(&self) -> &Ros2Robot<G> {
        &self.robot
    }
}
