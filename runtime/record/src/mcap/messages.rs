//! The messages of a record, from the rows of `trajectory.csv` (see the module
//! documentation of [`record::mcap`](super) for exactly which values are stored).

use super::McapError;
use super::events::Event;
use super::fields::StateRow;
use super::state::Judged;
use crate::Input;
use crate::rows::PoseRow;
use foxglove::Encode;
use foxglove::messages::{FrameTransform, Log, Pose, PoseInFrame, Quaternion, Timestamp, Vector3};
use serde::Serialize;

/// The fixed frame every pose is in, and every agent's frame's parent.
pub const WORLD: &str = "world";

/// The row's position: SE(2) `(x, y, 0)`, SE(3) `(x, y, z)`. A `-0.0` is stored as
/// `0.0`, as protobuf would read it back anyway (proto3 leaves zero fields out).
pub fn position<R: PoseRow>(row: &R) -> Vector3 {
    let [x, y, z] = row.position();
    Vector3 {
        x: x + 0.0,
        y: y + 0.0,
        z: z + 0.0,
    }
}

/// The row's rotation, with `-0.0` stored as `0.0`: SE(2) the rotation by `theta`
/// about z, `(0, 0, sin(theta / 2), cos(theta / 2))` with `theta` the heading as
/// written; SE(3) the quaternion as written (`qw >= 0`).
pub fn orientation<R: PoseRow>(row: &R) -> Quaternion {
    let [w, x, y, z] = row.quaternion();
    Quaternion {
        x: x + 0.0,
        y: y + 0.0,
        z: z + 0.0,
        w: w + 0.0,
    }
}

/// `foxglove.FrameTransform` from `world` to the agent's frame `id`.
pub fn transform<R: PoseRow>(id: &str, row: &R, stamp: Timestamp) -> FrameTransform {
    FrameTransform {
        timestamp: Some(stamp),
        parent_frame_id: WORLD.to_string(),
        child_frame_id: id.to_string(),
        translation: Some(position(row)),
        rotation: Some(orientation(row)),
    }
}

/// `foxglove.PoseInFrame`: the agent's pose in `world`.
pub fn pose<R: PoseRow>(row: &R, stamp: Timestamp) -> PoseInFrame {
    PoseInFrame {
        timestamp: Some(stamp),
        frame_id: WORLD.to_string(),
        pose: Some(Pose {
            position: Some(position(row)),
            orientation: Some(orientation(row)),
        }),
    }
}

/// The JSON message of `/formation/<id>/state`: `step, t`, the row's fields
/// ([`StateRow`]), then the rest.
#[derive(Debug, Serialize)]
struct State<F> {
    step: u64,
    t: f64,
    #[serde(flatten)]
    row: F,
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
/// first): the row's fields (SE(2) the twist, SE(3) the whole row), a vehicle's error
/// and cost so far, and (realtime runs) what the state was computed from.
pub fn state<R: StateRow>(
    buf: &mut Vec<u8>,
    step: usize,
    t: f64,
    row: &R,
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
        row: row.fields(),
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
    use crate::Row;
    use formation_lie::Twist;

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

    /// `R v` by Rodrigues' formula for the rotation by `angle` about the unit `axis`.
    fn rodrigues(axis: [f64; 3], angle: f64, v: [f64; 3]) -> [f64; 3] {
        let (s, c) = angle.sin_cos();
        let k_dot_v = axis[0] * v[0] + axis[1] * v[1] + axis[2] * v[2];
        let k_x_v = [
            axis[1] * v[2] - axis[2] * v[1],
            axis[2] * v[0] - axis[0] * v[2],
            axis[0] * v[1] - axis[1] * v[0],
        ];
        [0, 1, 2].map(|i| v[i] * c + k_x_v[i] * s + axis[i] * k_dot_v * (1.0 - c))
    }

    /// `q (0, v) q*` for the foxglove quaternion `q`.
    fn rotate(q: &Quaternion, v: [f64; 3]) -> [f64; 3] {
        let (w, u) = (q.w, [q.x, q.y, q.z]);
        let cross = |a: [f64; 3], b: [f64; 3]| {
            [
                a[1] * b[2] - a[2] * b[1],
                a[2] * b[0] - a[0] * b[2],
                a[0] * b[1] - a[1] * b[0],
            ]
        };
        let t = cross(u, v).map(|c| 2.0 * c);
        let ut = cross(u, t);
        [0, 1, 2].map(|i| v[i] + w * t[i] + ut[i])
    }

    #[test]
    fn an_se3_rotation_about_any_axis_is_its_half_angle_quaternion_with_z_carried() {
        use crate::{RecordGroup, State};
        use formation_lie::{Se3, Twist3};
        let axis = [1.0 / 3.0, 2.0 / 3.0, -2.0 / 3.0];
        let angle = 2.5;
        let rotation = Se3::exp(Twist3::new([0.0; 3], axis.map(|a| a * angle)));
        let p = [1.5, -2.0, 3.25];
        let stamp = Timestamp::new(4, 500_000_000);
        let (s, c) = (angle / 2.0).sin_cos();
        // The same pose held as q and as -q: the record writes qw >= 0 for both.
        for q in [rotation.q, rotation.q.map(|x| -x)] {
            let state = State {
                pose: Se3 { q, p },
                twist: Twist3::ZERO,
            };
            let row = Se3::file_row(&state);
            let ft = transform("v2", &row, stamp);
            assert_eq!(
                (ft.parent_frame_id.as_str(), ft.child_frame_id.as_str()),
                (WORLD, "v2")
            );
            let r = ft.rotation.expect("rotation");
            let want = [c, axis[0] * s, axis[1] * s, axis[2] * s];
            for (got, want) in [r.w, r.x, r.y, r.z].into_iter().zip(want) {
                assert!((got - want).abs() < 1e-15, "{r:?} vs {want:?}");
            }
            // It turns body vectors as the rotation does.
            for v in [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.3, -0.4, 2.0]] {
                let (got, want) = (rotate(&r, v), rodrigues(axis, angle, v));
                for i in 0..3 {
                    assert!((got[i] - want[i]).abs() < 1e-14, "{got:?} vs {want:?}");
                }
            }
            let t = ft.translation.expect("translation");
            assert_eq!([t.x, t.y, t.z], p);
            let pose = pose(&row, stamp).pose.expect("pose");
            assert_eq!(pose.position, Some(t));
            assert_eq!(pose.orientation, Some(r));
        }
    }

    #[test]
    fn an_se3_state_holds_the_whole_row_then_error_and_cost() {
        use crate::Row3;
        use formation_lie::Twist3;
        let row = Row3 {
            p: [1.0, -0.0, 2.5],
            q: [0.5, 0.5, -0.5, 0.5],
            twist: Twist3::new([1.0, -0.0, 0.2], [0.0, 0.125, -0.15]),
        };
        let judged = Judged {
            error: 0.25,
            cost: 3.0,
        };
        let mut buf = Vec::new();
        state(&mut buf, 7, 0.07, &row, Some(judged), None).expect("json");
        assert_eq!(
            String::from_utf8(buf).expect("utf-8"),
            r#"{"step":7,"t":0.07,"x":1.0,"y":-0.0,"z":2.5,"qw":0.5,"qx":0.5,"qy":-0.5,"qz":0.5,"vx":1.0,"vy":-0.0,"vz":0.2,"wx":0.0,"wy":0.125,"wz":-0.15,"error":0.25,"cost":3.0}"#
        );
        // The protobuf messages store -0.0 as 0.0; the state keeps it.
        assert_eq!(position(&row).y.to_bits(), 0.0f64.to_bits());
    }
}
