//! Vehicles with bodies: what lies between a vehicle's law and its pose (actuator lag,
//! saturation, a constant disturbance, process and measurement noise, a measurement
//! delay and lost measurements). [`PlantSpec`] is a vehicle's body as the scenario
//! says, [`Body`] steps it. The ideal body (every scenario without `[plant]` keys)
//! changes nothing: the same bits as a vehicle without one.
//!
//! This is the seam an external vehicle plugs into: a body measures, takes the law's
//! command and moves. A real robot over ROS 2 ([`Ros2Robot`], a vehicle's `ros2` key)
//! is such a body: its pose is measured, its commands sent, and the in-tree body
//! stands for it in `simulate`.

mod body;
pub mod robot;
mod spec;

pub use body::{Actuator, Applied, Body, BodyStep, Draws};
pub use robot::{CmdType, KeyStyle, PoseType, Ros2Robot};
pub use spec::{PlantSpec, UNLIMITED};
