//! Tests of the generic line chart ([`Chart`]).

use super::chart::{Chart, Corner, Series};
use super::xml_check::{check, polylines};

fn chart(log: bool, series: Vec<Series>) -> Chart {
    Chart {
        title: "A <title> & more".into(),
        x_label: "vehicles".into(),
        y_label: "steps per second".into(),
        log_x: log,
        log_y: log,
        series,
        legend: Corner::TopLeft,
    }
}

fn two_series() -> Vec<Series> {
    vec![
        Series::measured(
            "launch",
            vec![(1.0, 7e5), (16.0, 1.5e6), (1024.0, 1e6)],
            false,
        ),
        Series::measured("simulate", vec![(1.0, 1e7), (1024.0, 1.1e7)], true),
        Series::level("target", 2e6, 1.0, 1024.0),
    ]
}

/// The pixel rectangle every data point must fall in (the panel's frame).
fn inside_the_panel(p: (f64, f64)) -> bool {
    (90.0..=730.0).contains(&p.0) && (48.0..=408.0).contains(&p.1)
}

#[test]
fn a_chart_is_well_formed_and_names_everything() {
    for log in [false, true] {
        let doc = chart(log, two_series()).svg();
        let elements = check(&doc).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(elements.first().map(String::as_str), Some("svg"));
        assert!(doc.contains("A &lt;title&gt; &amp; more"));
        for label in [
            "launch",
            "simulate",
            "target",
            "vehicles",
            "steps per second",
        ] {
            assert!(doc.contains(&format!(">{label}</text>")), "{label}");
        }
        for bad in ["NaN", "inf", "=\"-0\""] {
            assert!(!doc.contains(bad), "contains {bad}");
        }
    }
}

#[test]
fn every_series_is_a_line_and_measured_points_have_dots() {
    let doc = chart(true, two_series()).svg();
    let lines = polylines(&doc, "series");
    assert_eq!(lines.iter().map(Vec::len).collect::<Vec<_>>(), [3, 2, 2]);
    assert_eq!(
        doc.matches("class=\"point\"").count(),
        3 + 2,
        "no dots on a level"
    );
    // Dashed: the second series and the level, in the plot and in the legend.
    assert_eq!(doc.matches("stroke-dasharray=\"6 4\"").count(), 2 * 2);
    for line in &lines {
        assert!(line.iter().copied().all(inside_the_panel), "{line:?}");
    }
}

#[test]
fn log_axes_span_whole_decades_with_y_pointing_up() {
    let doc = chart(true, two_series()).svg();
    let lines = polylines(&doc, "series");
    let launch = &lines[0];
    // x = 1 and y = 10^5 .. 10^8: the first point sits on the left edge, and the
    // line rises from 7e5 to 1.5e6 then falls to 1e6.
    assert!((launch[0].0 - 90.0).abs() < 0.1, "{launch:?}");
    assert!(launch[1].0 > launch[0].0 && launch[2].0 > launch[1].0);
    assert!(launch[1].1 < launch[0].1 && launch[2].1 > launch[1].1);
    // x covers 10^0 .. 10^4 (1024 needs the fourth decade): 1024 at 3.01 / 4.
    let x_1024 = 90.0 + 640.0 * 1024f64.log10() / 4.0;
    assert!((launch[2].0 - x_1024).abs() < 0.1, "{launch:?}");
    // Decade tick labels with superscripts, none outside 10^5 .. 10^8 on y.
    assert!(doc.contains(">10<tspan dy=\"-4.4\" font-size=\"7.9\">8</tspan>"));
    assert!(!doc.contains(">9</tspan>"));
}

#[test]
fn points_a_log_axis_cannot_show_are_left_out() {
    let series = vec![Series::measured(
        "some",
        vec![
            (0.0, 5.0),
            (1.0, -1.0),
            (f64::NAN, 3.0),
            (10.0, 100.0),
            (100.0, 10.0),
        ],
        false,
    )];
    let log = chart(true, series.clone()).svg();
    assert_eq!(polylines(&log, "series")[0].len(), 2);
    // On linear axes only the NaN goes.
    let linear = chart(false, series).svg();
    let line = &polylines(&linear, "series")[0];
    assert_eq!(line.len(), 4);
    assert!(line.iter().copied().all(inside_the_panel), "{line:?}");
}

#[test]
fn the_legend_sits_in_the_chosen_corner() {
    let legend_box = |corner| {
        let mut c = chart(true, two_series());
        c.legend = corner;
        let doc = c.svg();
        let at = doc
            .find("fill=\"#fff\" opacity=\"0.92\"")
            .expect("legend box");
        let element = &doc[doc[..at].rfind("<rect").expect("rect")..at];
        let num = |key: &str| -> f64 {
            let start = element.find(&format!(" {key}=\"")).expect(key) + key.len() + 3;
            element[start..start + element[start..].find('"').expect("quote")]
                .parse()
                .expect("number")
        };
        (num("x"), num("y"), num("width"), num("height"))
    };
    let (x, y, _, _) = legend_box(Corner::TopLeft);
    assert_eq!((x, y), (98.0, 56.0));
    let (x, y, w, h) = legend_box(Corner::BottomRight);
    assert!((x + w - 722.0).abs() < 0.01 && (y + h - 400.0).abs() < 0.01);
}

#[test]
fn an_empty_chart_still_renders() {
    let doc = chart(true, Vec::new()).svg();
    assert!(check(&doc).is_ok());
    assert!(polylines(&doc, "series").is_empty());
}
