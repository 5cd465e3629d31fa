//! The schemas of a record: Foxglove's well-known protobuf schemas (from the
//! `foxglove` crate, as its viewers know them) and this project's JSON schemas of an
//! agent's state, one per group.

use super::McapError;
use foxglove::Encode;
use foxglove::messages::{FrameTransform, Log, PoseInFrame};

/// The name of the JSON schema of `/formation/<id>/state` on SE(2).
pub const STATE_SCHEMA: &str = "formation.AgentState";

/// The JSON schema of `/formation/<id>/state` on SE(2) (encoding `jsonschema`,
/// messages `json`).
pub const STATE_JSON_SCHEMA: &str = r#"{
  "title": "formation.AgentState",
  "description": "An agent of a formation run at one step: the twist it holds over the step and, for a vehicle, its formation error and its cost so far.",
  "type": "object",
  "properties": {
    "step": { "type": "integer", "description": "Step i; t = t0 + i dt" },
    "t": { "type": "number", "description": "Scenario time of the step, s (the t of trajectory.csv)" },
    "vx": { "type": "number", "description": "Body twist held over [t, t + dt): forward velocity, m/s" },
    "vy": { "type": "number", "description": "Body twist: lateral velocity, m/s" },
    "omega": { "type": "number", "description": "Body twist: turn rate, rad/s" },
    "error": { "type": "number", "description": "Vehicles: formation error |log(e*^-1 g_parent^-1 g)| at t" },
    "cost": { "type": "number", "description": "Vehicles: cost so far, 1/2 sum over t_j < min(t, tf) of |xi_e(t_j)|^2 dt; from tf on, the report's cost" },
    "input": { "type": "string", "enum": ["clock", "parent", "initial", "coasted", "missing"], "description": "Realtime runs (inputs.csv): what the state was computed from: its own clock (the reference), a parent state, the parent's initial state (no sample yet), its last twist while down, or nothing (the step never reached the record)" },
    "input_step": { "type": "integer", "description": "input = parent: the parent's step the law was evaluated on (extrapolated over the steps between)" },
    "input_age_ns": { "type": "integer", "description": "input = parent: that parent sample's age on arrival, receive minus send time, ns" }
  },
  "required": ["step", "t", "vx", "vy", "omega"]
}"#;

/// The name of the JSON schema of `/formation/<id>/state` on SE(3).
pub const STATE3_SCHEMA: &str = "formation.AgentStateSE3";

/// The JSON schema of `/formation/<id>/state` on SE(3): the row of trajectory.csv
/// (`x, y, z, qw, qx, qy, qz, vx, vy, vz, wx, wy, wz`), then what the SE(2) schema
/// adds to its twist.
pub const STATE3_JSON_SCHEMA: &str = r#"{
  "title": "formation.AgentStateSE3",
  "description": "An agent of an SE(3) formation run at one step: its row of trajectory.csv (its pose and the body twist it holds over the step) and, for a vehicle, its formation error and its cost so far.",
  "type": "object",
  "properties": {
    "step": { "type": "integer", "description": "Step i; t = t0 + i dt" },
    "t": { "type": "number", "description": "Scenario time of the step, s (the t of trajectory.csv)" },
    "x": { "type": "number", "description": "Position in the world frame: x, m" },
    "y": { "type": "number", "description": "Position in the world frame: y, m" },
    "z": { "type": "number", "description": "Position in the world frame: z, m" },
    "qw": { "type": "number", "description": "Attitude, the unit quaternion (Hamilton, scalar first, qw >= 0) that turns body vectors into world vectors: scalar part" },
    "qx": { "type": "number", "description": "Attitude quaternion: x" },
    "qy": { "type": "number", "description": "Attitude quaternion: y" },
    "qz": { "type": "number", "description": "Attitude quaternion: z" },
    "vx": { "type": "number", "description": "Body twist held over [t, t + dt): velocity along the body x axis, m/s" },
    "vy": { "type": "number", "description": "Body twist: velocity along the body y axis, m/s" },
    "vz": { "type": "number", "description": "Body twist: velocity along the body z axis, m/s" },
    "wx": { "type": "number", "description": "Body twist: angular velocity about the body x axis, rad/s" },
    "wy": { "type": "number", "description": "Body twist: angular velocity about the body y axis, rad/s" },
    "wz": { "type": "number", "description": "Body twist: angular velocity about the body z axis, rad/s" },
    "error": { "type": "number", "description": "Vehicles: formation error |log(e*^-1 g_parent^-1 g)| at t (the norm of the six twist coordinates)" },
    "cost": { "type": "number", "description": "Vehicles: cost so far, 1/2 sum over t_j < min(t, tf) of |xi_e(t_j)|^2 dt; from tf on, the report's cost" },
    "input": { "type": "string", "enum": ["clock", "parent", "initial", "coasted", "missing"], "description": "Realtime runs (inputs.csv): what the state was computed from: its own clock (the reference), a parent state, the parent's initial state (no sample yet), its last twist while down, or nothing (the step never reached the record)" },
    "input_step": { "type": "integer", "description": "input = parent: the parent's step the law was evaluated on (extrapolated over the steps between)" },
    "input_age_ns": { "type": "integer", "description": "input = parent: that parent sample's age on arrival, receive minus send time, ns" }
  },
  "required": ["step", "t", "x", "y", "z", "qw", "qx", "qy", "qz", "vx", "vy", "vz", "wx", "wy", "wz"]
}"#;

/// One schema as the MCAP file holds it.
#[derive(Debug, Clone, PartialEq)]
pub struct SchemaDef {
    pub name: String,
    pub encoding: String,
    pub data: Vec<u8>,
}

fn well_known<T: Encode>() -> Result<SchemaDef, McapError> {
    let s = T::get_schema().ok_or(McapError::Encode(
        "the foxglove crate gave no schema for a well-known message".to_string(),
    ))?;
    Ok(SchemaDef {
        name: s.name,
        encoding: s.encoding,
        data: s.data.into_owned(),
    })
}

/// `foxglove.FrameTransform` (protobuf).
pub fn frame_transform() -> Result<SchemaDef, McapError> {
    well_known::<FrameTransform>()
}

/// `foxglove.PoseInFrame` (protobuf).
pub fn pose_in_frame() -> Result<SchemaDef, McapError> {
    well_known::<PoseInFrame>()
}

/// `foxglove.Log` (protobuf).
pub fn log() -> Result<SchemaDef, McapError> {
    well_known::<Log>()
}

/// [`STATE_JSON_SCHEMA`].
pub fn state() -> SchemaDef {
    json(STATE_SCHEMA, STATE_JSON_SCHEMA)
}

/// [`STATE3_JSON_SCHEMA`].
pub fn state3() -> SchemaDef {
    json(STATE3_SCHEMA, STATE3_JSON_SCHEMA)
}

fn json(name: &str, schema: &str) -> SchemaDef {
    SchemaDef {
        name: name.to_string(),
        encoding: "jsonschema".to_string(),
        data: schema.as_bytes().to_vec(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_well_known_schemas_are_foxglove_protobuf_and_the_state_schema_is_json() {
        for (s, name) in [
            (frame_transform(), "foxglove.FrameTransform"),
            (pose_in_frame(), "foxglove.PoseInFrame"),
            (log(), "foxglove.Log"),
        ] {
            let s = s.expect("schema");
            assert_eq!((s.name.as_str(), s.encoding.as_str()), (name, "protobuf"));
            assert!(!s.data.is_empty());
        }
        let v: serde_json::Value =
            serde_json::from_slice(&state().data).expect("the state schema is JSON");
        assert_eq!(v["title"], STATE_SCHEMA);
    }

    #[test]
    fn the_se3_state_schema_names_and_requires_every_column_of_the_se3_row() {
        let s = state3();
        assert_eq!(
            (s.name.as_str(), s.encoding.as_str()),
            (STATE3_SCHEMA, "jsonschema")
        );
        let v: serde_json::Value =
            serde_json::from_slice(&s.data).expect("the SE(3) state schema is JSON");
        assert_eq!(v["title"], STATE3_SCHEMA);
        let columns = <formation_lie::Se3 as crate::RecordGroup>::COLUMNS;
        let required: Vec<&str> = v["required"]
            .as_array()
            .expect("required")
            .iter()
            .map(|k| k.as_str().expect("a key"))
            .collect();
        assert_eq!(required[..2], ["step", "t"]);
        assert_eq!(&required[2..], columns);
        for key in columns.iter().chain(&["error", "cost", "input"]) {
            assert!(v["properties"][key]["description"].is_string(), "{key}");
        }
    }
}
