//! A formation's poses and twists as ROS 2 messages (REP 103: x forward, y left,
//! z up; twists in the body frame).
//!
//! SE(2) is the plane z = 0: a pose `(x, y, theta)` is the position `(x, y, 0)` and
//! the rotation by `theta` about z, `(0, 0, sin(theta / 2), cos(theta / 2))`; a twist
//! `(vx, vy, omega)` is `linear = (vx, vy, 0)`, `angular = (0, 0, omega)`. Read back,
//! a pose keeps its heading about z (the yaw of its quaternion) and a twist its
//! planar components; what lies out of the plane is left out. SE(3) takes every
//! component.

use crate::msgs::{Point, Pose, Quaternion, Twist, Vector3};
use formation_lie::{LieGroup, Se2, Se3, Twist as Twist2, Twist3};

/// Why a ROS pose is not a pose of the group.
#[derive(Debug, Clone, PartialEq)]
pub enum PoseError {
    /// A component is NaN or infinite.
    NotFinite,
    /// The quaternion is far from unit length (its norm).
    NotUnit(f64),
}

impl std::fmt::Display for PoseError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PoseError::NotFinite => write!(f, "a component is not a finite number"),
            PoseError::NotUnit(n) => write!(f, "its quaternion has norm {n}, not 1"),
        }
    }
}

impl std::error::Error for PoseError {}

/// How far a quaternion's norm may be from 1 (a robot's float32 arithmetic, rounded
/// again, stays well inside it); it is normalised before use.
pub const UNIT_TOLERANCE: f64 = 1e-3;

/// A group whose poses and twists a robot speaks in.
pub trait RobotGroup: LieGroup {
    /// The pose as `geometry_msgs/Pose`.
    fn to_ros_pose(&self) -> Pose;
    /// The pose of a `geometry_msgs/Pose` (SE(2): its yaw about z).
    fn from_ros_pose(pose: &Pose) -> Result<Self, PoseError>;
    /// The body twist as `geometry_msgs/Twist`.
    fn to_ros_twist(xi: Self::Tangent) -> Twist;
    /// The body twist of a `geometry_msgs/Twist` (SE(2): vx, vy, omega = angular.z).
    fn from_ros_twist(twist: &Twist) -> Self::Tangent;
    /// The pose for a message to a person: SE(2) `(x, y, theta)`, SE(3) its position
    /// and roll, pitch, yaw.
    fn describe(&self) -> String;
}

fn unit_quaternion(q: &Quaternion) -> Result<[f64; 4], PoseError> {
    let [w, x, y, z] = [q.w, q.x, q.y, q.z];
    if ![w, x, y, z].iter().all(|c| c.is_finite()) {
        return Err(PoseError::NotFinite);
    }
    let n = (w * w + x * x + y * y + z * z).sqrt();
    if (n - 1.0).abs() > UNIT_TOLERANCE {
        return Err(PoseError::NotUnit(n));
    }
    Ok([w / n, x / n, y / n, z / n])
}

fn finite_point(p: &Point) -> Result<[f64; 3], PoseError> {
    let v = [p.x, p.y, p.z];
    if v.iter().all(|c| c.is_finite()) {
        Ok(v)
    } else {
        Err(PoseError::NotFinite)
    }
}

impl RobotGroup for Se2 {
    fn to_ros_pose(&self) -> Pose {
        let half = 0.5 * self.theta();
        Pose {
            position: Point {
                x: self.x,
                y: self.y,
                z: 0.0,
            },
            orientation: Quaternion {
                x: 0.0,
                y: 0.0,
                z: half.sin(),
                w: half.cos(),
            },
        }
    }

    fn from_ros_pose(pose: &Pose) -> Result<Self, PoseError> {
        let [x, y, _] = finite_point(&pose.position)?;
        let [qw, qx, qy, qz] = unit_quaternion(&pose.orientation)?;
        let yaw = (2.0 * (qw * qz + qx * qy)).atan2(1.0 - 2.0 * (qy * qy + qz * qz));
        Ok(Se2::new(x, y, yaw))
    }

    fn to_ros_twist(xi: Twist2) -> Twist {
        Twist {
            linear: Vector3 {
                x: xi.vx,
                y: xi.vy,
                z: 0.0,
            },
            angular: Vector3 {
                x: 0.0,
                y: 0.0,
                z: xi.omega,
            },
        }
    }

    fn from_ros_twist(t: &Twist) -> Twist2 {
        Twist2 {
            vx: t.linear.x,
            vy: t.linear.y,
            omega: t.angular.z,
        }
    }

    fn describe(&self) -> String {
        format!(
            "(x, y, theta) = ({:.4}, {:.4}, {:.4})",
            self.x,
            self.y,
            self.theta()
        )
    }
}

impl RobotGroup for Se3 {
    fn to_ros_pose(&self) -> Pose {
        let [w, x, y, z] = self.q;
        let [px, py, pz] = self.p;
        Pose {
            position: Point {
                x: px,
                y: py,
                z: pz,
            },
            orientation: Quaternion { x, y, z, w },
        }
    }

    fn from_ros_pose(pose: &Pose) -> Result<Self, PoseError> {
        let p = finite_point(&pose.position)?;
        let [w, x, y, z] = unit_quaternion(&pose.orientation)?;
        Ok(Se3::from_quaternion(w, x, y, z).with_translation(p))
    }

    fn to_ros_twist(xi: Twist3) -> Twist {
        let v = |a: [f64; 3]| Vector3 {
            x: a[0],
            y: a[1],
            z: a[2],
        };
        Twist {
            linear: v(xi.v),
            angular: v(xi.w),
        }
    }

    fn from_ros_twist(t: &Twist) -> Twist3 {
        let a = |v: &Vector3| [v.x, v.y, v.z];
        Twist3 {
            v: a(&t.linear),
            w: a(&t.angular),
        }
    }

    fn describe(&self) -> String {
        let [x, y, z] = self.p;
        let [r, p, yaw] = self.rpy();
        format!(
            "(x, y, z) = ({x:.4}, {y:.4}, {z:.4}), (roll, pitch, yaw) = ({r:.4}, {p:.4}, {yaw:.4})"
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_planar_pose_and_twist_go_there_and_back() {
        let g = Se2::new(1.5, -2.0, 2.5);
        let back = Se2::from_ros_pose(&g.to_ros_pose()).unwrap();
        assert!((back.x - g.x).abs() < 1e-15 && (back.y - g.y).abs() < 1e-15);
        assert!((back.theta() - 2.5).abs() < 1e-14, "{}", back.theta());
        let xi = Twist2 {
            vx: 0.5,
            vy: -0.1,
            omega: 0.3,
        };
        assert_eq!(Se2::from_ros_twist(&Se2::to_ros_twist(xi)), xi);
    }

    #[test]
    fn a_heading_of_pi_reads_back_as_pi() {
        // theta = pi: the quaternion (0, 0, 1, 0) reads back as pi, not -pi's wrap.
        let g = Se2::new(0.0, 0.0, std::f64::consts::PI);
        let back = Se2::from_ros_pose(&g.to_ros_pose()).unwrap();
        assert!((back.theta().abs() - std::f64::consts::PI).abs() < 1e-12);
    }

    #[test]
    fn a_quaternion_far_from_unit_or_not_finite_is_refused() {
        let mut p = Se2::new(1.0, 1.0, 0.3).to_ros_pose();
        p.orientation.w *= 2.0;
        assert!(matches!(Se2::from_ros_pose(&p), Err(PoseError::NotUnit(_))));
        let mut p = Se2::new(1.0, 1.0, 0.3).to_ros_pose();
        p.position.x = f64::NAN;
        assert_eq!(Se2::from_ros_pose(&p), Err(PoseError::NotFinite));
        let zero = Pose {
            orientation: Quaternion {
                x: 0.0,
                y: 0.0,
                z: 0.0,
                w: 0.0,
            },
            ..Pose::default()
        };
        assert!(Se3::from_ros_pose(&zero).is_err());
    }

    #[test]
    fn a_spatial_pose_and_twist_go_there_and_back() {
        let g = Se3::new([1.0, 2.0, 3.0], 0.1, -0.4, 2.0);
        let back = Se3::from_ros_pose(&g.to_ros_pose()).unwrap();
        let d = g.between(&back).log();
        assert!(Se3::norm(d) < 1e-14, "{d:?}");
        let xi = Twist3 {
            v: [0.1, 0.2, 0.3],
            w: [-0.1, 0.05, 0.4],
        };
        assert_eq!(Se3::from_ros_twist(&Se3::to_ros_twist(xi)), xi);
    }
}
