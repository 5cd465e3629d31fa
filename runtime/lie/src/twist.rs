//! Body twists `xi = (vx, vy, omega)`, elements of se(2) identified with R^3.

use serde::{Deserialize, Serialize};
use std::ops::{Add, Mul, Neg, Sub};

/// A body twist (vx, vy, omega): linear velocity in the body frame and angular rate.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Twist {
    pub vx: f64,
    pub vy: f64,
    pub omega: f64,
}

impl Twist {
    pub const ZERO: Twist = Twist {
        vx: 0.0,
        vy: 0.0,
        omega: 0.0,
    };

    pub const fn new(vx: f64, vy: f64, omega: f64) -> Self {
        Twist { vx, vy, omega }
    }

    /// The hat map of Sect. 3.1: `[[0, -omega, vx], [omega, 0, vy], [0, 0, 0]]`, row major.
    pub fn hat(self) -> [[f64; 3]; 3] {
        [
            [0.0, -self.omega, self.vx],
            [self.omega, 0.0, self.vy],
            [0.0, 0.0, 0.0],
        ]
    }

    /// The vee map, inverse of [`Twist::hat`]; reads entries (0,2), (1,2) and (1,0).
    pub fn vee(m: &[[f64; 3]; 3]) -> Self {
        Twist::new(m[0][2], m[1][2], m[1][0])
    }

    /// Euclidean norm of (vx, vy, omega): the norm of the paper's inner product (Sect. 3.3).
    #[inline]
    pub fn norm(self) -> f64 {
        self.norm_squared().sqrt()
    }

    #[inline]
    pub fn norm_squared(self) -> f64 {
        self.vx * self.vx + self.vy * self.vy + self.omega * self.omega
    }

    #[inline]
    pub fn scale(self, k: f64) -> Self {
        Twist::new(self.vx * k, self.vy * k, self.omega * k)
    }

    pub fn is_finite(self) -> bool {
        self.vx.is_finite() && self.vy.is_finite() && self.omega.is_finite()
    }

    pub fn to_array(self) -> [f64; 3] {
        [self.vx, self.vy, self.omega]
    }
}

impl Add for Twist {
    type Output = Twist;
    #[inline]
    fn add(self, o: Twist) -> Twist {
        Twist::new(self.vx + o.vx, self.vy + o.vy, self.omega + o.omega)
    }
}

impl Sub for Twist {
    type Output = Twist;
    #[inline]
    fn sub(self, o: Twist) -> Twist {
        Twist::new(self.vx - o.vx, self.vy - o.vy, self.omega - o.omega)
    }
}

impl Neg for Twist {
    type Output = Twist;
    #[inline]
    fn neg(self) -> Twist {
        Twist::new(-self.vx, -self.vy, -self.omega)
    }
}

impl Mul<f64> for Twist {
    type Output = Twist;
    #[inline]
    fn mul(self, k: f64) -> Twist {
        self.scale(k)
    }
}
