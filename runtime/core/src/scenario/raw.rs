//! The scenario file exactly as written: serde types with spans, before any validation.
//!
//! Every table denies unknown keys. Numbers are read as `f64` (TOML integers are
//! accepted and converted); whether they are finite, positive and consistent is
//! checked later, in `validate`, so that every such problem is reported at once.
//!
//! Poses, twists and e* accept the keys of both groups, every one optional: which
//! keys a table needs, and which belong to the other group, depends on the file's
//! `group`, and `keys` says so with the position of the key.

use formation_lie::GroupKind;
use serde::Deserialize;
use serde::de::{self, Deserializer, Visitor};
use std::fmt;
use toml::Spanned;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawScenario {
    /// Defaults to SE(2).
    /// The Lie group the vehicles' poses live in.
    pub group: Option<Spanned<GroupKind>>,
    pub name: Spanned<String>,
    pub t0: Spanned<f64>,
    pub tf: Spanned<f64>,
    /// Defaults to `tf`.
    pub t_end: Option<Spanned<f64>>,
    pub dt: Spanned<f64>,
    pub law: Spanned<RawLaw>,
    pub reference: Spanned<RawReference>,
    /// A missing `[[vehicles]]` is reported by validation ("no vehicles"), not by serde.
    #[serde(default)]
    pub vehicles: Vec<Spanned<RawVehicle>>,
    pub monitor: Option<Spanned<RawMonitor>>,
    /// Faults to inject (`[[faults]]`), in any order.
    #[serde(default)]
    pub faults: Vec<Spanned<RawFault>>,
    pub supervision: Option<Spanned<RawSupervision>>,
    /// Every vehicle's body, unless its own `plant` says otherwise key by key.
    pub plant: Option<Spanned<RawPlant>>,
}

/// A vehicle's body (`[plant]`, or a vehicle's `plant`): every key optional.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawPlant {
    pub lag: Option<Spanned<f64>>,
    pub max_twist: Option<Spanned<RawTwist>>,
    pub disturbance: Option<Spanned<RawTwist>>,
    pub process_noise: Option<Spanned<RawTwist>>,
    pub pose_noise: Option<Spanned<RawPose>>,
    /// A number, so that a fraction or a negative count is reported with its position.
    pub delay_steps: Option<Spanned<f64>>,
    pub compensate_delay: Option<Spanned<bool>>,
    pub dropout: Option<Spanned<f64>>,
    pub seed: Option<Spanned<i64>>,
}

/// `{ at = 2.0, kill = "v3" }` or `{ at = 1.0, stop = "v2", duration = 0.5 }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawFault {
    pub at: Spanned<f64>,
    pub kill: Option<Spanned<String>>,
    pub stop: Option<Spanned<String>>,
    /// A partition: the named host's gateway drops all traffic for `duration`.
    pub cut: Option<Spanned<String>>,
    pub duration: Option<Spanned<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSupervision {
    pub on_crash: Option<Spanned<RawOnCrash>>,
    pub max_restarts: Option<Spanned<u32>>,
    pub restart_backoff_ms: Option<Spanned<u64>>,
    pub stall_timeout_ms: Option<Spanned<u64>>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawOnCrash {
    Restart,
    Reparent,
    Abort,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawLaw {
    pub kind: Spanned<RawLawKind>,
    /// Defaults to 0.6, the paper's value.
    pub alpha: Option<Spanned<f64>>,
    /// Required for, and only allowed with, `kind = "smooth"`.
    pub tau: Option<Spanned<f64>>,
    /// Defaults to `zoh`.
    pub discretization: Option<Spanned<RawDiscretization>>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawLawKind {
    Switching,
    OpenLoop,
    Smooth,
    Geodesic,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawDiscretization {
    Zoh,
    Exact,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawReference {
    pub pose: Spanned<RawPose>,
    pub twist: Spanned<RawTwist>,
    /// Defaults to `placement::DEFAULT_HOST`.
    pub host: Option<Spanned<String>>,
}

/// A pose: `{ x, y, theta }` on SE(2); `{ x, y, z, roll, pitch, yaw }` or
/// `{ x, y, z, qw, qx, qy, qz }` on SE(3).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawPose {
    pub x: Option<Spanned<f64>>,
    pub y: Option<Spanned<f64>>,
    pub z: Option<Spanned<f64>>,
    pub theta: Option<Spanned<f64>>,
    pub roll: Option<Spanned<f64>>,
    pub pitch: Option<Spanned<f64>>,
    pub yaw: Option<Spanned<f64>>,
    pub qw: Option<Spanned<f64>>,
    pub qx: Option<Spanned<f64>>,
    pub qy: Option<Spanned<f64>>,
    pub qz: Option<Spanned<f64>>,
}

/// A body twist: `{ vx, vy, omega }` on SE(2), `{ vx, vy, vz, wx, wy, wz }` on SE(3).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawTwist {
    pub vx: Option<Spanned<f64>>,
    pub vy: Option<Spanned<f64>>,
    pub omega: Option<Spanned<f64>>,
    pub vz: Option<Spanned<f64>>,
    pub wx: Option<Spanned<f64>>,
    pub wy: Option<Spanned<f64>>,
    pub wz: Option<Spanned<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawVehicle {
    pub id: Spanned<String>,
    pub parent: Spanned<String>,
    pub pose: Spanned<RawPose>,
    pub desired: Spanned<RawDesired>,
    /// Defaults to `holonomic`.
    pub model: Option<Spanned<RawModel>>,
    /// Defaults to the reference's host.
    pub host: Option<Spanned<String>>,
    /// This vehicle's body: `[plant]`'s keys overridden by these, key by key.
    pub plant: Option<Spanned<RawPlant>>,
    /// This vehicle is a ROS 2 robot: its topics (every key optional).
    pub ros2: Option<Spanned<RawRos2>>,
}

/// A vehicle's `ros2 = { ... }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRos2 {
    pub namespace: Option<Spanned<String>>,
    pub cmd: Option<Spanned<String>>,
    pub cmd_type: Option<Spanned<RawCmdType>>,
    pub pose: Option<Spanned<String>>,
    pub pose_type: Option<Spanned<RawPoseType>>,
    pub domain: Option<Spanned<i64>>,
    pub keys: Option<Spanned<RawKeyStyle>>,
    pub frame: Option<Spanned<RawPose>>,
    pub stale_after: Option<Spanned<f64>>,
    pub start_tolerance: Option<Spanned<f64>>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
pub(crate) enum RawCmdType {
    Twist,
    TwistStamped,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum RawKeyStyle {
    RmwZenoh,
    #[serde(rename = "ros2dds")]
    Ros2Dds,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
pub(crate) enum RawPoseType {
    Odometry,
    PoseStamped,
}

/// e*: like a pose, but the SE(2) heading may be left to the non-holonomic condition.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawDesired {
    pub x: Option<Spanned<f64>>,
    pub y: Option<Spanned<f64>>,
    pub z: Option<Spanned<f64>>,
    pub theta: Option<Spanned<RawHeading>>,
    pub roll: Option<Spanned<f64>>,
    pub pitch: Option<Spanned<f64>>,
    pub yaw: Option<Spanned<f64>>,
    pub qw: Option<Spanned<f64>>,
    pub qx: Option<Spanned<f64>>,
    pub qy: Option<Spanned<f64>>,
    pub qz: Option<Spanned<f64>>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawModel {
    Holonomic,
    Unicycle,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawMonitor {
    /// Defaults to 1e-3.
    pub tolerance: Option<Spanned<f64>>,
    /// Defaults to the reference's host.
    pub host: Option<Spanned<String>>,
}

/// A desired heading: radians, or a word (only `"nonholonomic"` is valid, which
/// validation checks so that it can say so with the key's position).
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum RawHeading {
    Radians(f64),
    Word(String),
}

impl<'de> Deserialize<'de> for RawHeading {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_any(HeadingVisitor)
    }
}

struct HeadingVisitor;

impl Visitor<'_> for HeadingVisitor {
    type Value = RawHeading;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a number (radians) or the string \"nonholonomic\"")
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<RawHeading, E> {
        Ok(RawHeading::Radians(v))
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<RawHeading, E> {
        Ok(RawHeading::Radians(v as f64))
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<RawHeading, E> {
        Ok(RawHeading::Radians(v as f64))
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<RawHeading, E> {
        Ok(RawHeading::Word(v.to_owned()))
    }
}
