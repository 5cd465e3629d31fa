//! What states.svg draws of a group: the components of an input and of a
//! configuration, their titles and labels, and which of them are angles (unwrapped
//! over time).
//!
//! SE(2): `(vx, vy, omega)` and `(x, y, theta)`, three panels per row. SE(3):
//! `(vx, vy, vz, wx, wy, wz)` (the body twist) and `(x, y, z, roll, pitch, yaw)` with
//! `R = Rz(yaw) Ry(pitch) Rx(roll)`, the scenario files' convention (see
//! [`Se3::rpy`]), six narrower panels per row: one quantity per panel reads better
//! than six lines of every vehicle in one.

use formation_lie::{LieGroup, Se2, Se3, Twist, Twist3};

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

impl StateComponents for Se2 {
    const ROWS: [&'static str; 3] = [
        "Control input \u{3be} = (v_{x}, v_{y}, \u{3c9})",
        "Configuration g = (x, y, \u{3b8})",
        "Relative configuration to the reference e = g_{ref}^{-1} g",
    ];
    const LABELS: [&'static [&'static str]; 3] = [
        &["v_{x}", "v_{y}", "\u{3c9}"],
        &["x", "y", "\u{3b8}"],
        &["e_{x}", "e_{y}", "e_{\u{3b8}}"],
    ];
    const PANEL_W: f64 = 290.0;
    const LEFT: f64 = 80.0;

    fn twist_is_finite(twist: &Twist) -> bool {
        twist.is_finite()
    }
    fn inputs(twist: &Twist) -> Components {
        let [vx, vy, omega] = twist.to_array();
        [vx, vy, omega, 0.0, 0.0, 0.0]
    }
    fn coordinates(&self) -> Components {
        [self.x, self.y, self.theta(), 0.0, 0.0, 0.0]
    }
    fn is_angle(c: usize) -> bool {
        c == 2
    }
}

impl StateComponents for Se3 {
    const ROWS: [&'static str; 3] = [
        "Control input \u{3be} = (v_{x}, v_{y}, v_{z}, \u{3c9}_{x}, \u{3c9}_{y}, \u{3c9}_{z}), body frame",
        "Configuration g = (x, y, z, roll \u{3c6}, pitch \u{3b8}, yaw \u{3c8}), R = R_{z}(\u{3c8}) R_{y}(\u{3b8}) R_{x}(\u{3c6})",
        "Relative configuration to the reference e = g_{ref}^{-1} g (angles as above)",
    ];
    const LABELS: [&'static [&'static str]; 3] = [
        &[
            "v_{x}",
            "v_{y}",
            "v_{z}",
            "\u{3c9}_{x}",
            "\u{3c9}_{y}",
            "\u{3c9}_{z}",
        ],
        &[
            "x",
            "y",
            "z",
            "roll \u{3c6}",
            "pitch \u{3b8}",
            "yaw \u{3c8}",
        ],
        &[
            "e_{x}",
            "e_{y}",
            "e_{z}",
            "e_{\u{3c6}}",
            "e_{\u{3b8}}",
            "e_{\u{3c8}}",
        ],
    ];
    const PANEL_W: f64 = 200.0;
    const LEFT: f64 = 70.0;

    fn twist_is_finite(twist: &Twist3) -> bool {
        twist.is_finite()
    }
    fn inputs(twist: &Twist3) -> Components {
        twist.to_array()
    }
    fn coordinates(&self) -> Components {
        let ([x, y, z], [roll, pitch, yaw]) = (self.p, self.rpy());
        [x, y, z, roll, pitch, yaw]
    }
    fn is_angle(c: usize) -> bool {
        c >= 3
    }
}
