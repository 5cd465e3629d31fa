//! The wire format of ROS 2 Jazzy's `rmw_zenoh_cpp` for a few message types,
//! with no dependency beyond `std` and the formation's groups:
//!
//! * [`cdr`]: CDR_LE (XCDR1) payloads with their encapsulation header;
//! * [`msgs`]: `Time`, `Header`, the `geometry_msgs` used by robots and
//!   `nav_msgs/Odometry`, with their DDS type names and RIHS01 hashes;
//! * [`keys`]: the data key expression and the liveliness tokens;
//! * [`attachment`]: the sequence number / timestamp / GID attachment;
//! * [`group`]: the formation's SE(2) and SE(3) poses and twists as those messages.
//!
//! ```
//! use formation_ros2::{Message, Twist, Vector3, keys};
//! let cmd = Twist { linear: Vector3 { x: 0.5, y: 0.0, z: 0.0 }, ..Twist::default() };
//! let payload = cmd.to_cdr();
//! assert_eq!(&payload[..4], &[0, 1, 0, 0]);
//! assert_eq!(Twist::from_cdr(&payload).unwrap(), cmd);
//! assert!(keys::data_keyexpr::<Twist>(0, "/cmd_vel")
//!     .starts_with("0/cmd_vel/geometry_msgs::msg::dds_::Twist_/RIHS01_9c45"));
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod attachment;
pub mod cdr;
pub mod group;
pub mod keys;
pub mod msgs;

pub use attachment::{Attachment, AttachmentError};
pub use cdr::{CdrError, CdrType, Message};
pub use group::{PoseError, RobotGroup};
pub use msgs::*;
