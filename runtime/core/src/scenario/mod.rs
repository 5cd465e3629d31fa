//! Scenario files: the TOML model, its validation and the formation tree, on SE(2) or
//! SE(3) (the file's `group`).

mod error;
pub mod generate;
mod group;
mod groups;
mod hosts;
mod location;
mod magnitudes;
mod model;
mod parse;
mod placement;
mod plan;
mod plant;
mod raw;
mod ros2;
mod supervision;
mod validate;

pub use crate::control::{Discretization, Law, LawKind};
pub use error::{Diagnostic, ScenarioError};
pub use generate::{Shape, UnknownShape, generate};
pub use group::QUATERNION_TOLERANCE;
pub use hosts::{GATEWAY_PREFIX, HostNameError, MAX_HOST_LEN, check_host_name};
pub use location::Position;
pub use magnitudes::{
    MAX_ANGLE, MAX_GAIN, MAX_POSITION, MAX_SPEED, MAX_TIME, MAX_ZOH_GAIN_STEP, MIN_DT,
};
pub use model::{AnyScenario, Model, Parent, Reference, Scenario, Vehicle};
pub use parse::{load, load_any, parse, parse_any, read_text};
pub use placement::{Agent, DEFAULT_HOST, Edge, Placement};
pub use plan::{PlanError, PlanGroup, load_plan, load_plan_any, plan_text, write_plan};
pub use supervision::{Fault, FaultAction, MONITOR, OnCrash, Supervision};
/// The largest scenario file accepted ([`bounds::SCENARIO`](crate::bounded_read::bounds::SCENARIO)).
pub const MAX_SCENARIO_BYTES: u64 = crate::bounded_read::bounds::SCENARIO.max_bytes;
pub use validate::{
    DEFAULT_ALPHA, DEFAULT_TOLERANCE, MAX_ID_LEN, MAX_STEPS, NONHOLONOMIC, REFERENCE,
};
