//! The Lie group SE(2) of planar rigid-body poses and its Lie algebra se(2).
//!
//! Conventions are the paper's (Sect. 3.1): a pose is
//! `g = [[cos th, -sin th, x], [sin th, cos th, y], [0, 0, 1]]`, a body twist is
//! `xi = (vx, vy, omega)` with `hat(xi) = [[0, -omega, vx], [omega, 0, vy], [0, 0, 0]]`,
//! and the body kinematics are `g' = g hat(xi)` (eq. 1).
//!
//! Everything here is closed form and allocation free; `exp`, `log` and `adjoint`
//! switch to Taylor series near `omega = 0` so that tiny rotations keep full
//! relative precision.

mod se2;
mod series;
mod twist;

pub use se2::Se2;
pub use twist::Twist;

/// Wraps an angle to `(-pi, pi]`.
pub fn wrap_angle(theta: f64) -> f64 {
    let wrapped = theta.sin().atan2(theta.cos());
    if wrapped == -std::f64::consts::PI {
        std::f64::consts::PI
    } else {
        wrapped
    }
}
