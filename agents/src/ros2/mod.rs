//! Robots over ROS 2: rmw_zenoh's wire format ([`formation_ros2`]) on a Zenoh session
//! of its own, apart from a multi-host run's.
//!
//! * [`session`]: where that session connects (an rmw_zenoh router, by default
//!   `tcp/localhost:7447`) and what it may listen on;
//! * [`node`]: a ROS 2 node as rmw_zenoh declares one: its liveliness tokens, its
//!   publishers (with the attachment) and subscriptions;
//! * [`robot_link`]: a vehicle's link to its robot: the newest pose in, commands
//!   out, and the zero twist that stops it.

pub mod node;
pub mod record;
pub mod robot_link;
pub mod session;

pub use node::{Received, Ros2Node, Ros2Publisher};
pub use robot_link::RobotLink;
pub use session::Ros2Net;
