//! Robots over ROS 2: rmw_zenoh's wire format ([`formation_ros2`]) on a Zenoh session
//! of its own, apart from a multi-host run's: one per host, the launcher's, which
//! carries every robot of the host (the vehicles never open one).
//!
//! * [`session`]: where that session connects (an rmw_zenoh router, by default
//!   `tcp/localhost:7447`) and what it may listen on;
//! * [`node`]: a ROS 2 node as rmw_zenoh declares one: its liveliness tokens, its
//!   publishers (with the attachment) and subscriptions;
//! * [`robot_link`]: the link to one robot: its newest pose in, commands out, and
//!   the zero twist that stops it;
//! * [`robot_pose`]: a pose as it goes on from the launcher to the robot's vehicle
//!   (iceoryx2, `robot/<id>/pose`);
//! * [`record`]: what a vehicle's robot saw, for the report.

pub mod node;
pub mod record;
pub mod robot_link;
pub mod robot_pose;
pub mod session;

pub use node::{Received, Ros2Node, Ros2Publisher};
pub use robot_link::RobotLink;
pub use robot_pose::RobotPose;
pub use session::Ros2Net;
