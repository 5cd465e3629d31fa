//! `formation-lie`: Lie groups of rigid-body poses: SE(2) in the plane, the paper's setting, and SE(3)
//! in space, with their Lie algebras se(2) and se(3) and the [`LieGroup`] trait over
//! both.
//!
//! Conventions are the paper's (Sect. 3.1): a pose is
//! `g = [[cos th, -sin th, x], [sin th, cos th, y], [0, 0, 1]]`, a body twist is
//! `xi = (vx, vy, omega)` with `hat(xi) = [[0, -omega, vx], [omega, 0, vy], [0, 0, 0]]`,
//! and the body kinematics are `g' = g hat(xi)` (eq. 1). SE(3) follows the same
//! conventions one dimension up (`g = [[R, p], [0, 1]]`, `xi = (v, w)` with
//! `hat(xi) = [[[w]_x, v], [0, 0]]`), as the paper's Remark 5 (end of Sect. 4.2)
//! anticipates for its holonomic results; see [`Se3`] for the quaternion convention.
//!
//! Everything here is closed form and allocation free; `exp` and `log` switch to
//! Taylor series near zero rotation so that tiny rotations keep full relative
//! precision, and the SE(3) logarithm stays accurate up to a half turn.
//!
//! [`rng`] is the seedable generator that draws generated scenarios, faults and the
//! random group elements of the tests.

mod geodesic;
mod group;
mod kind;
pub mod rng;
mod se2;
mod se3;
mod series;
mod twist;
mod twist3;

pub use group::LieGroup;
pub use kind::{GroupKind, UnknownGroup};
pub use se2::Se2;
pub use se3::Se3;
pub use twist::Twist;
pub use twist3::Twist3;

/// Wraps an angle to `(-pi, pi]`.
#[inline]
pub fn wrap_angle(theta: f64) -> f64 {
    let wrapped = theta.sin().atan2(theta.cos());
    if wrapped == -std::f64::consts::PI {
        std::f64::consts::PI
    } else {
        wrapped
    }
}
