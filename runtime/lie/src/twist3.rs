//! Body twists of SE(3), `xi = (v, w)`, elements of se(3) identified with R^6.

use serde::{Deserialize, Serialize};
use std::ops::{Add, Mul, Neg, Sub};

/// The skew-symmetric matrix `[w]_x` with `[w]_x u = w x u`, row major.
pub(crate) fn skew(w: [f64; 3]) -> [[f64; 3]; 3] {
    [[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]]
}

/// The cross product `a x b`.
pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// A body twist of SE(3): linear velocity `v` in the body frame, then angular velocity
/// `w` (the rotation vector, for exp). Coordinates are ordered `(vx, vy, vz, wx, wy, wz)`,
/// linear first, as in the planar [`Twist`](super::Twist) `(vx, vy, omega)`; the
/// planar twist `(vx, vy, omega)` is `v = (vx, vy, 0)`, `w = (0, 0, omega)`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Twist3 {
    pub v: [f64; 3],
    pub w: [f64; 3],
}

impl Twist3 {
    pub const ZERO: Twist3 = Twist3 {
        v: [0.0; 3],
        w: [0.0; 3],
    };

    pub const fn new(v: [f64; 3], w: [f64; 3]) -> Self {
        Twist3 { v, w }
    }

    /// The hat map `[[w]_x, v], [0, 0]]`, row major, with `[w]_x u = w x u`.
    pub fn hat(self) -> [[f64; 4]; 4] {
        let s = skew(self.w);
        [
            [s[0][0], s[0][1], s[0][2], self.v[0]],
            [s[1][0], s[1][1], s[1][2], self.v[1]],
            [s[2][0], s[2][1], s[2][2], self.v[2]],
            [0.0; 4],
        ]
    }

    /// The vee map, inverse of [`Twist3::hat`]; reads column 3 for `v` and entries
    /// (2,1), (0,2), (1,0) for `w`.
    pub fn vee(m: &[[f64; 4]; 4]) -> Self {
        Twist3 {
            v: [m[0][3], m[1][3], m[2][3]],
            w: [m[2][1], m[0][2], m[1][0]],
        }
    }

    /// Euclidean norm of the six coordinates (the identity metric on se(3), as the
    /// paper's inner product of Sect. 3.3 is on se(2)).
    #[inline]
    pub fn norm(self) -> f64 {
        self.norm_squared().sqrt()
    }

    #[inline]
    pub fn norm_squared(self) -> f64 {
        self.to_array().iter().map(|c| c * c).sum()
    }

    #[inline]
    pub fn scale(self, k: f64) -> Self {
        Twist3 {
            v: self.v.map(|c| c * k),
            w: self.w.map(|c| c * k),
        }
    }

    pub fn is_finite(self) -> bool {
        self.to_array().iter().all(|c| c.is_finite())
    }

    /// `(vx, vy, vz, wx, wy, wz)`.
    #[inline]
    pub fn to_array(self) -> [f64; 6] {
        let (v, w) = (self.v, self.w);
        [v[0], v[1], v[2], w[0], w[1], w[2]]
    }

    /// The inverse of [`Twist3::to_array`].
    #[inline]
    pub fn from_array(a: [f64; 6]) -> Self {
        Twist3 {
            v: [a[0], a[1], a[2]],
            w: [a[3], a[4], a[5]],
        }
    }

    #[inline]
    fn zip(self, o: Twist3, f: impl Fn(f64, f64) -> f64) -> Twist3 {
        let (a, b) = (self.to_array(), o.to_array());
        Twist3::from_array(std::array::from_fn(|i| f(a[i], b[i])))
    }
}

impl Add for Twist3 {
    type Output = Twist3;
    #[inline]
    fn add(self, o: Twist3) -> Twist3 {
        self.zip(o, |a, b| a + b)
    }
}

impl Sub for Twist3 {
    type Output = Twist3;
    #[inline]
    fn sub(self, o: Twist3) -> Twist3 {
        self.zip(o, |a, b| a - b)
    }
}

impl Neg for Twist3 {
    type Output = Twist3;
    #[inline]
    fn neg(self) -> Twist3 {
        self.scale(-1.0)
    }
}

impl Mul<f64> for Twist3 {
    type Output = Twist3;
    #[inline]
    fn mul(self, k: f64) -> Twist3 {
        self.scale(k)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hat_and_vee_are_inverse_and_hat_is_the_cross_product() {
        let xi = Twist3::new([1.0, -2.0, 3.0], [0.5, -0.25, 2.0]);
        assert_eq!(Twist3::vee(&xi.hat()), xi);
        let u = [0.3, 0.7, -1.1];
        let m = xi.hat();
        let wu: [f64; 3] = std::array::from_fn(|r| (0..3).map(|c| m[r][c] * u[c]).sum());
        let expected = cross(xi.w, u);
        for r in 0..3 {
            assert!((wu[r] - expected[r]).abs() < 1e-15, "{wu:?} {expected:?}");
        }
        assert_eq!(m[3], [0.0; 4]);
    }

    #[test]
    fn arithmetic_is_coordinatewise() {
        let a = Twist3::new([1.0, 2.0, 3.0], [4.0, 5.0, 6.0]);
        let b = Twist3::from_array([0.5, -1.0, 2.0, 0.0, 1.0, -3.0]);
        assert_eq!((a + b).to_array(), [1.5, 1.0, 5.0, 4.0, 6.0, 3.0]);
        assert_eq!((a - b).to_array(), [0.5, 3.0, 1.0, 4.0, 4.0, 9.0]);
        assert_eq!((-a).to_array(), [-1.0, -2.0, -3.0, -4.0, -5.0, -6.0]);
        assert_eq!((a * 2.0).to_array(), [2.0, 4.0, 6.0, 8.0, 10.0, 12.0]);
        assert_eq!(a.norm_squared(), 91.0);
        assert!(a.is_finite() && !Twist3::new([f64::NAN, 0.0, 0.0], [0.0; 3]).is_finite());
    }
}
