//! The `exact` discretization: the twist held over [t_i, t_i + dt) whose flow puts
//! the relative configuration exactly where the continuous law would have it at
//! t_{i+1}, on any [`LieGroup`].
//!
//! Each law's closed-loop relative motion is known in closed form from the current
//! relative configuration `e_i`:
//! - eq. 21 / 22 / 24 (`feedback` shape): with `L = log(e* e_i^-1)`, the error
//!   `e* e^-1 = exp(s L)` shrinks along one one-parameter subgroup, so the next
//!   point is `exp(-s L) e*` with `s` the fraction of the gain's horizon left
//!   (`(r - 1) / r` for eq. 21 with `r` steps left, `exp(-alpha dt)` for eq. 22);
//! - eq. 20: `exp(c (t_{i+1} - t0)) e(t0)` with the planned constant `c`;
//! - geodesic: the straight segment and the rotation's geodesic, shortened by
//!   `s = (r - 1) / r`.
//!
//! The vehicle then holds `xi_i = log( g_k^-1 g_j(t_{i+1}) e_target ) / dt`, where
//! `g_j(t_{i+1})` is the parent's own propagation of its held twist.

use super::kinematics::propagate;
use formation_lie::LieGroup;

/// `exp(-s log(e* e^-1)) e*`: the point a fraction `s` of the way back from e* along
/// the feedback laws' one-parameter subgroup through `relative` (eq. 21, 22, 24).
pub fn along_subgroup<G: LieGroup>(relative: &G, desired: &G, s: f64) -> G {
    let error = desired.compose(&relative.inverse()).log();
    G::exp(error * -s).compose(desired)
}

/// Eq. 20's planned point at `fraction = (t - t0) / (tf - t0)`: `exp(fraction L0) e(t0)`
/// with `L0 = log(e* e(t0)^-1)`.
pub fn along_plan<G: LieGroup>(initial: &G, desired: &G, fraction: f64) -> G {
    let plan = desired.compose(&initial.inverse()).log();
    G::exp(plan * fraction).compose(initial)
}

/// The geodesic's point a fraction `s` of the way back from e*: position
/// `p* + s (p_e - p*)`, rotation `R* exp(-s log_SO(n)(R_e^T R*))` (on SE(2), heading
/// `th* - s wrap(th* - th_e)`); see [`LieGroup::geodesic_point`].
pub fn along_segment<G: LieGroup>(relative: &G, desired: &G, s: f64) -> G {
    relative.geodesic_point(desired, s)
}

/// The twist that carries the vehicle from `own` to `parent_next * target` in one step.
pub fn twist_to<G: LieGroup>(
    own: &G,
    parent: &G,
    parent_twist: G::Tangent,
    target: &G,
    dt: f64,
) -> G::Tangent {
    let parent_next = propagate(parent, parent_twist, dt);
    own.between(&parent_next.compose(target)).log() * (1.0 / dt)
}
