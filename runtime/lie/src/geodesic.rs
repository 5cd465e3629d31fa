//! The geodesics of the identity metric on the Lie algebra, the metric of the paper's
//! cost (9): the minimisers the `geodesic` law follows.
//!
//! With `|xi|^2 = |v|^2 + |w|^2` and `|v| = |R v| = |p'|`, the energy of a path splits
//! into the flat energy of its position and that of its rotation (bi-invariant on
//! SO(n)), so a geodesic moves the position on the straight chord at constant speed
//! and the rotation along the one-parameter subgroup of SO(n) from the start to the
//! end rotation, in the start's body frame.

use super::{Se2, Se3, Twist, Twist3, wrap_angle};

impl Se2 {
    /// `(R^T (p_to - p), wrap(th_to - th))`: the body-frame velocity of the unit-time
    /// geodesic from `self` to `to`.
    #[inline]
    pub fn geodesic_log(&self, to: &Se2) -> Twist {
        let [vx, vy] = self.rotate_inv([to.x - self.x, to.y - self.y]);
        Twist::new(vx, vy, wrap_angle(to.theta() - self.theta()))
    }

    /// The geodesic's point with the fraction `left` of the way from `self` to `to`
    /// still to go: position `p_to + left (p - p_to)`, heading
    /// `th_to - left wrap(th_to - th)`.
    #[inline]
    pub fn geodesic_point(&self, to: &Se2, left: f64) -> Se2 {
        let turn = wrap_angle(to.theta() - self.theta());
        Se2::new(
            to.x + left * (self.x - to.x),
            to.y + left * (self.y - to.y),
            to.theta() - left * turn,
        )
    }
}

impl Se3 {
    /// `(R^T (p_to - p), log_SO3(R^T R_to))`: the body-frame velocity of the unit-time
    /// geodesic from `self` to `to`; both parts are those of `self^-1 to`.
    #[inline]
    pub fn geodesic_log(&self, to: &Se3) -> Twist3 {
        let relative = self.between(to);
        Twist3::new(relative.p, relative.rotation_log())
    }

    /// The geodesic's point with the fraction `left` of the way from `self` to `to`
    /// still to go: position `p_to + left (p - p_to)`, rotation
    /// `R_to exp(-left log_SO3(R^T R_to))`.
    #[inline]
    pub fn geodesic_point(&self, to: &Se3, left: f64) -> Se3 {
        let w = self.between(to).rotation_log();
        let back = Se3::exp(Twist3::new([0.0; 3], w.map(|c| -left * c)));
        let p = std::array::from_fn(|i| to.p[i] + left * (self.p[i] - to.p[i]));
        to.compose(&back).with_translation(p)
    }
}
