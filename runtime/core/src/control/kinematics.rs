//! Body kinematics `g' = g hat(xi)` (eq. 1) under a zero-order hold: the exact flow
//! of a twist held over one step, on any [`LieGroup`].

use formation_lie::LieGroup;

/// The pose after holding `twist` for `dt`: `g exp(hat(xi) dt)`, with the rotation
/// renormalised so that rounding never accumulates into a non-rigid pose.
///
/// Every process of a run and the simulator propagate with this one function, which
/// is what makes their results bit-identical.
pub fn propagate<G: LieGroup>(pose: &G, twist: G::Tangent, dt: f64) -> G {
    pose.compose(&G::exp(twist * dt)).renormalized()
}

/// The relative body twist of eq. 8, `xi_e = xi_k - Ad_{e^-1} xi_j` with `e = g_j^-1 g_k`.
pub fn relative_twist<G: LieGroup>(
    relative: &G,
    own_twist: G::Tangent,
    parent_twist: G::Tangent,
) -> G::Tangent {
    own_twist - relative.adjoint_inv(parent_twist)
}

/// The formation error `|log(e*^-1 g_j^-1 g_k)|`: zero exactly when the vehicle sits
/// at its desired configuration relative to its parent.
pub fn formation_error<G: LieGroup>(desired: &G, parent: &G, own: &G) -> f64 {
    G::norm(desired.inverse().compose(&parent.between(own)).log())
}
