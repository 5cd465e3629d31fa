//! The channels of a record and their topics: per agent `/formation/<id>/transform`
//! (`foxglove.FrameTransform`, world -> agent), `/formation/<id>/pose`
//! (`foxglove.PoseInFrame` in `world`) and `/formation/<id>/state` (JSON, the
//! group's schema: [`STATE_SCHEMA`](super::schemas::STATE_SCHEMA) on SE(2),
//! [`STATE3_SCHEMA`](super::schemas::STATE3_SCHEMA) on SE(3)); and one
//! `/formation/events` (`foxglove.Log`).

use super::{McapError, schemas};
use std::collections::BTreeMap;
use std::io::{Seek, Write};

/// The topic of the run's faults, restarts, stalls and rejections.
pub const EVENTS_TOPIC: &str = "/formation/events";

/// `/formation/<id>/transform`.
pub fn transform_topic(id: &str) -> String {
    format!("/formation/{id}/transform")
}

/// `/formation/<id>/pose`.
pub fn pose_topic(id: &str) -> String {
    format!("/formation/{id}/pose")
}

/// `/formation/<id>/measured_pose`.
pub fn measured_pose_topic(id: &str) -> String {
    format!("/formation/{id}/measured_pose")
}

/// `/formation/<id>/state`.
pub fn state_topic(id: &str) -> String {
    format!("/formation/{id}/state")
}

/// The channel ids of a record, per agent in agent order.
#[derive(Debug, Clone)]
pub struct Channels {
    pub transform: Vec<u16>,
    pub pose: Vec<u16>,
    pub state: Vec<u16>,
    /// Per vehicle (agent `k + 1`), in a run with bodies.
    pub measured_pose: Vec<u16>,
    pub events: u16,
}

impl Channels {
    /// Adds the schemas and every channel of a run of agents `ids` to `w`, the
    /// states with the schema `state`; with `measured`, each vehicle's measured pose.
    pub fn add<W: Write + Seek>(
        w: &mut ::mcap::Writer<W>,
        ids: &[String],
        state: schemas::SchemaDef,
        measured: bool,
    ) -> Result<Channels, McapError> {
        let mut schema = |s: schemas::SchemaDef| w.add_schema(&s.name, &s.encoding, &s.data);
        let transform_schema = schema(schemas::frame_transform()?)?;
        let pose_schema = schema(schemas::pose_in_frame()?)?;
        let log_schema = schema(schemas::log()?)?;
        let state_schema = schema(state)?;
        let none = BTreeMap::new();
        let mut channels = Channels {
            transform: Vec::with_capacity(ids.len()),
            pose: Vec::with_capacity(ids.len()),
            state: Vec::with_capacity(ids.len()),
            measured_pose: Vec::new(),
            events: 0,
        };
        for id in ids {
            channels.transform.push(w.add_channel(
                transform_schema,
                &transform_topic(id),
                "protobuf",
                &none,
            )?);
            channels
                .pose
                .push(w.add_channel(pose_schema, &pose_topic(id), "protobuf", &none)?);
            channels
                .state
                .push(w.add_channel(state_schema, &state_topic(id), "json", &none)?);
        }
        if measured {
            for id in ids.iter().skip(1) {
                channels.measured_pose.push(w.add_channel(
                    pose_schema,
                    &measured_pose_topic(id),
                    "protobuf",
                    &none,
                )?);
            }
        }
        channels.events = w.add_channel(log_schema, EVENTS_TOPIC, "protobuf", &none)?;
        Ok(channels)
    }
}
