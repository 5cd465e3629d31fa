//! A run as an MCAP file (`run.mcap`) that robotics viewers (Foxglove, Lichtblick,
//! Rerun) open without configuration.
//!
//! Everything in it is a function of the run's files (`trajectory.csv`,
//! `report.json`, the scenario file), so the record written at the end of a run and
//! the one `formation export` makes from its folder are the same bytes.
//!
//! What is stored, per agent (`reference` and every vehicle) and step `i`, from the
//! row of `trajectory.csv` (`x, y, theta, vx, vy, omega`, read with the bits they
//! were written with):
//!
//! | topic | schema | content |
//! |---|---|---|
//! | `/formation/<id>/transform` | `foxglove.FrameTransform` (protobuf) | `world` -> `<id>`: translation `(x, y, 0)`, rotation `(0, 0, sin(theta/2), cos(theta/2))` |
//! | `/formation/<id>/pose` | `foxglove.PoseInFrame` (protobuf) | frame `world`, the same position and orientation |
//! | `/formation/<id>/state` | `formation.AgentState` (JSON schema, JSON) | `step, t, vx, vy, omega` exactly; vehicles add `error` and `cost`; realtime runs add `input`, `input_step`, `input_age_ns` (`inputs.csv`) |
//! | `/formation/events` | `foxglove.Log` (protobuf) | faults, restarts, an abort, stalls and rejections ([`events`]) |
//!
//! - The quaternion is computed from `theta` as written, `(theta / 2.0).sin_cos()`;
//!   a `-0.0` in a protobuf field is stored as `0.0` (proto3 leaves zero fields out,
//!   so it would read back as `0.0` anyway). The JSON keeps every bit, `-0.0`
//!   included.
//! - `error` is `|log(e*^-1 g_j^-1 g_k)|` and `cost` the cost of the steps before
//!   `min(i, tf)`, `1/2 dt sum |xi_e|^2`, both with the poses `Se2::new(x, y, theta)`
//!   of the rows: the report's numbers to rounding (the report uses the rotation
//!   the run held, not the one recomputed from the printed heading).
//! - Times: message publish time, log time and the messages' timestamps are the
//!   step's scenario time `t0 + i dt` in nanoseconds ([`time`]); the monitor's
//!   receive time of a realtime run is not among the run's outputs, so realtime
//!   records use scenario time too. A realtime run's `inputs.csv` gives each state
//!   message what it was computed from (a parent's step and that sample's age).
//! - The scenario file is the attachment `scenario.toml` (`application/toml`); the
//!   report is the metadata `report` (key `report.json`: the file's text; and its
//!   `scenario, mode, law, discretization, passed, tolerance`).
//! - Chunks are uncompressed (the `mcap` crate without its zstd and lz4 features).

mod channels;
mod events;
mod messages;
mod schemas;
mod state;
mod time;
mod writer;

pub use channels::{EVENTS_TOPIC, pose_topic, state_topic, transform_topic};
pub use events::{Event, Level, events};
pub use messages::WORLD;
pub use schemas::{STATE_JSON_SCHEMA, STATE_SCHEMA};
pub use time::check_span;
pub use writer::{RunRecord, encode, write_mcap};

use super::atomic::OutputWriteError;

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
        matches!(
            self,
            McapError::TimeOutOfRange { .. } | McapError::Mismatch(_) | McapError::Supervision(_)
        )
    }
}
