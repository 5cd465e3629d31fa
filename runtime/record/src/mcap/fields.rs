//! A row's own part of its state message (`/formation/<id>/state`), between the
//! message's `step, t` and the error and cost, and the schema that says so: SE(2)
//! the twist `vx, vy, omega` (the pose is in the pose and transform messages), SE(3)
//! the whole row of `trajectory.csv`, `x, y, z, qw, qx, qy, qz, vx, vy, vz, wx, wy,
//! wz`. Every number keeps its bits, `-0.0` included.

use super::schemas::SchemaDef;
use crate::rows::PoseRow;
use serde::Serialize;

/// A row as a state message holds it.
pub trait StateRow: PoseRow {
    /// The row's fields of the message.
    type Fields: Serialize;
    /// The JSON schema of the message.
    fn schema() -> SchemaDef;
    /// The row's fields.
    fn fields(&self) -> Self::Fields;
}

/// SE(2): `vx, vy, omega`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Se2StateFields {
    pub vx: f64,
    pub vy: f64,
    pub omega: f64,
}

/// SE(3): `x, y, z, qw, qx, qy, qz, vx, vy, vz, wx, wy, wz`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Se3StateFields {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub qw: f64,
    pub qx: f64,
    pub qy: f64,
    pub qz: f64,
    pub vx: f64,
    pub vy: f64,
    pub vz: f64,
    pub wx: f64,
    pub wy: f64,
    pub wz: f64,
}
