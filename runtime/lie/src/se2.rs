//! Poses: elements of SE(2), stored as a unit complex rotation and a translation.

use super::Twist;
use super::series::{half_cot, sinc, versinc};
use serde::{Deserialize, Serialize};
use std::ops::Mul;

/// A planar pose `g = [[cos, -sin, x], [sin, cos, y], [0, 0, 1]]`.
///
/// The rotation is held as `(cos, sin)` rather than as an angle so that composing
/// poses never goes through `atan2`; [`Se2::theta`] gives the angle in `(-pi, pi]`.
/// Two processes that exchange these four numbers hold the same bits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Se2 {
    pub cos: f64,
    pub sin: f64,
    pub x: f64,
    pub y: f64,
}

impl Default for Se2 {
    fn default() -> Self {
        Se2::IDENTITY
    }
}

impl Se2 {
    pub const IDENTITY: Se2 = Se2 {
        cos: 1.0,
        sin: 0.0,
        x: 0.0,
        y: 0.0,
    };

    /// The pose at position (x, y) with heading `theta` (radians).
    #[inline]
    pub fn new(x: f64, y: f64, theta: f64) -> Self {
        let (sin, cos) = theta.sin_cos();
        Se2 { cos, sin, x, y }
    }

    /// The heading angle in `(-pi, pi]`.
    #[inline]
    pub fn theta(&self) -> f64 {
        self.sin.atan2(self.cos)
    }

    /// The group inverse `g^-1 = [[R^T, -R^T p], [0, 1]]`.
    #[inline]
    pub fn inverse(&self) -> Se2 {
        Se2 {
            cos: self.cos,
            sin: -self.sin,
            x: -(self.cos * self.x + self.sin * self.y),
            y: self.sin * self.x - self.cos * self.y,
        }
    }

    /// The group product `self * other` (matrix product of the homogeneous forms).
    #[inline]
    pub fn compose(&self, other: &Se2) -> Se2 {
        Se2 {
            cos: self.cos * other.cos - self.sin * other.sin,
            sin: self.sin * other.cos + self.cos * other.sin,
            x: self.x + self.cos * other.x - self.sin * other.y,
            y: self.y + self.sin * other.x + self.cos * other.y,
        }
    }

    /// `self^-1 * other`, the pose of `other` seen from `self` (the paper's
    /// relative configuration `e = g_j^-1 g_k` for `g_j.between(&g_k)`).
    #[inline]
    pub fn between(&self, other: &Se2) -> Se2 {
        self.inverse().compose(other)
    }

    /// The exponential map `exp(hat(xi))`, in closed form.
    #[inline]
    pub fn exp(xi: Twist) -> Se2 {
        let w = xi.omega;
        let (sin, cos) = w.sin_cos();
        let a = sinc(w);
        let b = versinc(w);
        Se2 {
            cos,
            sin,
            x: a * xi.vx - b * xi.vy,
            y: b * xi.vx + a * xi.vy,
        }
    }

    /// The logarithm, the inverse of [`Se2::exp`] with omega in `(-pi, pi]`.
    #[inline]
    pub fn log(&self) -> Twist {
        let w = self.theta();
        let a = half_cot(w);
        let h = 0.5 * w;
        Twist {
            vx: a * self.x + h * self.y,
            vy: -h * self.x + a * self.y,
            omega: w,
        }
    }

    /// The adjoint action `Ad_g xi = vee(g hat(xi) g^-1) = (R v + omega (y, -x), omega)`.
    #[inline]
    pub fn adjoint(&self, xi: Twist) -> Twist {
        Twist {
            vx: self.cos * xi.vx - self.sin * xi.vy + xi.omega * self.y,
            vy: self.sin * xi.vx + self.cos * xi.vy - xi.omega * self.x,
            omega: xi.omega,
        }
    }

    /// `Ad_{g^-1} xi`, without forming the inverse.
    #[inline]
    pub fn adjoint_inv(&self, xi: Twist) -> Twist {
        let vx = xi.vx - xi.omega * self.y;
        let vy = xi.vy + xi.omega * self.x;
        Twist {
            vx: self.cos * vx + self.sin * vy,
            vy: -self.sin * vx + self.cos * vy,
            omega: xi.omega,
        }
    }

    /// The pose with its rotation scaled back to unit length.
    ///
    /// Propagation applies this after every step so that rounding does not
    /// accumulate into a non-rigid rotation.
    #[inline]
    pub fn renormalized(&self) -> Se2 {
        let n = self.cos.hypot(self.sin);
        Se2 {
            cos: self.cos / n,
            sin: self.sin / n,
            x: self.x,
            y: self.y,
        }
    }

    /// Rotates a body-frame vector into the world frame: `R v`.
    #[inline]
    pub fn rotate(&self, v: [f64; 2]) -> [f64; 2] {
        [
            self.cos * v[0] - self.sin * v[1],
            self.sin * v[0] + self.cos * v[1],
        ]
    }

    /// Rotates a world-frame vector into the body frame: `R^T v`.
    #[inline]
    pub fn rotate_inv(&self, v: [f64; 2]) -> [f64; 2] {
        [
            self.cos * v[0] + self.sin * v[1],
            -self.sin * v[0] + self.cos * v[1],
        ]
    }

    /// The homogeneous 3x3 matrix, row major.
    pub fn matrix(&self) -> [[f64; 3]; 3] {
        [
            [self.cos, -self.sin, self.x],
            [self.sin, self.cos, self.y],
            [0.0, 0.0, 1.0],
        ]
    }

    /// Every component finite.
    pub fn is_finite(&self) -> bool {
        self.cos.is_finite() && self.sin.is_finite() && self.x.is_finite() && self.y.is_finite()
    }

    /// Finite with a rotation of unit length to within `tol`.
    pub fn is_rigid(&self, tol: f64) -> bool {
        self.is_finite() && (self.cos * self.cos + self.sin * self.sin - 1.0).abs() <= tol
    }
}

impl Mul for Se2 {
    type Output = Se2;
    fn mul(self, rhs: Se2) -> Se2 {
        self.compose(&rhs)
    }
}

impl Mul for &Se2 {
    type Output = Se2;
    fn mul(self, rhs: &Se2) -> Se2 {
        self.compose(rhs)
    }
}
