//! The paper's formation laws and this project's geodesic correction.
//!
//! Every law is written for one vehicle `k` and its parent `j` (the reference or
//! another vehicle), with `e = g_j^-1 g_k` and the desired relative configuration
//! `e*`. A law gives the vehicle's body twist from its pose, its parent's pose and
//! its parent's twist; the directed tree (eq. 25) is nothing more than every
//! vehicle applying its law to its own parent.

mod law;
pub mod nonholonomic;

pub use law::{Discretization, Law, LawKind};
