//! How plane.svg sees a pose: a view of the group onto two axes, giving where the pose
//! is and which way its body x axis points in that view.
//!
//! SE(2) has one view, the plane itself. SE(3) has two, drawn side by side: the top
//! view (x-y, looking down the z axis) and the side view (x-z, looking along +y). Each
//! shows the body x axis `R e_x` projected into its plane: its direction, and the
//! length it keeps there (1 when the axis lies in the view's plane, 0 when it points
//! straight out of it), so a vehicle climbing steeply has a short marker in the top
//! view and a long one in the side view. Each group's views are in `crate::groups`.

use formation_lie::LieGroup;
#[cfg(test)]
use formation_lie::{Se2, Se3};

/// A pose as one view shows it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placed {
    /// The position on the view's (horizontal, vertical) axes.
    pub at: (f64, f64),
    /// The unit direction of the body x axis in the view (data axes, vertical up).
    pub heading: (f64, f64),
    /// How much of the unit body x axis the view shows, in `[0, 1]`.
    pub length: f64,
}

/// One view of plane.svg.
#[derive(Debug, Clone, Copy)]
pub struct Projection<G> {
    /// Drawn above the view, when a figure has several; the view is then drawn in a
    /// group of class `class`.
    pub title: Option<&'static str>,
    pub class: &'static str,
    pub x_label: &'static str,
    pub y_label: &'static str,
    pub(crate) place: fn(&G) -> Placed,
}

impl<G> Projection<G> {
    /// `g` as this view shows it.
    pub fn place(&self, g: &G) -> Placed {
        (self.place)(g)
    }
}

/// A group plane.svg can be drawn for.
pub trait PlaneViews: LieGroup {
    /// The figure's caption (the start of its subtitle).
    const CAPTION: &'static str;
    /// The views, from left to right.
    fn views() -> Vec<Projection<Self>>;
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn the_views_show_the_position_and_the_foreshortened_body_x_axis() {
        let views = Se3::views();
        let (top, side) = (&views[0], &views[1]);
        // Yawed a quarter turn left: the body x axis is the world y axis.
        let g = Se3::new([1.0, 2.0, 3.0], 0.0, 0.0, FRAC_PI_2);
        let t = top.place(&g);
        assert_eq!(t.at, (1.0, 2.0));
        assert!((t.heading.0).abs() < 1e-12 && (t.heading.1 - 1.0).abs() < 1e-12);
        assert!((t.length - 1.0).abs() < 1e-12);
        let s = side.place(&g);
        assert_eq!(s.at, (1.0, 3.0));
        assert!(s.length < 1e-12, "seen end-on from the side: {s:?}");
        // Pitched 30 degrees nose down (positive pitch about y): x axis (cos, 0, -sin).
        let g = Se3::new([0.0; 3], 0.0, FRAC_PI_2 / 3.0, 0.0);
        let t = top.place(&g);
        assert!((t.length - 0.75f64.sqrt()).abs() < 1e-12);
        let s = side.place(&g);
        assert!((s.length - 1.0).abs() < 1e-12);
        assert!((s.heading.1 + 0.5).abs() < 1e-12, "{s:?}");
        // SE(2): its own plane, full length.
        let p = Se2::views()[0].place(&Se2::new(4.0, 5.0, 0.3));
        assert_eq!(p.at, (4.0, 5.0));
        assert_eq!(p.length, 1.0);
    }
}
