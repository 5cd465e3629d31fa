//! The paper's cost (9), `J = 1/2 int_{t0}^{tf} |xi_e|^2 dt`, on any [`LieGroup`],
//! as the report and the records evaluate it on a run: the relative twist held over
//! each step before tf, under the zero-order hold.

use super::kinematics::relative_twist;
use formation_lie::LieGroup;

/// The integrand of cost (9) at one step, `|xi_e|^2` with the relative twist of
/// eq. 8, `xi_e = xi_k - Ad_{e^-1} xi_j` and `e = g_j^-1 g_k`.
pub fn cost_rate<G: LieGroup>(
    parent: &G,
    own: &G,
    parent_twist: G::Tangent,
    own_twist: G::Tangent,
) -> f64 {
    G::norm_squared(relative_twist(
        &parent.between(own),
        own_twist,
        parent_twist,
    ))
}

/// Cost (9) of a held sequence: `1/2 dt sum_i |xi_e(t_i)|^2` over the given rates
/// ([`cost_rate`] of each step before tf).
pub fn cost(dt: f64, rates: impl IntoIterator<Item = f64>) -> f64 {
    0.5 * dt * rates.into_iter().sum::<f64>()
}
