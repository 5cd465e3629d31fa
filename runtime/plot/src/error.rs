//! error.svg: each vehicle's terminal error `|log(e*^-1 g_j^-1 g_k)|` against t on a
//! log scale, with tf and the scenario's tolerance marked; for vehicles with bodies
//! also the error between the poses they measured, dashed.

use super::axes::{Axes, Rect};
use super::decimate;
use super::header;
use super::legend::{Legend, Swatch};
use super::palette;
use super::scale::{self, LOG_FLOOR, Span};
use super::signals::{self, terminal_error, tf_step};
use super::svg::{Style, Svg};
use super::ticks::short;
use formation_core::scenario::Scenario;
use formation_core::trajectory::Trajectory;
use formation_lie::LieGroup;

/// Points allowed over all lines of the figure.
const PANEL_POINTS: usize = 120_000;
const LEFT: f64 = 80.0;
const PANEL_W: f64 = 720.0;
const PANEL_H: f64 = 400.0;
const BOTTOM: f64 = 58.0;
const GAP: f64 = 26.0;
const MARGIN: f64 = 20.0;
const TOLERANCE_DASH: &str = "8 4";
const MEASURED_DASH: &str = "5 3";

/// `measured`: the poses the vehicles measured (a run with bodies), drawn dashed.
pub fn render<G: LieGroup>(
    scenario: &Scenario<G>,
    trajectory: &Trajectory<G>,
    measured: Option<&Trajectory<G>>,
) -> String {
    let n = scenario.vehicles.len();
    let len = trajectory.len();
    let tf = tf_step(scenario, trajectory);
    let keep: Vec<usize> = tf.into_iter().collect();
    let steps = decimate::steps(len, decimate::budget(n, PANEL_POINTS), &keep);
    let lines: Vec<Vec<signals::Point>> = (0..n)
        .map(|k| {
            signals::sample(trajectory, &steps, |s| {
                terminal_error(scenario, trajectory, k, s).map(|e| e.max(LOG_FLOOR))
            })
        })
        .collect();
    let measured_lines: Vec<Vec<signals::Point>> = measured
        .map(|m| {
            (0..n)
                .map(|k| {
                    signals::sample(m, &steps, |s| {
                        terminal_error(scenario, m, k, s).map(|e| e.max(LOG_FLOOR))
                    })
                })
                .collect()
        })
        .unwrap_or_default();
    let tolerance = Some(scenario.tolerance).filter(|t| t.is_finite() && *t > 0.0);
    let values = lines
        .iter()
        .chain(&measured_lines)
        .flatten()
        .map(|p| p.1)
        .chain(tolerance);
    let y_span = scale::log_span(values);
    let last_time = len
        .checked_sub(1)
        .map_or(scenario.t_end, |l| trajectory.time(l));
    let t_span = Span::new(trajectory.t0, last_time).padded(0.0);

    let rect = Rect {
        x: MARGIN + LEFT,
        y: header::HEIGHT + 10.0,
        w: PANEL_W,
        h: PANEL_H,
    };
    let axes = Axes::log_y(rect, t_span, y_span);
    let mut legend = Legend::agents(scenario, false);
    if measured.is_some() {
        legend.push(
            "measured",
            Swatch::Line {
                color: "#555".to_string(),
                dash: Some(MEASURED_DASH),
            },
        );
    }
    legend.push("t_{f}", Swatch::Marker);
    legend.push(
        "tolerance",
        Swatch::Line {
            color: "#555".to_string(),
            dash: Some(TOLERANCE_DASH),
        },
    );
    let (legend_w, legend_h) = legend.size();
    let subtitle = header::summary(
        scenario,
        if measured.is_some() {
            "terminal error of each vehicle to its parent, true and as measured (dashed)"
        } else {
            "terminal error of each vehicle to its parent"
        },
    );
    let width =
        (rect.right() + GAP + legend_w + MARGIN).max(header::width(&scenario.name, &subtitle));
    let height = (rect.bottom() + BOTTOM).max(rect.y + legend_h + MARGIN);

    let mut svg = Svg::new(width, height, &scenario.name);
    header::draw(&mut svg, MARGIN, &scenario.name, &subtitle);
    axes.grid(&mut svg);
    svg.clipped(rect.x, rect.y, rect.w, rect.h);
    let width_line = palette::line_width(n);
    let opacity = palette::line_opacity(n);
    let tf_time = tf.map(|s| trajectory.time(s));
    let drawn = lines
        .iter()
        .enumerate()
        .map(|(k, pts)| (k, pts, None))
        .chain(
            measured_lines
                .iter()
                .enumerate()
                .map(|(k, pts)| (k, pts, Some(MEASURED_DASH))),
        );
    for (k, pts, dash) in drawn {
        let keep: Vec<usize> = pts
            .iter()
            .position(|p| Some(p.0) == tf_time)
            .into_iter()
            .collect();
        let px = axes.trace(pts, &keep);
        let color = palette::vehicle(k);
        let mut style = Style::stroke(&color, width_line).class("series");
        if let Some(d) = dash {
            style = style.dash(d);
        }
        svg.polyline(
            &px,
            if opacity < 1.0 {
                style.opacity(opacity)
            } else {
                style
            },
        );
    }
    if let Some(t) = tf_time {
        axes.vline(
            &mut svg,
            t,
            Style::stroke("#777", 1.0).dash("4 3"),
            Some("t_{f}"),
        );
    }
    if let Some(tol) = tolerance {
        let label = format!("tolerance {}", short(tol));
        axes.hline(
            &mut svg,
            tol,
            Style::stroke("#555", 1.2).dash(TOLERANCE_DASH),
            Some(&label),
        );
    }
    svg.end();
    axes.frame(
        &mut svg,
        Some("t"),
        Some("|log(e*^{-1} g_{j}^{-1} g_{k})|"),
        true,
    );
    legend.draw(&mut svg, rect.right() + GAP, rect.y);
    svg.finish()
}
