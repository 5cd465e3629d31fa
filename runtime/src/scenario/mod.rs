//! Scenario files: the TOML model, its validation and the formation tree.

mod model;

pub use crate::control::{Discretization, Law, LawKind};
pub use model::{Model, Parent, Reference, Scenario, Vehicle};
