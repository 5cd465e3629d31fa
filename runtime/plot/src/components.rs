//! What states.svg draws of a group: the components of an input and of a
//! configuration, their titles and labels, and which of them are angles (unwrapped
//! over time).
//!
//! SE(2): `(vx, vy, omega)` and `(x, y, theta)`, three panels per row. SE(3):
//! `(vx, vy, vz, wx, wy, wz)` (the body twist) and `(x, y, z, roll, pitch, yaw)` with
//! `R = Rz(yaw) Ry(pitch) Rx(roll)`, the scenario files' convention (see
//! [`Se3::rpy`]), six narrower panels per row: one quantity per panel reads better
//! than six lines of every vehicle in one.

use formation_lie::LieGroup;

/// The components of an input or a configuration, the first as many as its row has
/// panels (the rest 0).
pub type Components = [f64; 6];

/// A group states.svg can be drawn for.
pub trait StateComponents: LieGroup {
    /// The titles of the three rows: input, configuration, relative configuration.
    const ROWS: [&'static str; 3];
    /// The y-axis label of every panel, one row at a time (one per component).
    const LABELS: [&'static [&'static str]; 3];
    /// Width of one panel (px).
    const PANEL_W: f64;
    /// Room left of each panel for tick labels and the axis label (px).
    const LEFT: f64;

    /// Whether every component of the twist is finite.
    fn twist_is_finite(twist: &Self::Tangent) -> bool;
    /// The twist's components, in the order of the first row.
    fn inputs(twist: &Self::Tangent) -> Components;
    /// The configuration's components, in the order of the second row.
    fn coordinates(&self) -> Components;
    /// Whether configuration component `c` is an angle.
    fn is_angle(c: usize) -> bool;
}
