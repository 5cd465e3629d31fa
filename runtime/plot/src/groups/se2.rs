//! SE(2) in the plots: plane.svg's one view, states.svg's three panels per row.

use crate::components::{Components, StateComponents};
use crate::projection::{Placed, PlaneViews, Projection};
use formation_lie::{Se2, Twist};

impl PlaneViews for Se2 {
    const CAPTION: &'static str = "x-y trajectories and headings";

    fn views() -> Vec<Projection<Se2>> {
        vec![Projection {
            title: None,
            class: "plane",
            x_label: "x",
            y_label: "y",
            place: |g| Placed {
                at: (g.x, g.y),
                heading: (g.cos, g.sin),
                length: 1.0,
            },
        }]
    }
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
