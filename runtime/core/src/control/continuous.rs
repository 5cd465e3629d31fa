//! The continuous-time laws, evaluated at one instant: where each equation of the
//! paper is written down, once for every [`LieGroup`].
//!
//! Notation: `e = g_j^-1 g_k` is the vehicle's configuration relative to its
//! parent, `xi_j` the parent's twist and `e*` the desired relative configuration.
//! `log(e* g_k^-1 g_j) = log(e* e^-1)`. The paper states the laws on SE(2); its
//! Remark 5 (end of Sect. 4.2) carries them to SE(3) unchanged, since they use only
//! the group product, exp, log and Ad.

use formation_lie::LieGroup;

/// The paper's feedback shape shared by eq. 21, 22 and 24:
/// `xi_k = Ad_{e^-1}( xi_j + gain * log(e* e^-1) )`.
pub fn feedback<G: LieGroup>(
    relative: &G,
    desired: &G,
    parent_twist: G::Tangent,
    gain: f64,
) -> G::Tangent {
    let correction = desired.compose(&relative.inverse()).log();
    relative.adjoint_inv(parent_twist + correction * gain)
}

/// Eq. 21 (real-time feedback, t < tf): `Ad_{e^-1}( xi_j + log(e* e^-1) / (tf - t) )`.
pub fn switching<G: LieGroup>(
    relative: &G,
    desired: &G,
    parent_twist: G::Tangent,
    time_left: f64,
) -> G::Tangent {
    feedback(relative, desired, parent_twist, 1.0 / time_left)
}

/// Eq. 22 (asymptotic, t >= tf): `Ad_{e^-1}( xi_j + alpha log(e* e^-1) )`.
pub fn asymptotic<G: LieGroup>(
    relative: &G,
    desired: &G,
    parent_twist: G::Tangent,
    alpha: f64,
) -> G::Tangent {
    feedback(relative, desired, parent_twist, alpha)
}

/// Eq. 24, before tf: `Ad_{e^-1}( xi_j + log(e* e^-1) / (tf + tau - t) )`; after tf
/// it is [`asymptotic`] with gain `1 / tau`.
pub fn smooth<G: LieGroup>(
    relative: &G,
    desired: &G,
    parent_twist: G::Tangent,
    time_left: f64,
    tau: f64,
) -> G::Tangent {
    feedback(relative, desired, parent_twist, 1.0 / (time_left + tau))
}

/// Eq. 20 (Theorem 1, open loop): `Ad_{e^-1}( xi_j + log(e* e(t0)^-1) / (tf - t0) )`,
/// the constant twist planned at t0.
pub fn open_loop<G: LieGroup>(
    relative: &G,
    initial: &G,
    desired: &G,
    parent_twist: G::Tangent,
    horizon: f64,
) -> G::Tangent {
    let plan = desired.compose(&initial.inverse()).log();
    relative.adjoint_inv(parent_twist + plan * (1.0 / horizon))
}

/// The minimiser of cost (9) (this project's correction; see docs/maths.md, "The optimality gap"):
/// `xi_e = ( R_e^T (p* - p_e), log_SO(n)(R_e^T R*) ) / (tf - t)` and
/// `xi_k = xi_e + Ad_{e^-1} xi_j`.
///
/// The relative position moves on the straight segment to p* at constant speed and
/// the relative rotation along the geodesic of SO(n) at a constant rate (on SE(2),
/// `wrap(th* - th_e)`), which is the geodesic of the metric that (9) measures
/// ([`LieGroup::geodesic_log`]).
pub fn geodesic<G: LieGroup>(
    relative: &G,
    desired: &G,
    parent_twist: G::Tangent,
    time_left: f64,
) -> G::Tangent {
    relative.geodesic_log(desired) * (1.0 / time_left) + relative.adjoint_inv(parent_twist)
}
