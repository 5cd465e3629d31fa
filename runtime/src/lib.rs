//! `formation-runtime`: the layers of the runtime under one name, for the agents and
//! the command. Each layer is a crate of its own, so that Cargo, not prose, keeps the
//! arrows one way:
//!
//! ```text
//! formation-lie ──> formation-core ──> formation-plot ──> formation-record
//!       ├──────────────────────────────> formation-transport
//!       └──────────────────────────────> formation-ros2
//! ```
//!
//! - [`lie`] (`formation-lie`): SE(2) and SE(3) poses and twists (exp, log, Ad), the
//!   `LieGroup` trait, and [`rng`], the seedable generator.
//! - [`control`], [`plant`], [`scenario`], [`sim`], [`trajectory`] (`formation-core`): the
//!   paper's laws, the scenario file and its formation tree, the single-process
//!   simulator and the recorded run.
//! - [`plot`] (`formation-plot`): the figures of a run, as SVG.
//! - [`record`] (`formation-record`): what a run writes and reads back (CSV, JSON,
//!   the figures, MCAP).
//! - [`transport`] (`formation-transport`): the iceoryx2 messages and services; it
//!   knows the groups' poses, nothing of laws, scenarios or records.
//! - [`ros2`] (`formation-ros2`): ROS 2's wire format on Zenoh (rmw_zenoh), and the
//!   groups' poses and twists as its messages.
//!
//! [`RunGroup`] is the one place the layers' group traits meet.

pub use formation_core::{
    control, failure, on_group, plant, register_failure, scenario, sim, trajectory,
};
pub use formation_lie as lie;
pub use formation_lie::rng;
pub use formation_plot as plot;
pub use formation_record as record;
pub use formation_ros2 as ros2;
pub use formation_transport as transport;

/// A group a whole run can be made of: what each layer needs of it (the plan a
/// scenario is handed on in, the record it is written to, the sample it travels as,
/// the messages a robot speaks).
pub trait RunGroup:
    scenario::PlanGroup + record::RecordGroup + transport::WireGroup + ros2::RobotGroup
{
}

impl<G> RunGroup for G where
    G: scenario::PlanGroup + record::RecordGroup + transport::WireGroup + ros2::RobotGroup
{
}
