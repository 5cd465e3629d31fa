//! The link to a robot on a ROS 2 session: the robot's newest pose in (Odometry or
//! PoseStamped, in the robot's odometry frame, brought to the world frame), each one
//! also handed to a sink (the host's launcher forwards it to the vehicle, see
//! [`super::robot_pose`]), velocity commands out (Twist or TwistStamped), and the
//! zero twist that stops the robot.
//!
//! Each pose is of the time of its stamp (its header's, or the attachment's when the
//! header has none) when that is plausible on this machine's clock, and of its
//! arrival otherwise ([`PoseSample::measured_ns`]).

use super::node::{Received, Ros2Node, Ros2Publisher, Ros2Subscription, node_name, realtime_ns};
use crate::AgentError;
use formation_runtime::RunGroup;
use formation_runtime::plant::{CmdType, PoseType, Ros2Robot};
use formation_runtime::ros2::{
    Header, Message, Odometry, PoseStamped, RobotGroup, Time, Twist, TwistStamped,
};
use formation_runtime::transport::monotonic_ns;
use std::sync::{Arc, Mutex};

/// One pose the robot reported, in the world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseSample<G: RobotGroup> {
    pub world: G,
    /// Its body twist (Odometry), if the message has one.
    pub twist: Option<G::Tangent>,
    /// When it arrived (CLOCK_MONOTONIC ns).
    pub received_ns: u64,
    /// Its stamp (ns since the Unix epoch; 0 if none).
    pub stamp_ns: i64,
    /// CLOCK_REALTIME when it arrived.
    pub received_rt_ns: i64,
}

impl<G: RobotGroup> PoseSample<G> {
    /// When the pose was taken, on this machine's CLOCK_MONOTONIC: its stamp where
    /// that is on this clock's side of the arrival and less than a second before it
    /// (a robot on another machine with a clock ahead or far behind: its arrival).
    pub fn measured_ns(&self) -> u64 {
        let transit = self.received_rt_ns - self.stamp_ns;
        if self.stamp_ns > 0 && (0..1_000_000_000).contains(&transit) {
            self.received_ns.saturating_sub(transit as u64)
        } else {
            self.received_ns
        }
    }
}

/// What is done with each readable pose as it arrives.
pub type PoseSink<G> = Box<dyn FnMut(&PoseSample<G>) + Send>;

/// What the subscription has seen.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct PoseCounts {
    pub received: u64,
    /// Samples of the pose type that could not be read (never applied).
    pub malformed: u64,
    /// Samples of another type on the pose topic.
    pub wrong_type: u64,
    /// The last reason a sample was not applied.
    pub last_problem: Option<String>,
}

struct Shared<G: RobotGroup> {
    newest: Option<PoseSample<G>>,
    counts: PoseCounts,
    sink: Option<PoseSink<G>>,
}

enum Commands {
    Twist(Ros2Publisher<Twist>),
    Stamped(Ros2Publisher<TwistStamped>),
}

/// A robot over ROS 2.
pub struct RobotLink<G: RunGroup> {
    robot: Ros2Robot<G>,
    commands: Commands,
    shared: Arc<Mutex<Shared<G>>>,
    _pose: Ros2Subscription,
    _node: Ros2Node,
}

/// The name of vehicle `id`'s node (`formation_<id>`, made a ROS 2 name).
pub fn vehicle_node(id: &str) -> String {
    format!("formation_{}", node_name(id))
}

/// Whatever ends the link's holder (the run's end, an error, a panic unwinding)
/// sends the robot a zero twist.
impl<G: RunGroup> Drop for RobotLink<G> {
    fn drop(&mut self) {
        let _ = self.stop();
    }
}

impl<G: RunGroup> RobotLink<G> {
    /// Declares on `session` node `node` in the robot's namespace, its command
    /// publisher and its pose subscription.
    pub fn open(
        session: &zenoh::Session,
        node: &str,
        robot: &Ros2Robot<G>,
    ) -> Result<Self, AgentError> {
        let node = Ros2Node::declare(session, robot.domain, &robot.namespace, node, robot.keys)?;
        let cmd_topic = robot.cmd_topic();
        let commands = match robot.cmd_type {
            CmdType::Twist => Commands::Twist(node.publisher(&cmd_topic)?),
            CmdType::TwistStamped => Commands::Stamped(node.publisher(&cmd_topic)?),
        };
        let shared = Arc::new(Mutex::new(Shared {
            newest: None,
            counts: PoseCounts::default(),
            sink: None,
        }));
        let pose_topic = robot.pose_topic();
        // Each subscription holds the robot, for its odometry frame.
        let pose = match robot.pose_type {
            PoseType::Odometry => {
                let (shared, frame) = (shared.clone(), robot.clone());
                node.subscribe::<Odometry>(&pose_topic, move |r| {
                    take(&shared, r, |m: &Odometry| {
                        let g = G::from_ros_pose(&m.pose.pose).map_err(|e| e.to_string())?;
                        let xi = G::from_ros_twist(&m.twist.twist);
                        Ok((frame.to_world(&g), Some(xi), m.header.stamp.ns()))
                    })
                })?
            }
            PoseType::PoseStamped => {
                let (shared, frame) = (shared.clone(), robot.clone());
                node.subscribe::<PoseStamped>(&pose_topic, move |r| {
                    take(&shared, r, |m: &PoseStamped| {
                        let g = G::from_ros_pose(&m.pose).map_err(|e| e.to_string())?;
                        Ok((frame.to_world(&g), None, m.header.stamp.ns()))
                    })
                })?
            }
        };
        Ok(RobotLink {
            robot: robot.clone(),
            commands,
            shared,
            _pose: pose,
            _node: node,
        })
    }

    /// Hands every readable pose from now on to `sink` as it arrives.
    pub fn forward_poses(&self, sink: PoseSink<G>) {
        self.lock().sink = Some(sink);
    }

    /// Forwards no more poses (the sink dropped).
    pub fn stop_forwarding(&self) {
        self.lock().sink = None;
    }

    /// The robot's newest pose, if any has come.
    pub fn newest(&self) -> Option<PoseSample<G>> {
        self.lock().newest
    }

    /// What the pose subscription has seen.
    pub fn counts(&self) -> PoseCounts {
        self.lock().counts.clone()
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Shared<G>> {
        self.shared.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Waits until a pose has come or CLOCK_MONOTONIC reaches `deadline_ns`.
    pub fn wait_for_pose(&self, deadline_ns: u64) -> Option<PoseSample<G>> {
        loop {
            if let Some(p) = self.newest() {
                return Some(p);
            }
            if monotonic_ns() >= deadline_ns {
                return None;
            }
            std::thread::sleep(std::time::Duration::from_millis(2));
        }
    }

    /// Sends `xi` to the robot, stamped now.
    pub fn send(&self, xi: G::Tangent) -> Result<(), AgentError> {
        self.send_stamped(xi, realtime_ns())
    }

    /// Sends `xi`, its attachment's source timestamp (and a TwistStamped's header)
    /// `made_rt_ns` (CLOCK_REALTIME ns): when its vehicle computed it.
    pub fn send_stamped(&self, xi: G::Tangent, made_rt_ns: i64) -> Result<(), AgentError> {
        let twist = G::to_ros_twist(xi);
        match &self.commands {
            Commands::Twist(p) => p.put_stamped(&twist, made_rt_ns),
            Commands::Stamped(p) => p.put_stamped(
                &TwistStamped {
                    header: Header {
                        stamp: Time::from_ns(made_rt_ns),
                        frame_id: "base_link".into(),
                    },
                    twist,
                },
                made_rt_ns,
            ),
        }
    }

    /// Sends the zero twist: the robot stops.
    pub fn stop(&self) -> Result<(), AgentError> {
        self.send(G::Tangent::default())
    }

    /// The robot as the scenario gives it.
    pub fn robot(&self) -> &Ros2Robot<G> {
        &self.robot
    }
}

/// Keeps the newest readable sample, counting the others.
fn take<G: RobotGroup, M: Message>(
    shared: &Mutex<Shared<G>>,
    received: Received<M>,
    read: impl Fn(&M) -> Result<(G, Option<G::Tangent>, i64), String>,
) {
    let received_rt_ns = realtime_ns();
    let mut s = shared.lock().unwrap_or_else(|e| e.into_inner());
    match received {
        Received::Message {
            msg,
            attachment,
            received_ns,
        } => match read(&msg) {
            Ok((world, twist, header_ns))
                if world.is_finite()
                    && twist.is_none_or(|xi| {
                        (0..G::DIM).all(|c| G::tangent_coord(xi, c).is_finite())
                    }) =>
            {
                s.counts.received += 1;
                let stamp_ns = if header_ns > 0 {
                    header_ns
                } else {
                    attachment.source_timestamp
                };
                let sample = PoseSample {
                    world,
                    twist,
                    received_ns,
                    stamp_ns,
                    received_rt_ns,
                };
                s.newest = Some(sample);
                if let Some(sink) = &mut s.sink {
                    sink(&sample);
                }
            }
            Ok(_) => {
                s.counts.malformed += 1;
                s.counts.last_problem = Some("a pose or twist that is not finite".into());
            }
            Err(e) => {
                s.counts.malformed += 1;
                s.counts.last_problem = Some(format!("its pose: {e}"));
            }
        },
        Received::Malformed(why) => {
            s.counts.malformed += 1;
            s.counts.last_problem = Some(why);
        }
        Received::WrongType(type_name) => {
            s.counts.wrong_type += 1;
            s.counts.last_problem = Some(format!(
                "a {type_name} on the pose topic, which carries {}",
                M::DDS_NAME
            ));
        }
    }
}
