//! A vehicle whose body is a real robot, reached over ROS 2 (a vehicle's `ros2` key):
//! where it takes its velocity commands and where it reports its pose. The link
//! itself (rmw_zenoh's wire format on Zenoh) is the agents'; this is what the
//! scenario says of it.

use formation_lie::LieGroup;
use serde::{Deserialize, Serialize};

/// The message a robot takes its commands in (REP 103: body frame, x forward).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum CmdType {
    /// `geometry_msgs/msg/Twist`.
    Twist,
    /// `geometry_msgs/msg/TwistStamped`.
    TwistStamped,
}

/// The message a robot reports its pose in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum PoseType {
    /// `nav_msgs/msg/Odometry` (its twist carries the pose to the step's time).
    Odometry,
    /// `geometry_msgs/msg/PoseStamped` (carried with the vehicle's last command).
    PoseStamped,
}

/// How the robot's side names its topics on Zenoh.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum KeyStyle {
    /// rmw_zenoh (ROS 2 Jazzy's Zenoh middleware): `<domain>/<topic>/<type>/<hash>`,
    /// every sample with its attachment, liveliness tokens for the graph.
    RmwZenoh,
    /// `zenoh-bridge-ros2dds` (DDS robots behind the bridge): the topic alone,
    /// `robot1/cmd_vel`, plain CDR, no attachment, no tokens (the bridge makes the
    /// DDS entities).
    Ros2Dds,
}

/// A ROS 2 robot's topics and the vehicle's rules for it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(bound(
    serialize = "G: Serialize, G::Tangent: Serialize",
    deserialize = "G: Deserialize<'de>, G::Tangent: Deserialize<'de>"
))]
pub struct Ros2Robot<G: LieGroup> {
    /// The robot's namespace, `/` then names (`/robot1`); `/<id>` by default.
    pub namespace: String,
    /// The command topic, relative to the namespace unless it starts with `/`.
    pub cmd: String,
    pub cmd_type: CmdType,
    /// The pose topic, relative to the namespace unless it starts with `/`.
    pub pose: String,
    pub pose_type: PoseType,
    /// `ROS_DOMAIN_ID` (0 to 232; rmw_zenoh's keys only: the bridge's domain is its
    /// own configuration).
    pub domain: u32,
    /// `keys = "rmw_zenoh"` (the default) or `"ros2dds"`.
    pub keys: KeyStyle,
    /// The robot's odometry frame in the formation's world frame: a reported pose
    /// `p` is the world pose `frame p`.
    pub frame: G,
    /// A pose older than this (s) stops the robot: zero twists until poses return.
    pub stale_after: f64,
    /// How far (the norm of log, metres and radians) the robot's first pose may be
    /// from the scenario's `pose`.
    pub start_tolerance: f64,
    /// The vehicle's `plant.max_twist` where it limits any component: every command
    /// sent is clamped to it.
    pub max_twist: Option<G::Tangent>,
}

/// `ros2 = { ... }`'s defaults (the namespace is `/<id>`).
pub const DEFAULT_CMD: &str = "cmd_vel";
pub const DEFAULT_POSE: &str = "odom";
pub const DEFAULT_STALE_AFTER: f64 = 0.2;
pub const DEFAULT_START_TOLERANCE: f64 = 0.5;
/// The largest `ROS_DOMAIN_ID` ROS 2 allows on Linux.
pub const MAX_DOMAIN: u32 = 232;

impl<G: LieGroup> Ros2Robot<G> {
    /// The command topic, fully qualified (`/robot1/cmd_vel`).
    pub fn cmd_topic(&self) -> String {
        qualified(&self.namespace, &self.cmd)
    }

    /// The pose topic, fully qualified (`/robot1/odom`).
    pub fn pose_topic(&self) -> String {
        qualified(&self.namespace, &self.pose)
    }

    /// The world pose of a pose reported in the robot's odometry frame.
    pub fn to_world(&self, reported: &G) -> G {
        self.frame.compose(reported)
    }

    /// The pose in the robot's odometry frame of a world pose.
    pub fn to_odom(&self, world: &G) -> G {
        self.frame.inverse().compose(world)
    }
}

/// A name resolved in a namespace, as ROS 2 resolves a relative topic name.
pub fn qualified(namespace: &str, name: &str) -> String {
    if name.starts_with('/') {
        name.to_string()
    } else if namespace == "/" {
        format!("/{name}")
    } else {
        format!("{namespace}/{name}")
    }
}

/// Why a ROS 2 name is not one (rcl's rules for namespaces and topic names:
/// tokens of `A-Z a-z 0-9 _` not starting with a digit, separated by single `/`).
pub fn name_problem(name: &str, absolute: bool) -> Option<String> {
    if name.is_empty() {
        return Some("is empty".into());
    }
    if absolute && !name.starts_with('/') {
        return Some("must start with '/'".into());
    }
    if name != "/" && name.ends_with('/') {
        return Some("must not end with '/'".into());
    }
    if name.contains("//") {
        return Some("must not contain '//'".into());
    }
    if let Some(c) = name
        .chars()
        .find(|&c| !(c.is_ascii_alphanumeric() || c == '_' || c == '/'))
    {
        return Some(format!(
            "contains {c:?}; ROS 2 names use only A-Z, a-z, 0-9, '_' and '/'"
        ));
    }
    if name
        .split('/')
        .any(|t| t.starts_with(|c: char| c.is_ascii_digit()))
    {
        return Some("has a part starting with a digit".into());
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use formation_lie::Se2;

    fn robot(namespace: &str, cmd: &str) -> Ros2Robot<Se2> {
        Ros2Robot {
            namespace: namespace.into(),
            cmd: cmd.into(),
            cmd_type: CmdType::Twist,
            pose: DEFAULT_POSE.into(),
            pose_type: PoseType::Odometry,
            domain: 0,
            keys: KeyStyle::RmwZenoh,
            frame: Se2::new(1.0, 2.0, 0.5),
            stale_after: DEFAULT_STALE_AFTER,
            start_tolerance: DEFAULT_START_TOLERANCE,
            max_twist: None,
        }
    }

    #[test]
    fn a_relative_topic_lies_in_the_namespace_and_an_absolute_one_does_not() {
        assert_eq!(robot("/robot1", "cmd_vel").cmd_topic(), "/robot1/cmd_vel");
        assert_eq!(robot("/", "cmd_vel").cmd_topic(), "/cmd_vel");
        assert_eq!(robot("/robot1", "/cmd").cmd_topic(), "/cmd");
        assert_eq!(robot("/a/b", "odom").pose_topic(), "/a/b/odom");
    }

    #[test]
    fn the_odometry_frame_goes_to_the_world_and_back() {
        let r = robot("/r", "cmd_vel");
        let p = Se2::new(-0.5, 0.25, 1.0);
        let w = r.to_world(&p);
        let back = r.to_odom(&w);
        assert!(Se2::norm(back.between(&p).log()) < 1e-15);
        // The origin of odom is the frame's position in the world.
        let o = r.to_world(&Se2::IDENTITY);
        assert_eq!((o.x, o.y), (1.0, 2.0));
    }

    #[test]
    fn names_that_ros_2_refuses_are_told() {
        assert_eq!(name_problem("/robot1", true), None);
        assert_eq!(name_problem("/", true), None);
        assert_eq!(name_problem("cmd_vel", false), None);
        assert!(
            name_problem("robot1", true)
                .unwrap()
                .contains("start with '/'")
        );
        assert!(name_problem("/robot1/", true).unwrap().contains("end with"));
        assert!(name_problem("/a//b", true).unwrap().contains("//"));
        assert!(name_problem("/robot-1", true).unwrap().contains("'-'"));
        assert!(name_problem("/1robot", true).unwrap().contains("digit"));
        assert!(name_problem("", false).unwrap().contains("empty"));
    }
}
