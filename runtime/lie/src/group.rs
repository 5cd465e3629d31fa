//! The operations every matrix Lie group of the project offers, as one trait, so that
//! code and tests can be written once for SE(2) and SE(3) (in the spirit of the
//! `LieGroup` traits of sophus-rs and manif).
//!
//! Matrices are fixed-size row-major arrays (`[[f64; 3]; 3]` for SE(2),
//! `[[f64; 4]; 4]` for SE(3)), as the inherent `matrix` and `hat` methods already
//! return: the runtime has no linear-algebra dependency, and arrays are `Copy` and
//! allocation free. Tangent vectors are the groups' own twist types, whose
//! coordinates are ordered linear part first.

use super::{GroupKind, Se2, Se3, Twist, Twist3};
use std::fmt::Debug;
use std::ops::{Add, Mul, Neg, Sub};

/// A matrix Lie group `G` with its Lie algebra identified with `R^DIM` through
/// `hat`/`vee`.
///
/// Implementations delegate to the types' inherent methods, which callers that know
/// the group can use directly (inherent methods take precedence over the trait's).
pub trait LieGroup: Copy + Debug + PartialEq + Send + Sync {
    /// Coordinates of the Lie algebra; `Default` is the zero twist.
    type Tangent: Copy
        + Send
        + Sync
        + Debug
        + Default
        + PartialEq
        + Add<Output = Self::Tangent>
        + Sub<Output = Self::Tangent>
        + Neg<Output = Self::Tangent>
        + Mul<f64, Output = Self::Tangent>;

    /// The homogeneous matrix of an element or of a twist, row major.
    type Matrix: Copy + Debug + PartialEq;

    /// The dimension of the group, that is of [`LieGroup::Tangent`].
    const DIM: usize;

    /// Which group this is, by the name every layer uses.
    const KIND: GroupKind;

    /// The identity element.
    fn identity() -> Self;

    /// The group product `self * other`.
    fn compose(&self, other: &Self) -> Self;

    /// The group inverse.
    fn inverse(&self) -> Self;

    /// `self^-1 * other`.
    fn between(&self, other: &Self) -> Self {
        self.inverse().compose(other)
    }

    /// The exponential map `exp(hat(xi))`.
    fn exp(xi: Self::Tangent) -> Self;

    /// The logarithm, the inverse of [`LieGroup::exp`] on its injectivity domain.
    fn log(&self) -> Self::Tangent;

    /// The adjoint action `Ad_g xi = vee(g hat(xi) g^-1)`.
    fn adjoint(&self, xi: Self::Tangent) -> Self::Tangent;

    /// `Ad_{g^-1} xi`, the adjoint action of the inverse (the laws' feed-forward of
    /// the parent's twist, eq. 8 and 20-24).
    fn adjoint_inv(&self, xi: Self::Tangent) -> Self::Tangent;

    /// The hat map from coordinates to the matrix Lie algebra.
    fn hat(xi: Self::Tangent) -> Self::Matrix;

    /// The vee map, inverse of [`LieGroup::hat`].
    fn vee(m: &Self::Matrix) -> Self::Tangent;

    /// The homogeneous matrix of the element.
    fn matrix(&self) -> Self::Matrix;

    /// The norm on the algebra: the Euclidean norm of the coordinates (the identity
    /// metric).
    fn norm(xi: Self::Tangent) -> f64;

    /// The square of [`LieGroup::norm`], summed directly (the integrand of cost (9)).
    fn norm_squared(xi: Self::Tangent) -> f64;

    /// The element with its rotation scaled back to unit length, so that rounding
    /// never accumulates into a non-rigid pose.
    fn renormalized(&self) -> Self;

    /// The body-frame velocity of the unit-time geodesic of the identity metric (the
    /// metric of cost (9)) from `self` to `to`: `(R^T (p_to - p), log_SO(n)(R^T R_to))`.
    ///
    /// The metric splits into translation and rotation, `|xi|^2 = |p'|^2 + |w|^2`, so
    /// its geodesics move the position on the straight chord at constant speed and
    /// the rotation along the geodesic of SO(n).
    fn geodesic_log(&self, to: &Self) -> Self::Tangent;

    /// The point of the geodesic from `self` to `to` (see [`LieGroup::geodesic_log`])
    /// that still has the fraction `left` of the way to go:
    /// `(p_to + left (p - p_to), R_to exp(-left log_SO(n)(R^T R_to)))`; `left = 1` is
    /// `self` and `left = 0` is `to`.
    fn geodesic_point(&self, to: &Self, left: f64) -> Self;

    /// Every stored component finite.
    fn is_finite(&self) -> bool;

    /// Coordinate `i` (`0..DIM`) of a twist, linear part first.
    fn tangent_coord(xi: Self::Tangent, i: usize) -> f64;

    /// The twist whose coordinate `i` is `f(i)`, for `i` in `0..DIM` in order.
    fn tangent_from_fn(f: impl FnMut(usize) -> f64) -> Self::Tangent;
}

impl LieGroup for Se2 {
    type Tangent = Twist;
    type Matrix = [[f64; 3]; 3];
    const DIM: usize = 3;
    const KIND: GroupKind = GroupKind::Se2;

    #[inline]
    fn identity() -> Self {
        Se2::IDENTITY
    }
    #[inline]
    fn compose(&self, other: &Self) -> Self {
        Se2::compose(self, other)
    }
    #[inline]
    fn inverse(&self) -> Self {
        Se2::inverse(self)
    }
    #[inline]
    fn between(&self, other: &Self) -> Self {
        Se2::between(self, other)
    }
    #[inline]
    fn exp(xi: Twist) -> Self {
        Se2::exp(xi)
    }
    #[inline]
    fn log(&self) -> Twist {
        Se2::log(self)
    }
    #[inline]
    fn adjoint(&self, xi: Twist) -> Twist {
        Se2::adjoint(self, xi)
    }
    #[inline]
    fn adjoint_inv(&self, xi: Twist) -> Twist {
        Se2::adjoint_inv(self, xi)
    }
    #[inline]
    fn hat(xi: Twist) -> [[f64; 3]; 3] {
        xi.hat()
    }
    #[inline]
    fn vee(m: &[[f64; 3]; 3]) -> Twist {
        Twist::vee(m)
    }
    #[inline]
    fn matrix(&self) -> [[f64; 3]; 3] {
        Se2::matrix(self)
    }
    #[inline]
    fn norm(xi: Twist) -> f64 {
        xi.norm()
    }
    #[inline]
    fn norm_squared(xi: Twist) -> f64 {
        xi.norm_squared()
    }
    #[inline]
    fn renormalized(&self) -> Self {
        Se2::renormalized(self)
    }
    #[inline]
    fn geodesic_log(&self, to: &Self) -> Twist {
        Se2::geodesic_log(self, to)
    }
    #[inline]
    fn geodesic_point(&self, to: &Self, left: f64) -> Self {
        Se2::geodesic_point(self, to, left)
    }
    #[inline]
    fn is_finite(&self) -> bool {
        Se2::is_finite(self)
    }
    #[inline]
    fn tangent_coord(xi: Twist, i: usize) -> f64 {
        xi.to_array()[i]
    }
    #[inline]
    fn tangent_from_fn(f: impl FnMut(usize) -> f64) -> Twist {
        let [vx, vy, omega] = std::array::from_fn(f);
        Twist::new(vx, vy, omega)
    }
}

impl LieGroup for Se3 {
    type Tangent = Twist3;
    type Matrix = [[f64; 4]; 4];
    const DIM: usize = 6;
    const KIND: GroupKind = GroupKind::Se3;

    #[inline]
    fn identity() -> Self {
        Se3::IDENTITY
    }
    #[inline]
    fn compose(&self, other: &Self) -> Self {
        Se3::compose(self, other)
    }
    #[inline]
    fn inverse(&self) -> Self {
        Se3::inverse(self)
    }
    #[inline]
    fn between(&self, other: &Self) -> Self {
        Se3::between(self, other)
    }
    #[inline]
    fn exp(xi: Twist3) -> Self {
        Se3::exp(xi)
    }
    #[inline]
    fn log(&self) -> Twist3 {
        Se3::log(self)
    }
    #[inline]
    fn adjoint(&self, xi: Twist3) -> Twist3 {
        Se3::adjoint(self, xi)
    }
    #[inline]
    fn adjoint_inv(&self, xi: Twist3) -> Twist3 {
        Se3::adjoint_inv(self, xi)
    }
    #[inline]
    fn hat(xi: Twist3) -> [[f64; 4]; 4] {
        xi.hat()
    }
    #[inline]
    fn vee(m: &[[f64; 4]; 4]) -> Twist3 {
        Twist3::vee(m)
    }
    #[inline]
    fn matrix(&self) -> [[f64; 4]; 4] {
        Se3::matrix(self)
    }
    #[inline]
    fn norm(xi: Twist3) -> f64 {
        xi.norm()
    }
    #[inline]
    fn norm_squared(xi: Twist3) -> f64 {
        xi.norm_squared()
    }
    #[inline]
    fn renormalized(&self) -> Self {
        Se3::renormalized(self)
    }
    #[inline]
    fn geodesic_log(&self, to: &Self) -> Twist3 {
        Se3::geodesic_log(self, to)
    }
    #[inline]
    fn geodesic_point(&self, to: &Self, left: f64) -> Self {
        Se3::geodesic_point(self, to, left)
    }
    #[inline]
    fn is_finite(&self) -> bool {
        Se3::is_finite(self)
    }
    #[inline]
    fn tangent_coord(xi: Twist3, i: usize) -> f64 {
        xi.to_array()[i]
    }
    #[inline]
    fn tangent_from_fn(f: impl FnMut(usize) -> f64) -> Twist3 {
        Twist3::from_array(std::array::from_fn(f))
    }
}
