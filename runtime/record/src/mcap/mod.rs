//! A run as an MCAP file (`run.mcap`) that robotics viewers (Foxglove, Lichtblick,
//! Rerun) open without configuration.
//!
//! Everything in it is a function of the run's files (`trajectory.csv`,
//! `report.json`, the scenario file), so the record written at the end of a run and
//! the one `formation export` makes from its folder are the same bytes.
//!
//! The writer is written once over the group ([`RunRecord`]`<G>`);
//! what differs per group is the row of `trajectory.csv` and what it gives
//! ([`RecordGroup::Row`](crate::RecordGroup::Row): its position and quaternion,
//! its pose and twist, and its fields of the state message, [`StateRow`]).
//!
//! What is stored, per agent (`reference` and every vehicle) and step `i`, from the
//! row of `trajectory.csv` (SE(2) `x, y, theta, vx, vy, omega`; SE(3) `x, y, z, qw, qx,
//! qy, qz, vx, vy, vz, wx, wy, wz`; read with the bits they were written with):
//!
//! | topic | schema | content |
//! |---|---|---|
//! | `/formation/<id>/transform` | `foxglove.FrameTransform` (protobuf) | `world` -> `<id>`: SE(2) translation `(x, y, 0)`, rotation `(0, 0, sin(theta/2), cos(theta/2))`; SE(3) translation `(x, y, z)`, rotation `(qx, qy, qz, qw)` as written |
//! | `/formation/<id>/pose` | `foxglove.PoseInFrame` (protobuf) | frame `world`, the same position and orientation |
//! | `/formation/<id>/state` | SE(2) `formation.AgentState`, SE(3) `formation.AgentStateSE3` (JSON schema, JSON) | `step, t`, then SE(2) `vx, vy, omega`, SE(3) the whole row, exactly; vehicles add `error` and `cost`; realtime runs add `input`, `input_step`, `input_age_ns` (`inputs.csv`) |
//! | `/formation/events` | `foxglove.Log` (protobuf) | faults, restarts, an abort, stalls and rejections ([`events`]) |
//!
//! - SE(2): the quaternion is computed from `theta` as written,
//!   `(theta / 2.0).sin_cos()`; SE(3): it is the one written (`qw >= 0`). A `-0.0` in
//!   a protobuf field is stored as `0.0` (proto3 leaves zero fields out, so it would
//!   read back as `0.0` anyway). The JSON keeps every bit, `-0.0` included.
//! - `error` is `|log(e*^-1 g_j^-1 g_k)|` and `cost` the cost of the steps before
//!   `min(i, tf)`, `1/2 dt sum |xi_e|^2`, both by the report's functions with the
//!   poses of the rows (SE(2) `Se2::new(x, y, theta)`, SE(3) the position and the
//!   quaternion as written): the report's numbers to rounding (the report uses the
//!   rotation the run held, not the one recomputed from the printed heading or
//!   brought to `qw >= 0`).
//! - Times: message publish time and the messages' timestamps are the step's
//!   scenario time `t0 + i dt` in nanoseconds ([`time`]), and so is the log time,
//!   except in a realtime run, where it is when the monitor took the state
//!   (`inputs.csv`'s `received_ns`) if it took it from the stream. A realtime run's
//!   `inputs.csv` also gives each state message what it was computed from (a
//!   parent's step and that sample's age).
//! - The scenario file is the attachment `scenario.toml` (`application/toml`); the
//!   report is the metadata `report` (key `report.json`: the file's text; and its
//!   `scenario, mode, law, discretization, passed, tolerance`).
//! - Chunks are uncompressed (the `mcap` crate without its zstd and lz4 features).

mod channels;
mod events;
mod fields;
mod messages;
pub(crate) mod schemas;
mod state;
mod time;
mod writer;

pub use channels::{EVENTS_TOPIC, pose_topic, state_topic, transform_topic};
pub use events::{Event, Level, events};
pub use fields::{Se2StateFields, Se3StateFields, StateRow};
pub use messages::WORLD;
pub use schemas::{STATE_JSON_SCHEMA, STATE_SCHEMA, STATE3_JSON_SCHEMA, STATE3_SCHEMA};
pub use time::check_span;
pub use writer::{RunRecord, encode, write_mcap};

use super::atomic::OutputWriteError;
use formation_core::failure::{Failure, FailureKind};

/// The record's file name in a run's folder.
pub const FILE_NAME: &str = "run.mcap";
/// The name of the scenario's attachment.
pub const ATTACHMENT: &str = "scenario.toml";
/// The name of the report's metadata record.
pub const METADATA: &str = "report";

/// Why a record cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum McapError {
    #[error(
        "an MCAP record holds times from 0 to 2^32 s: the scenario's steps run from \
         t0 = {t0} to t_end = {t_end}"
    )]
    TimeOutOfRange { t0: f64, t_end: f64 },
    #[error("{0}")]
    Mismatch(String),
    #[error("the report's supervision record cannot be read: {0}")]
    Supervision(String),
    #[error("cannot encode a message: {0}")]
    Encode(String),
    #[error("cannot write the MCAP record: {0}")]
    Mcap(#[from] ::mcap::McapError),
    #[error(transparent)]
    Write(#[from] OutputWriteError),
}

impl McapError {
    /// Whether the run's inputs are at fault (exit code 2) rather than the machine (3).
    pub fn is_bad_input(&self) -> bool {
        self.kind() == FailureKind::BadInput
    }
}

impl Failure for McapError {
    fn kind(&self) -> FailureKind {
        match self {
            McapError::TimeOutOfRange { .. }
            | McapError::Mismatch(_)
            | McapError::Supervision(_) => FailureKind::BadInput,
            McapError::Encode(_) | McapError::Mcap(_) | McapError::Write(_) => FailureKind::Runtime,
        }
    }
}
formation_core::register_failure!(McapError);
