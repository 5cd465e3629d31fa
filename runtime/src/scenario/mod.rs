//! Scenario files: the TOML model, its validation and the formation tree.

mod model;

pub use model::{Discretization, Law, LawKind, Model, Parent, Reference, Scenario, Vehicle};
