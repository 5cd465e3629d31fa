//! SE(3) in the plots: plane.svg's top and side views, states.svg's six panels per row.

use crate::components::{Components, StateComponents};
use crate::projection::{Placed, PlaneViews, Projection};
use formation_lie::{Se3, Twist3};

impl PlaneViews for Se3 {
    const CAPTION: &'static str = "trajectories seen from above and from the side, body x axes";

    fn views() -> Vec<Projection<Se3>> {
        vec![
            Projection {
                title: Some("Top view (x-y)"),
                class: "view-top",
                x_label: "x",
                y_label: "y",
                place: |g| onto(g, 0, 1),
            },
            Projection {
                title: Some("Side view (x-z)"),
                class: "view-side",
                x_label: "x",
                y_label: "z",
                place: |g| onto(g, 0, 2),
            },
        ]
    }
}

/// `g` seen on the world axes `h` (horizontal) and `v` (vertical).
fn onto(g: &Se3, h: usize, v: usize) -> Placed {
    let axis = g.rotate([1.0, 0.0, 0.0]);
    let (dx, dy) = (axis[h], axis[v]);
    let length = dx.hypot(dy);
    let heading = if length > 1e-12 {
        (dx / length, dy / length)
    } else {
        (1.0, 0.0)
    };
    Placed {
        at: (g.p[h], g.p[v]),
        heading,
        length: length.min(1.0),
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
