//! The paper's formation laws and this project's geodesic correction.
//!
//! Every law is written for one vehicle `k` and its parent `j` (the reference or
//! another vehicle), with `e = g_j^-1 g_k` and the desired relative configuration
//! `e*`. A law gives the vehicle's body twist from its pose, its parent's pose and
//! its parent's twist; the directed tree (eq. 25) is nothing more than every
//! vehicle applying its law to its own parent, with the parent's current twist.
//!
//! The laws, the exact discretization, the kinematics and the cost are written once,
//! generic over the [`LieGroup`](formation_lie::LieGroup) (SE(2) and SE(3), the paper's
//! Remark 5); only Theorem 3's heading rule is planar.
//!
//! - [`continuous`]: eq. 20, 21, 22, 24 and the geodesic law at one instant.
//! - [`exact`]: the one-step targets of the `exact` discretization.
//! - [`Controller`]: one vehicle's law, evaluated per step (used by the simulator and
//!   by the vehicle processes alike).
//! - [`kinematics`]: propagation (eq. 1 under a zero-order hold), relative twist
//!   (eq. 8) and the formation error.
//! - [`cost`]: cost (9) of a run, step by step.
//! - [`nonholonomic`]: Theorem 3 (eq. 30/31), on SE(2) only.

pub mod continuous;
mod controller;
pub mod cost;
pub mod exact;
pub mod kinematics;
mod law;
pub mod nonholonomic;
mod timing;

pub use controller::Controller;
pub use law::{Discretization, Law, LawKind};
pub use timing::Timing;
