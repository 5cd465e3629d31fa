//! The `exact` discretization: the twist held over [t_i, t_i + dt) whose flow puts
//! the relative configuration exactly where the continuous law would have it at
//! t_{i+1}.
//!
//! Each law's closed-loop relative motion is known in closed form from the current
//! relative configuration `e_i`:
//! - eq. 21 / 22 / 24 (`feedback` shape): with `L = log(e* e_i^-1)`, the error
//!   `e* e^-1 = exp(s L)` shrinks along one one-parameter subgroup, so the next
//!   point is `exp(-s L) e*` with `s` the fraction of the gain's horizon left
//!   (`(r - 1) / r` for eq. 21 with `r` steps left, `exp(-alpha dt)` for eq. 22);
//! - eq. 20: `exp(c (t_{i+1} - t0)) e(t0)` with the planned constant `c`;
//! - geodesic: the straight segment and linear heading, shortened by `s = (r - 1) / r`.
//!
//! The vehicle then holds `xi_i = log( g_k^-1 g_j(t_{i+1}) e_target ) / dt`, where
//! `g_j(t_{i+1})` is the parent's own propagation of its held twist.

use super::kinematics::propagate;
use crate::lie::{Se2, Twist, wrap_angle};

/// `exp(-s log(e* e^-1)) e*`: the point a fraction `s` of the way back from e* along
/// the feedback laws' one-parameter subgroup through `relative`.
pub fn along_subgroup(relative: &Se2, desired: &Se2, s: f64) -> Se2 {
    let error = desired.compose(&relative.inverse()).log();
    Se2::exp(error * -s).compose(desired)
}

/// Eq. 20's planned point at `fraction = (t - t0) / (tf - t0)`: `exp(fraction L0) e(t0)`
/// with `L0 = log(e* e(t0)^-1)`.
pub fn along_plan(initial: &Se2, desired: &Se2, fraction: f64) -> Se2 {
    let plan = desired.compose(&initial.inverse()).log();
    Se2::exp(plan * fraction).compose(initial)
}

/// The geodesic's point a fraction `s` of the way back from e*: position
/// `p* + s (p_e - p*)`, heading `th* - s wrap(th* - th_e)`.
pub fn along_segment(relative: &Se2, desired: &Se2, s: f64) -> Se2 {
    let turn = wrap_angle(desired.theta() - relative.theta());
    Se2::new(
        desired.x + s * (relative.x - desired.x),
        desired.y + s * (relative.y - desired.y),
        desired.theta() - s * turn,
    )
}

/// The twist that carries the vehicle from `own` to `parent_next * target` in one step.
pub fn twist_to(own: &Se2, parent: &Se2, parent_twist: Twist, target: &Se2, dt: f64) -> Twist {
    let parent_next = propagate(parent, parent_twist, dt);
    own.between(&parent_next.compose(target)).log() * (1.0 / dt)
}
