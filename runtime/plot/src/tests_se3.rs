//! Tests of the SE(3) figures on hand-built runs in space (see `fixture_se3`): both
//! views of plane.svg show what the trajectory holds, states.svg has six components
//! per row with unwrapped angles, and the figures come in the record's order.

use super::decimate;
use super::fixture::trajectory;
use super::fixture_se3::scenario;
use super::tests::assert_clean;
use super::xml_check::polylines;
use super::{error, figures, plane, states};
use formation_core::scenario::Scenario;
use formation_core::trajectory::Trajectory;
use formation_lie::Se3;

fn all(s: &Scenario<Se3>, t: &Trajectory<Se3>) -> [(&'static str, String); 3] {
    [
        ("plane", plane(s, t)),
        ("states", states(s, t)),
        ("error", error(s, t)),
    ]
}

/// The `<g class="CLASS">` group of `doc`, up to its own closing tag.
fn group<'a>(doc: &'a str, class: &str) -> &'a str {
    let open = format!("<g class=\"{class}\">");
    let start = doc
        .find(&open)
        .unwrap_or_else(|| panic!("no {class} group"));
    let mut depth = 0usize;
    let mut at = start;
    loop {
        let next_open = doc[at + 1..].find("<g").map(|i| i + at + 1);
        let next_close = doc[at + 1..].find("</g>").map(|i| i + at + 1);
        match (next_open, next_close) {
            (Some(o), Some(c)) if o < c => {
                depth += 1;
                at = o;
            }
            (_, Some(c)) if depth > 0 => {
                depth -= 1;
                at = c;
            }
            (_, Some(c)) => return &doc[start..c + 4],
            _ => panic!("{class} group not closed"),
        }
    }
}

/// The tick labels of size 11 anchored `anchor` in `doc`: (value, pixel position along
/// the axis: x for the x axis (middle anchored), the tick's y for the y axis (end
/// anchored)).
fn ticks(doc: &str, anchor: &str) -> Vec<(f64, f64)> {
    let marker = format!("font-size=\"11\" text-anchor=\"{anchor}\" fill=\"#333\">");
    doc.split("<text")
        .filter(|t| t.contains(&marker))
        .filter_map(|t| {
            let attr = |key: &str| -> Option<f64> {
                let i = t.find(key)? + key.len();
                t[i..].split('"').next()?.parse().ok()
            };
            let label = t.split('>').nth(1)?.split('<').next()?;
            let value: f64 = label.parse().ok()?;
            let px = if anchor == "middle" {
                attr(" x=\"")?
            } else {
                attr(" y=\"")? - 0.35 * 11.0
            };
            Some((value, px))
        })
        .collect()
}

/// The data range that `ticks` say the pixel range `lo_px ..= hi_px` covers.
fn data_range(ticks: &[(f64, f64)], lo_px: f64, hi_px: f64) -> (f64, f64) {
    assert!(ticks.len() >= 2, "ticks: {ticks:?}");
    let ((v0, p0), (v1, p1)) = (ticks[0], ticks[ticks.len() - 1]);
    let per_px = (v1 - v0) / (p1 - p0);
    let (a, b) = (v0 + (lo_px - p0) * per_px, v0 + (hi_px - p0) * per_px);
    (a.min(b), a.max(b))
}

/// The smallest and largest of `f` over every recorded pose.
fn span(t: &Trajectory<Se3>, f: impl Fn(&Se3) -> f64) -> (f64, f64) {
    t.agents()
        .flatten()
        .map(|st| f(&st.pose))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        })
}

/// Checks that the paths of `view` cover exactly the data ranges `x` and `y`, as its
/// tick labels read them, and that one unit is as long on both axes.
fn assert_view_shows(name: &str, view: &str, x: (f64, f64), y: (f64, f64)) {
    let lines = polylines(view, "traj");
    let points = lines.iter().flatten();
    let (mut x_px, mut y_px) = ((f64::INFINITY, 0.0f64), (f64::INFINITY, 0.0f64));
    for &(px, py) in points {
        x_px = (x_px.0.min(px), x_px.1.max(px));
        y_px = (y_px.0.min(py), y_px.1.max(py));
    }
    let (xt, yt) = (ticks(view, "middle"), ticks(view, "end"));
    let drawn_x = data_range(&xt, x_px.0, x_px.1);
    let drawn_y = data_range(&yt, y_px.0, y_px.1);
    let unit_x = (xt[1].1 - xt[0].1) / (xt[1].0 - xt[0].0);
    let unit_y = (yt[0].1 - yt[1].1) / (yt[1].0 - yt[0].0);
    assert!(
        (unit_x - unit_y).abs() < 0.05,
        "{name}: equal axes {unit_x} {unit_y}"
    );
    // Points are written to 0.1 px and simplified within 0.2 px.
    let slack = 0.5 / unit_x;
    for (drawn, data, axis) in [(drawn_x, x, "x"), (drawn_y, y, "y")] {
        assert!(
            (drawn.0 - data.0).abs() < slack && (drawn.1 - data.1).abs() < slack,
            "{name} {axis}: drawn {drawn:?}, data {data:?}"
        );
    }
}

#[test]
fn every_se3_figure_is_well_formed() {
    for n in [1, 2, 5] {
        let s = scenario(n, 200, 400, -0.15);
        let t = trajectory(&s);
        for (name, doc) in all(&s, &t) {
            assert_clean(name, &doc);
            assert!(doc.contains(&s.name), "{name} has the scenario name");
        }
    }
}

#[test]
fn se3_output_is_deterministic() {
    let s = scenario(3, 80, 160, 0.4);
    let a = all(&s, &trajectory(&s));
    let b = all(&s.clone(), &trajectory(&s));
    for ((name, x), (_, y)) in a.iter().zip(b.iter()) {
        assert!(x == y, "{name} differs between two renderings");
    }
}

#[test]
fn plane_has_a_top_and_a_side_view_of_the_same_run() {
    let s = scenario(4, 150, 300, -0.15);
    let t = trajectory(&s);
    let doc = plane(&s, &t);
    let agents = s.vehicles.len() + 1;
    let (top, side) = (group(&doc, "view-top"), group(&doc, "view-side"));
    assert!(top.contains(">Top view (x-y)</text>") && side.contains(">Side view (x-z)</text>"));
    assert!(top.contains(">x</text>") && top.contains(">y</text>") && !top.contains(">z</text>"));
    assert!(
        side.contains(">x</text>") && side.contains(">z</text>") && !side.contains(">y</text>")
    );
    let (x, y, z) = (
        span(&t, |g| g.p[0]),
        span(&t, |g| g.p[1]),
        span(&t, |g| g.p[2]),
    );
    assert!(
        (z.1 - z.0) < 0.5 * (y.1 - y.0),
        "the fixture tells y from z: {y:?} {z:?}"
    );
    assert_view_shows("top", top, x, y);
    assert_view_shows("side", side, x, z);
    let markers = decimate::marker_steps(t.len(), 10).len();
    for (name, view) in [("top", top), ("side", side)] {
        assert_eq!(
            polylines(view, "traj").len(),
            agents,
            "{name}: every agent's path"
        );
        // Heading markers at the marker steps, and the formation at t0 and tf.
        assert_eq!(
            view.matches("<polygon").count(),
            agents * markers + 2 * agents,
            "{name}"
        );
        let edges: Vec<&str> = view.split("class=\"edge\"").skip(1).collect();
        assert_eq!(edges.len(), 2, "{name}: the tree at t0 and tf");
        for edge_group in edges {
            let edge_group = &edge_group[..edge_group.find("</g>").unwrap_or(edge_group.len())];
            assert_eq!(edge_group.matches("<line").count(), s.vehicles.len());
        }
    }
    // One legend for both views, with its two formation swatches.
    assert_eq!(
        doc.matches("<polygon").count(),
        2 * (agents * markers + 2 * agents) + 2
    );
    assert_eq!(doc.matches(">reference</text>").count(), 1);
}

#[test]
fn side_view_markers_follow_the_pitch() {
    // A lone reference pitched 60 degrees nose up (negative pitch): its marker is half
    // as long from above as from the side.
    let mut s = scenario(0, 20, 40, 0.0);
    s.reference.pose = Se3::new([0.0; 3], 0.0, -std::f64::consts::FRAC_PI_3, 0.0);
    let t = trajectory(&s);
    let doc = plane(&s, &t);
    let length = |view: &str| -> f64 {
        let poly = view.split("<polygon").nth(1).unwrap_or("");
        let start = poly.find("points=\"").map_or(0, |i| i + 8);
        let pts: Vec<(f64, f64)> = poly[start..]
            .split('"')
            .next()
            .unwrap_or("")
            .split(' ')
            .filter_map(|p| {
                let (x, y) = p.split_once(',')?;
                Some((x.parse().ok()?, y.parse().ok()?))
            })
            .collect();
        assert_eq!(pts.len(), 3, "{poly}");
        let base = ((pts[1].0 + pts[2].0) / 2.0, (pts[1].1 + pts[2].1) / 2.0);
        (pts[0].0 - base.0).hypot(pts[0].1 - base.1)
    };
    let (top, side) = (
        length(group(&doc, "view-top")),
        length(group(&doc, "view-side")),
    );
    assert!((side - 10.0).abs() < 0.2, "side: {side}");
    assert!((top - 5.0).abs() < 0.2, "top: {top}");
}

#[test]
fn states_has_six_components_per_row_and_unwraps_angles() {
    let n = 3;
    let s = scenario(n, 100, 500, 2.0);
    let t = trajectory(&s);
    let doc = states(&s, &t);
    let lines = polylines(&doc, "series");
    // Rows 1 and 2 with the reference, row 3 (relative to the reference) without.
    assert_eq!(lines.len(), 6 * (n + 1) + 6 * (n + 1) + 6 * n);
    for label in [
        "v<tspan dy=\"3.25\" font-size=\"9.4\">z</tspan>",
        "\u{3c9}<tspan",
        ">z</text>",
        ">roll \u{3c6}</text>",
        ">pitch \u{3b8}</text>",
        ">yaw \u{3c8}</text>",
        "e<tspan",
        ">t</text>",
    ] {
        assert!(doc.contains(label), "states lacks {label}");
    }
    assert!(
        doc.contains("R = R<tspan"),
        "the angle convention is stated"
    );
    // One desired value per vehicle in each panel of the last row, and the legend's.
    assert_eq!(doc.matches("<circle").count(), 6 * n + 1);
    // The reference's yaw (the last line of the configuration row) turns at 2 rad/s
    // for 25 s, through +-pi eight times: unwrapped, its line only climbs.
    let yaw = &lines[6 * (n + 1) + 5 * (n + 1) + n];
    assert!(yaw.windows(2).all(|w| w[1].1 <= w[0].1 + 1e-9), "{yaw:?}");
    let climb = yaw[0].1 - yaw[yaw.len() - 1].1;
    assert!(climb > 100.0, "the line spans the panel: {climb} px");
    // Its roll stays at zero: a flat line.
    let roll = &lines[6 * (n + 1) + 3 * (n + 1) + n];
    assert!(
        roll.iter().all(|p| (p.1 - roll[0].1).abs() < 0.05),
        "{roll:?}"
    );
}

#[test]
fn degenerate_se3_runs_still_give_figures() {
    let s = scenario(3, 10, 20, 0.0);
    for (name, doc) in all(&s, &Trajectory::new(&s)) {
        assert_clean(name, &doc);
    }
    let empty = Trajectory::from_agents(vec![], 0.0, 0.1, vec![]).expect("no agents");
    for (name, doc) in all(&s, &empty) {
        assert_clean(name, &doc);
        assert_eq!(
            polylines(&doc, "traj").len() + polylines(&doc, "series").len(),
            0
        );
    }
}

#[test]
fn the_record_draws_plane_states_and_error_in_that_order() {
    let s = scenario(2, 20, 40, 0.0);
    let t = trajectory(&s);
    let drawn = figures(&s, &t, None);
    let names: Vec<&str> = drawn.iter().map(|f| f.0).collect();
    assert_eq!(names, ["plane.svg", "states.svg", "error.svg"]);
    assert!(drawn[0].1 == plane(&s, &t) && drawn[1].1 == states(&s, &t));
}
