//! Tests of the three figures on hand-built runs (see `fixture`).

use super::fixture::{scenario, trajectory};
use super::xml_check::{check, polylines};
use super::{error, plane, states};
use formation_core::scenario::Scenario;
use formation_core::trajectory::Trajectory;
use formation_lie::Se2;

fn all(s: &Scenario<Se2>, t: &Trajectory<Se2>) -> [(&'static str, String); 3] {
    [
        ("plane", plane(s, t)),
        ("states", states(s, t)),
        ("error", error(s, t)),
    ]
}

/// Well formed, rooted at `<svg>`, and free of numbers that would not parse.
pub(super) fn assert_clean(name: &str, doc: &str) {
    let elements = check(doc).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert_eq!(elements.first().map(String::as_str), Some("svg"), "{name}");
    for bad in ["NaN", "inf", "=\"-0\""] {
        assert!(!doc.contains(bad), "{name} contains {bad}");
    }
}

#[test]
fn every_figure_is_well_formed() {
    for n in [1, 2, 5] {
        let s = scenario(n, 200, 400);
        let t = trajectory(&s);
        for (name, doc) in all(&s, &t) {
            assert_clean(name, &doc);
            assert!(doc.contains(&s.name), "{name} has the scenario name");
        }
    }
}

#[test]
fn one_line_per_agent() {
    let s = scenario(4, 100, 200);
    let t = trajectory(&s);
    let n = s.vehicles.len();
    assert_eq!(
        polylines(&plane(&s, &t), "traj").len(),
        n + 1,
        "vehicles and the reference"
    );
    // Rows 1 and 2 with the reference, row 3 (relative to the reference) without.
    assert_eq!(
        polylines(&states(&s, &t), "series").len(),
        3 * (n + 1) + 3 * (n + 1) + 3 * n
    );
    assert_eq!(polylines(&error(&s, &t), "series").len(), n);
}

#[test]
fn plane_draws_headings_and_the_tree_at_t0_and_tf() {
    let s = scenario(3, 100, 200);
    let t = trajectory(&s);
    let doc = plane(&s, &t);
    let agents = s.vehicles.len() + 1;
    // 10 heading markers per agent, a formation marker per agent at t0 and at tf, and
    // the two legend swatches.
    assert_eq!(
        doc.matches("<polygon").count(),
        agents * 10 + 2 * agents + 2
    );
    let edges: Vec<&str> = doc.split("class=\"edge\"").skip(1).collect();
    assert_eq!(edges.len(), 2);
    for group in edges {
        let group = &group[..group.find("</g>").unwrap_or(group.len())];
        assert_eq!(
            group.matches("<line").count(),
            s.vehicles.len(),
            "one edge per vehicle"
        );
    }
    assert!(
        doc.contains(">x</text>") && doc.contains(">y</text>"),
        "axis labels"
    );
    assert!(
        doc.contains("formation at t<tspan"),
        "legend of the formation markers"
    );
}

#[test]
fn states_and_error_label_their_axes() {
    let s = scenario(2, 100, 200);
    let t = trajectory(&s);
    let doc = states(&s, &t);
    for label in [
        "v<tspan",
        "\u{3c9}</text>",
        ">x</text>",
        ">\u{3b8}</text>",
        "e<tspan",
        ">t</text>",
    ] {
        assert!(doc.contains(label), "states lacks {label}");
    }
    assert!(doc.contains("Control input") && doc.contains("Relative configuration"));
    let doc = error(&s, &t);
    assert!(
        doc.contains(">tolerance 1e-9</text>"),
        "the tolerance line is labelled"
    );
    assert!(doc.contains(">t</text>") && doc.contains("|log(e*"));
    assert!(
        doc.contains("10<tspan dy=\"-4.4\" font-size=\"7.9\">-9</tspan>"),
        "decade labels"
    );
}

#[test]
fn names_are_escaped() {
    let mut s = scenario(2, 50, 100);
    s.name = "Fig. <1> & \"two\" o'clock".to_string();
    s.vehicles[0].id = "a<b>&_{c}".to_string();
    let t = trajectory(&s);
    for (name, doc) in all(&s, &t) {
        assert_clean(name, &doc);
        assert!(
            doc.contains("Fig. &lt;1&gt; &amp; &quot;two&quot; o&#39;clock"),
            "{name}"
        );
        assert!(!doc.contains("<1>"), "{name}");
        assert!(
            doc.contains(">a&lt;b&gt;&amp;_{c}</text>"),
            "{name}: ids are literal"
        );
    }
}

#[test]
fn long_runs_are_decimated_through_first_tf_and_last() {
    let s = scenario(2, 150_001, 300_000);
    let t = trajectory(&s);
    let doc = error(&s, &t);
    assert_clean("error", &doc);
    // The tf marker is the only line dashed "4 3"; its x is where the lines must pass.
    let tf_line = doc
        .split("<line")
        .find(|l| l.contains("stroke-dasharray=\"4 3\""))
        .unwrap_or("");
    let x_of = |key: &str| -> f64 {
        let i = tf_line.find(key).map_or(0, |i| i + key.len());
        tf_line[i..]
            .split('"')
            .next()
            .and_then(|v| v.parse().ok())
            .unwrap_or(f64::NAN)
    };
    let tf_x = x_of("x1=\"");
    assert!(tf_x.is_finite(), "tf line found");
    let lines = polylines(&doc, "series");
    assert_eq!(lines.len(), 2);
    for line in &lines {
        assert!((2..=2001).contains(&line.len()), "{} points", line.len());
        assert_eq!(
            line.first().map(|p| p.0),
            Some(100.0),
            "first step at the left edge"
        );
        assert_eq!(
            line.last().map(|p| p.0),
            Some(820.0),
            "last step at the right edge"
        );
        assert!(
            line.iter().any(|p| (p.0 - tf_x).abs() < 0.06),
            "tf step drawn"
        );
        assert!(line.windows(2).all(|w| w[1].0 >= w[0].0), "time increases");
    }
    for line in polylines(&plane(&s, &t), "traj") {
        assert!((2..=2001).contains(&line.len()), "{} points", line.len());
    }
}

#[test]
fn a_thousand_vehicles_get_a_short_legend_and_thin_lines() {
    let s = scenario(1024, 40, 80);
    let t = trajectory(&s);
    for (name, doc) in all(&s, &t) {
        assert_clean(name, &doc);
        let more = if name == "error" {
            "and 1013 more"
        } else {
            "and 1014 more"
        };
        assert!(doc.contains(more), "{name}: {more}");
        assert!(
            !doc.contains(">follower 12</text>"),
            "{name}: only the first vehicles listed"
        );
        assert!(doc.contains("stroke-width=\"0.45\""), "{name}: thin lines");
        assert!(doc.len() < 12_000_000, "{name}: {} bytes", doc.len());
    }
    assert_eq!(polylines(&plane(&s, &t), "traj").len(), 1025);
}

#[test]
fn output_is_deterministic() {
    let s = scenario(3, 80, 160);
    let a = all(&s, &trajectory(&s));
    let b = all(&s.clone(), &trajectory(&s));
    for ((name, x), (_, y)) in a.iter().zip(b.iter()) {
        assert!(x == y, "{name} differs between two renderings");
    }
}

#[test]
fn non_finite_samples_are_skipped() {
    let s = scenario(2, 50, 100);
    let mut t = trajectory(&s);
    t[1][10].pose.x = f64::NAN;
    t[2][20].twist.omega = f64::INFINITY;
    t[0][30].pose = Se2 {
        cos: f64::NAN,
        sin: 0.0,
        x: 0.0,
        y: 0.0,
    };
    for (name, doc) in all(&s, &t) {
        assert_clean(name, &doc);
        // A leaked NaN would be written as 0, left of every panel (which start at x >= 96).
        let class = if name == "plane" { "traj" } else { "series" };
        let lines = polylines(&doc, class);
        assert!(!lines.is_empty());
        for line in lines {
            assert!(
                line.iter().all(|p| p.0 >= 96.0 && p.1 >= 64.0),
                "{name}: {line:?}"
            );
        }
    }
}

#[test]
fn degenerate_runs_still_give_axes() {
    // Nobody moves: every pose the identity, every twist zero.
    let s = scenario(3, 10, 20);
    let t = Trajectory::new(&s);
    for (name, doc) in all(&s, &t) {
        assert_clean(name, &doc);
        assert!(
            doc.matches("<text").count() > 10,
            "{name}: ticks are labelled"
        );
    }
    // One step, no vehicles, and no steps at all.
    let mut lone = scenario(0, 10, 20);
    lone.steps_total = 0;
    for (name, doc) in all(&lone, &Trajectory::new(&lone)) {
        assert_clean(name, &doc);
    }
    let empty = Trajectory::from_agents(vec![], 0.0, 0.1, vec![]).expect("no agents");
    for (name, doc) in all(&scenario(2, 10, 20), &empty) {
        assert_clean(name, &doc);
        assert_eq!(
            polylines(&doc, "traj").len() + polylines(&doc, "series").len(),
            0
        );
    }
}
