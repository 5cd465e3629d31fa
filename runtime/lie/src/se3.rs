//! Poses in space: elements of SE(3), stored as a unit quaternion and a translation.
//!
//! The paper works on SE(2), and its Remark 5 (end of Sect. 4.2) states that the
//! holonomic results of that section carry over to multi-vehicle systems on SE(3)
//! "with no essential difference": the laws use only exp, log, Ad and the group
//! product, which this module provides for SE(3) with the same conventions as
//! [`Se2`](super::Se2) (body twists, `g' = g hat(xi)`, relative configuration
//! `g_j^-1 g_k`).

use super::Twist3;
use super::series::{so3_exp_coefficients, so3_log_coefficient};
use super::twist3::cross;
use serde::{Deserialize, Serialize};
use std::ops::Mul;

/// Below this `|q_v| / q_w` (a rotation angle of about 2e-4) the logarithm's
/// `theta / |q_v| = 2 atan(r) / (r q_w)` uses its series in `r = |q_v| / q_w`;
/// truncation after `r^4` leaves under 1e-25.
const SMALL_QV: f64 = 1e-4;

/// A pose `g = [[R, p], [0, 1]]` in space.
///
/// The rotation is the unit quaternion `q = (w, x, y, z)`: Hamilton's product, scalar
/// first, acting actively (`R v = q (0, v) q*` turns a body-frame vector into the world
/// frame, and `q1 q2` is `R1 R2`). `p` is the position in the world frame.
///
/// `q` and `-q` are the same rotation. [`Se3::exp`] returns `q_w = cos(|w| / 2) >= 0`
/// for rotation angles up to pi and [`Se3::log`] maps `q` and `-q` to the same twist,
/// but products are not brought to `q_w >= 0`, so two equal poses may hold opposite
/// quaternions (and then compare unequal with `==`, which compares the stored numbers);
/// compare poses through [`Se3::matrix`] or `log(a^-1 b)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Se3 {
    /// `(w, x, y, z)`, unit length.
    pub q: [f64; 4],
    /// The translation `(x, y, z)`.
    pub p: [f64; 3],
}

impl Default for Se3 {
    fn default() -> Self {
        Se3::IDENTITY
    }
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The Hamilton product `a b` of quaternions stored scalar first.
fn quaternion_product(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ]
}

/// `q (0, v) q*` for a unit `q`, as `v + w t + u x t` with `t = 2 u x v`.
fn rotate_by(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    let u = [q[1], q[2], q[3]];
    let t = cross(u, v).map(|c| 2.0 * c);
    let ut = cross(u, t);
    [
        v[0] + q[0] * t[0] + ut[0],
        v[1] + q[0] * t[1] + ut[1],
        v[2] + q[0] * t[2] + ut[2],
    ]
}

fn conjugate(q: [f64; 4]) -> [f64; 4] {
    [q[0], -q[1], -q[2], -q[3]]
}

impl Se3 {
    pub const IDENTITY: Se3 = Se3 {
        q: [1.0, 0.0, 0.0, 0.0],
        p: [0.0; 3],
    };

    /// The pose at position `p` with attitude `R = Rz(yaw) Ry(pitch) Rx(roll)`.
    pub fn new(p: [f64; 3], roll: f64, pitch: f64, yaw: f64) -> Self {
        Se3::from_rpy(roll, pitch, yaw).with_translation(p)
    }

    /// The pure translation by `p`.
    pub fn from_translation(p: [f64; 3]) -> Self {
        Se3::IDENTITY.with_translation(p)
    }

    /// The pure rotation `R = Rz(yaw) Ry(pitch) Rx(roll)` (radians): roll about the
    /// body x axis first, then pitch about y, then yaw about z, all about fixed axes.
    pub fn from_rpy(roll: f64, pitch: f64, yaw: f64) -> Self {
        let (sr, cr) = (0.5 * roll).sin_cos();
        let (sp, cp) = (0.5 * pitch).sin_cos();
        let (sy, cy) = (0.5 * yaw).sin_cos();
        // qz(yaw) qy(pitch) qx(roll), expanded.
        Se3 {
            q: [
                cr * cp * cy + sr * sp * sy,
                sr * cp * cy - cr * sp * sy,
                cr * sp * cy + sr * cp * sy,
                cr * cp * sy - sr * sp * cy,
            ],
            p: [0.0; 3],
        }
    }

    /// The roll, pitch and yaw of the rotation, `[roll, pitch, yaw]` with
    /// `R = Rz(yaw) Ry(pitch) Rx(roll)`: the inverse of [`Se3::from_rpy`] for pitch in
    /// `(-pi/2, pi/2)`, roll and yaw in `(-pi, pi]`. At a pitch of `+-pi/2` (gimbal
    /// lock) only `roll -+ yaw` is determined, and it is given as the roll with a
    /// yaw of 0.
    pub fn rpy(&self) -> [f64; 3] {
        let r = self.rotation_matrix();
        let cos_pitch = r[0][0].hypot(r[1][0]);
        let pitch = (-r[2][0]).atan2(cos_pitch);
        if cos_pitch < 1e-12 {
            return [(-r[1][2]).atan2(r[1][1]), pitch, 0.0];
        }
        [r[2][1].atan2(r[2][2]), pitch, r[1][0].atan2(r[0][0])]
    }

    /// The pure rotation by the quaternion `w + x i + y j + z k`, scaled to unit length
    /// (it must not be zero).
    pub fn from_quaternion(w: f64, x: f64, y: f64, z: f64) -> Self {
        Se3 {
            q: [w, x, y, z],
            p: [0.0; 3],
        }
        .renormalized()
    }

    /// The same rotation at position `p`.
    pub fn with_translation(self, p: [f64; 3]) -> Self {
        Se3 { q: self.q, p }
    }

    /// The group inverse `g^-1 = [[R^T, -R^T p], [0, 1]]`.
    pub fn inverse(&self) -> Se3 {
        let q = conjugate(self.q);
        Se3 {
            q,
            p: rotate_by(q, self.p).map(|c| -c),
        }
    }

    /// The group product `self * other` (matrix product of the homogeneous forms).
    pub fn compose(&self, other: &Se3) -> Se3 {
        let r = self.rotate(other.p);
        Se3 {
            q: quaternion_product(self.q, other.q),
            p: [self.p[0] + r[0], self.p[1] + r[1], self.p[2] + r[2]],
        }
    }

    /// `self^-1 * other`, the pose of `other` seen from `self`.
    pub fn between(&self, other: &Se3) -> Se3 {
        self.inverse().compose(other)
    }

    /// The exponential map `exp(hat(xi))`, in closed form: the quaternion
    /// `(cos(t/2), sin(t/2) w / t)` with `t = |w|` (Rodrigues) and the translation
    /// `V v = v + (1 - cos t) / t^2 w x v + (t - sin t) / t^3 w x (w x v)`.
    /// Below a rotation angle of 0.1 the coefficients come from their series.
    pub fn exp(xi: Twist3) -> Se3 {
        let (v, w) = (xi.v, xi.w);
        let t = dot(w, w).sqrt();
        let (s, c) = (0.5 * t).sin_cos();
        let (k, a, b) = so3_exp_coefficients(t, s, c);
        let wv = cross(w, v);
        let wwv = cross(w, wv);
        Se3 {
            q: [c, k * w[0], k * w[1], k * w[2]],
            p: [
                v[0] + a * wv[0] + b * wwv[0],
                v[1] + a * wv[1] + b * wwv[1],
                v[2] + a * wv[2] + b * wwv[2],
            ],
        }
    }

    /// The rotation vector, the angle `theta` and `cot(theta / 2) = q_w / |q_v|` of the
    /// quaternion after bringing it to `q_w >= 0` (the cotangent is infinite, and
    /// unused, in the series branch).
    fn rotation_log_parts(&self) -> ([f64; 3], f64, f64) {
        let sign = if self.q[0] < 0.0 { -1.0 } else { 1.0 };
        let [c, x, y, z] = self.q.map(|e| sign * e);
        let s = (x * x + y * y + z * z).sqrt();
        // theta / s, with theta = 2 atan2(s, c) in [0, pi].
        let (scale, cot_half) = if s < SMALL_QV * c {
            let r = s / c;
            let r2 = r * r;
            (2.0 / c * (1.0 - r2 * (1.0 / 3.0 - r2 / 5.0)), f64::INFINITY)
        } else {
            // 1 / s is independent of the atan2, so the two overlap.
            let inv_s = 1.0 / s;
            (2.0 * s.atan2(c) * inv_s, c * inv_s)
        };
        ([scale * x, scale * y, scale * z], scale * s, cot_half)
    }

    /// The rotation vector `w` of the rotation (`exp([w]_x) = R`), with `|w|` in
    /// `[0, pi]`: `2 atan2(|q_v|, q_w) q_v / |q_v|` after bringing `q` to `q_w >= 0`.
    ///
    /// The `atan2` keeps the angle accurate over all of `[0, pi]`, where the `acos` of
    /// `(tr R - 1) / 2` loses half the digits near pi (and the `acos` of `q_w` near 0);
    /// at exactly pi both `w` and `-w` are valid and the sign of `q_v` picks one.
    pub fn rotation_log(&self) -> [f64; 3] {
        self.rotation_log_parts().0
    }

    /// The logarithm, the inverse of [`Se3::exp`] for rotation angles in `[0, pi)`:
    /// `w` from [`Se3::rotation_log`], and
    /// `v = V^-1 p = p - w x p / 2 + (1 - (t/2) cot(t/2)) / t^2 w x (w x p)`.
    ///
    /// The cotangent is `q_w / |q_v|`, so the coefficient needs no trigonometric call
    /// and stays finite at pi (where it is `1 / pi^2`); below a rotation angle of 0.1 it
    /// comes from its series.
    pub fn log(&self) -> Twist3 {
        let (w, t, cot_half) = self.rotation_log_parts();
        let k = so3_log_coefficient(t, cot_half);
        let p = self.p;
        let wp = cross(w, p);
        let wwp = cross(w, wp);
        Twist3 {
            v: [
                p[0] - 0.5 * wp[0] + k * wwp[0],
                p[1] - 0.5 * wp[1] + k * wwp[1],
                p[2] - 0.5 * wp[2] + k * wwp[2],
            ],
            w,
        }
    }

    /// The adjoint action `Ad_g xi = vee(g hat(xi) g^-1) = (R v + p x R w, R w)`.
    pub fn adjoint(&self, xi: Twist3) -> Twist3 {
        let rv = self.rotate(xi.v);
        let rw = self.rotate(xi.w);
        let prw = cross(self.p, rw);
        Twist3 {
            v: [rv[0] + prw[0], rv[1] + prw[1], rv[2] + prw[2]],
            w: rw,
        }
    }

    /// `Ad_{g^-1} xi = (R^T (v - p x w), R^T w)`, without forming the inverse.
    pub fn adjoint_inv(&self, xi: Twist3) -> Twist3 {
        let pw = cross(self.p, xi.w);
        let v = [xi.v[0] - pw[0], xi.v[1] - pw[1], xi.v[2] - pw[2]];
        Twist3 {
            v: self.rotate_inv(v),
            w: self.rotate_inv(xi.w),
        }
    }

    /// The pose with its quaternion scaled back to unit length.
    pub fn renormalized(&self) -> Se3 {
        let n = self.quaternion_norm();
        Se3 {
            q: self.q.map(|e| e / n),
            p: self.p,
        }
    }

    /// Rotates a body-frame vector into the world frame: `R v`.
    pub fn rotate(&self, v: [f64; 3]) -> [f64; 3] {
        rotate_by(self.q, v)
    }

    /// Rotates a world-frame vector into the body frame: `R^T v`.
    pub fn rotate_inv(&self, v: [f64; 3]) -> [f64; 3] {
        rotate_by(conjugate(self.q), v)
    }

    /// The rotation matrix `R`, row major.
    pub fn rotation_matrix(&self) -> [[f64; 3]; 3] {
        let [w, x, y, z] = self.q;
        [
            [
                1.0 - 2.0 * (y * y + z * z),
                2.0 * (x * y - w * z),
                2.0 * (x * z + w * y),
            ],
            [
                2.0 * (x * y + w * z),
                1.0 - 2.0 * (x * x + z * z),
                2.0 * (y * z - w * x),
            ],
            [
                2.0 * (x * z - w * y),
                2.0 * (y * z + w * x),
                1.0 - 2.0 * (x * x + y * y),
            ],
        ]
    }

    /// The homogeneous 4x4 matrix `[[R, p], [0, 1]]`, row major.
    pub fn matrix(&self) -> [[f64; 4]; 4] {
        let r = self.rotation_matrix();
        let p = self.p;
        [
            [r[0][0], r[0][1], r[0][2], p[0]],
            [r[1][0], r[1][1], r[1][2], p[1]],
            [r[2][0], r[2][1], r[2][2], p[2]],
            [0.0, 0.0, 0.0, 1.0],
        ]
    }

    /// The Euclidean length of the quaternion (1 for a rigid pose).
    pub fn quaternion_norm(&self) -> f64 {
        self.q.iter().map(|e| e * e).sum::<f64>().sqrt()
    }

    /// Every component finite.
    pub fn is_finite(&self) -> bool {
        self.q.iter().chain(&self.p).all(|c| c.is_finite())
    }

    /// Finite with a quaternion whose length is within `tol` of 1.
    pub fn is_rigid(&self, tol: f64) -> bool {
        self.is_finite() && (self.quaternion_norm() - 1.0).abs() <= tol
    }
}

impl Mul for Se3 {
    type Output = Se3;
    fn mul(self, rhs: Se3) -> Se3 {
        self.compose(&rhs)
    }
}

impl Mul for &Se3 {
    type Output = Se3;
    fn mul(self, rhs: &Se3) -> Se3 {
        self.compose(rhs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quaternion_product_is_hamiltons() {
        // i j = k, j k = i, k i = j, i^2 = -1.
        let (i, j, k) = (
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        );
        assert_eq!(quaternion_product(i, j), k);
        assert_eq!(quaternion_product(j, k), i);
        assert_eq!(quaternion_product(k, i), j);
        assert_eq!(quaternion_product(i, i), [-1.0, 0.0, 0.0, 0.0]);
        assert_eq!(quaternion_product(j, i), [0.0, 0.0, 0.0, -1.0]);
    }

    #[test]
    fn a_quarter_turn_about_z_is_active() {
        let g = Se3::from_rpy(0.0, 0.0, std::f64::consts::FRAC_PI_2);
        let v = g.rotate([1.0, 0.0, 0.0]);
        assert!((v[0]).abs() < 1e-15 && (v[1] - 1.0).abs() < 1e-15 && v[2].abs() < 1e-15);
    }

    #[test]
    fn log_series_branch_meets_the_closed_form() {
        // Rotation angles either side of the switch of the theta / |q_v| series.
        for r in [SMALL_QV * (1.0 - 1e-9), SMALL_QV * (1.0 + 1e-9)] {
            let half = r.atan();
            let g = Se3::from_quaternion(half.cos(), half.sin(), 0.0, 0.0);
            let w = g.rotation_log();
            assert!(((w[0] - 2.0 * half) / (2.0 * half)).abs() < 2e-15, "{w:?}");
            assert_eq!((w[1], w[2]), (0.0, 0.0));
        }
    }
}
