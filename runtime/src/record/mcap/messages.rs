//! The messages of a record, from the rows of `trajectory.csv` (see the module
//! documentation of [`record::mcap`](super) for exactly which values are stored).

use super::McapError;
use super::events::Event;
use super::state::Judged;
use crate::record::Input;
use crate::record::rows::Row;
use foxglove::Encode;
use foxglove::messages::{FrameTransform, Log, Pose, PoseInFrame, Quaternion, Timestamp, Vector3};
use serde::Serialize;

/// The fixed frame every pose is in, and every agent's frame's parent.
pub const WORLD: &str = "world";

/// `(x, y, 0)`. A `-0.0` is stored as `0.0`, as protobuf would read it back anyway
/// (proto3 leaves zero fields out).
pub fn position(row: &Row) -> Vector3 {
    Vector3 {
        x: row.x + 0.0,
        y: row.y + 0.0,
        z: 0.0,
    }
}

/// The rotation by `theta` about z: `(0, 0, sin(theta / 2), cos(theta / 2))`, with
/// `theta` the heading as written and `-0.0` stored as `0.0`.
pub fn orientation(row: &Row) -> Quaternion {
    let (sin, cos) = (row.theta / 2.0).sin_cos();
    Quaternion {
        x: 0.0,
        y: 0.0,
        z: sin + 0.0,
        w: cos + 0.0,
    }
}

/// `foxglove.FrameTransform` from `world` to the agent's frame `id`.
pub fn transform(id: &str, row: &Row, stamp: Timestamp) -> FrameTransform {
    FrameTransform {
        timestamp: Some(stamp),
        parent_frame_id: WORLD.to_string(),
        child_frame_id: id.to_string(),
        translation: Some(position(row)),
        rotation: Some(orientation(row)),
    }
}

/// `foxglove.PoseInFrame`: the agent's pose in `world`.
pub fn pose(row: &Row, stamp: Timestamp) -> PoseInFrame {
    PoseInFrame {
        timestamp: Some(stamp),
        frame_id: WORLD.to_string(),
        pose: Some(Pose {
            position: Some(position(row)),
            orientation: Some(orientation(row)),
        }),
    }
}

/// The JSON message of `/formation/<id>/state`.
#[derive(Debug, Serialize)]
struct State {
    step: u64,
    t: f64,
    vx: f64,
    vy: f64,
    omega: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    error: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    cost: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    input: Option<&'static str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    input_step: Option<u64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    input_age_ns: Option<u64>,
}

/// Writes the state message of an agent at `step` (time `t`) into `buf` (cleared
/// first): the twist, a vehicle's error and cost so far, and (realtime runs) what the
/// state was computed from.
pub fn state(
    buf: &mut Vec<u8>,
    step: usize,
    t: f64,
    row: &Row,
    judged: Option<Judged>,
    input: Option<Input>,
) -> Result<(), McapError> {
    buf.clear();
    let parent = match input {
        Some(Input::Parent { step, age_ns }) => Some((step, age_ns)),
        _ => None,
    };
    let s = State {
        step: step as u64,
        t,
        vx: row.twist.vx,
        vy: row.twist.vy,
        omega: row.twist.omega,
        error: judged.map(|j| j.error),
        cost: judged.map(|j| j.cost),
        input: input.map(Input::name),
        input_step: parent.map(|p| p.0),
        input_age_ns: parent.map(|p| p.1),
    };
    serde_json::to_writer(buf, &s).map_err(|e| McapError::Encode(e.to_string()))
}

/// `foxglove.Log` of an event.
pub fn log(event: &Event, stamp: Timestamp) -> Log {
    Log {
        timestamp: Some(stamp),
        level: event.level.foxglove() as i32,
        message: event.message.clone(),
        name: event.name.clone(),
        file: String::new(),
        line: 0,
    }
}

/// Encodes a protobuf message into `buf` (cleared first).
pub fn encode(message: &impl Encode, buf: &mut Vec<u8>) -> Result<(), McapError> {
    buf.clear();
    message
        .encode(buf)
        .map_err(|e| McapError::Encode(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lie::Twist;

    #[test]
    fn a_heading_becomes_the_half_angle_quaternion_about_z() {
        let row = Row {
            x: -0.0,
            y: 2.5,
            theta: std::f64::consts::FRAC_PI_2,
            twist: Twist::ZERO,
        };
        let q = orientation(&row);
        assert_eq!((q.x, q.y), (0.0, 0.0));
        assert_eq!(q.z.to_bits(), std::f64::consts::FRAC_PI_4.sin().to_bits());
        assert_eq!(q.w.to_bits(), std::f64::consts::FRAC_PI_4.cos().to_bits());
        let p = position(&row);
        assert_eq!(p.x.to_bits(), 0.0f64.to_bits());
        assert_eq!((p.y, p.z), (2.5, 0.0));
    }

    #[test]
    fn a_state_is_json_with_error_and_cost_for_vehicles_only() {
        let row = Row {
            x: 0.0,
            y: 0.0,
            theta: 0.0,
            twist: Twist::new(1.0, -0.0, 0.25),
        };
        let mut buf = Vec::new();
        state(&mut buf, 3, 0.03, &row, None, None).expect("json");
        assert_eq!(
            String::from_utf8(buf.clone()).expect("utf-8"),
            r#"{"step":3,"t":0.03,"vx":1.0,"vy":-0.0,"omega":0.25}"#
        );
        let judged = Judged {
            error: 0.5,
            cost: 2.0,
        };
        state(&mut buf, 3, 0.03, &row, Some(judged), None).expect("json");
        let v: serde_json::Value = serde_json::from_slice(&buf).expect("parse");
        assert_eq!(
            (v["error"].as_f64(), v["cost"].as_f64()),
            (Some(0.5), Some(2.0))
        );
    }

    #[test]
    fn a_realtime_state_says_what_it_was_computed_from() {
        let row = Row {
            x: 0.0,
            y: 0.0,
            theta: 0.0,
            twist: Twist::new(1.0, 0.0, 0.0),
        };
        let mut buf = Vec::new();
        let from = Input::Parent {
            step: 2,
            age_ns: 81_234,
        };
        state(&mut buf, 3, 0.03, &row, None, Some(from)).expect("json");
        assert_eq!(
            String::from_utf8(buf.clone()).expect("utf-8"),
            r#"{"step":3,"t":0.03,"vx":1.0,"vy":0.0,"omega":0.0,"input":"parent","input_step":2,"input_age_ns":81234}"#
        );
        state(&mut buf, 3, 0.03, &row, None, Some(Input::CoastedWhileDown)).expect("json");
        let v: serde_json::Value = serde_json::from_slice(&buf).expect("parse");
        assert_eq!(v["input"], "coasted");
        assert!(v.get("input_step").is_none() && v.get("input_age_ns").is_none());
    }
}
