//! The continuous-time laws, evaluated at one instant: where each equation of the
//! paper is written down.
//!
//! Notation: `e = g_j^-1 g_k` is the vehicle's configuration relative to its
//! parent, `xi_j` the parent's twist and `e*` the desired relative configuration.
//! `log(e* g_k^-1 g_j) = log(e* e^-1)`.

use crate::lie::{Se2, Twist, wrap_angle};

/// The paper's feedback shape shared by eq. 21, 22 and 24:
/// `xi_k = Ad_{e^-1}( xi_j + gain * log(e* e^-1) )`.
pub fn feedback(relative: &Se2, desired: &Se2, parent_twist: Twist, gain: f64) -> Twist {
    let correction = desired.compose(&relative.inverse()).log();
    relative.adjoint_inv(parent_twist + correction * gain)
}

/// Eq. 21 (real-time feedback, t < tf): `Ad_{e^-1}( xi_j + log(e* e^-1) / (tf - t) )`.
pub fn switching(relative: &Se2, desired: &Se2, parent_twist: Twist, time_left: f64) -> Twist {
    feedback(relative, desired, parent_twist, 1.0 / time_left)
}

/// Eq. 22 (asymptotic, t >= tf): `Ad_{e^-1}( xi_j + alpha log(e* e^-1) )`.
pub fn asymptotic(relative: &Se2, desired: &Se2, parent_twist: Twist, alpha: f64) -> Twist {
    feedback(relative, desired, parent_twist, alpha)
}

/// Eq. 24, before tf: `Ad_{e^-1}( xi_j + log(e* e^-1) / (tf + tau - t) )`; after tf
/// it is [`asymptotic`] with gain `1 / tau`.
pub fn smooth(
    relative: &Se2,
    desired: &Se2,
    parent_twist: Twist,
    time_left: f64,
    tau: f64,
) -> Twist {
    feedback(relative, desired, parent_twist, 1.0 / (time_left + tau))
}

/// Eq. 20 (Theorem 1, open loop): `Ad_{e^-1}( xi_j + log(e* e(t0)^-1) / (tf - t0) )`,
/// the constant twist planned at t0.
pub fn open_loop(
    relative: &Se2,
    initial: &Se2,
    desired: &Se2,
    parent_twist: Twist,
    horizon: f64,
) -> Twist {
    let plan = desired.compose(&initial.inverse()).log();
    relative.adjoint_inv(parent_twist + plan * (1.0 / horizon))
}

/// The minimiser of cost (9) (this project's correction; see README, "optimality"):
/// `xi_e = ( R_e^T (p* - p_e), wrap(th* - th_e) ) / (tf - t)` and `xi_k = xi_e + Ad_{e^-1} xi_j`.
///
/// The relative position moves on the straight segment to p* at constant speed and
/// the relative heading turns at a constant rate, which is the flat-energy geodesic
/// of R^2 x S^1 that (9) measures.
pub fn geodesic(relative: &Se2, desired: &Se2, parent_twist: Twist, time_left: f64) -> Twist {
    let [vx, vy] = relative.rotate_inv([desired.x - relative.x, desired.y - relative.y]);
    let turn = wrap_angle(desired.theta() - relative.theta());
    Twist::new(vx, vy, turn) * (1.0 / time_left) + relative.adjoint_inv(parent_twist)
}
