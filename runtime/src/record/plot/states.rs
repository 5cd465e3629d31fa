//! states.svg (the paper's Figs. 2, 4, 7): a 3x3 grid of time series. Rows: control
//! input, configuration, configuration relative to the reference; columns: x, y, theta.

use super::axes::{Axes, Rect};
use super::decimate;
use super::header;
use super::legend::{Legend, Swatch};
use super::palette;
use super::scale::{self, Span};
use super::signals::{
    self, Point, desired_relative_to_reference, pose, relative_to_reference, tf_step, twist,
};
use super::svg::{Style, Svg, TextStyle};
use crate::record::Trajectory;
use crate::scenario::Scenario;

/// Points allowed over all lines of one panel.
const PANEL_POINTS: usize = 60_000;
const PANEL_W: f64 = 290.0;
const PANEL_H: f64 = 150.0;
/// Room left of each panel for tick labels and the axis label.
const LEFT: f64 = 80.0;
const COL_GAP: f64 = 14.0;
const ROW_HEAD: f64 = 30.0;
const ROW_PITCH: f64 = ROW_HEAD + PANEL_H + 28.0;
const MARGIN: f64 = 20.0;

const ROWS: [&str; 3] = [
    "Control input \u{3be} = (v_{x}, v_{y}, \u{3c9})",
    "Configuration g = (x, y, \u{3b8})",
    "Relative configuration to the reference e = g_{ref}^{-1} g",
];
const LABELS: [[&str; 3]; 3] = [
    ["v_{x}", "v_{y}", "\u{3c9}"],
    ["x", "y", "\u{3b8}"],
    ["e_{x}", "e_{y}", "e_{\u{3b8}}"],
];

/// One panel's lines: (agent, points), plus target dots.
struct Panel {
    lines: Vec<(usize, Vec<Point>)>,
    targets: Vec<(usize, Point)>,
}

pub fn render(scenario: &Scenario, trajectory: &Trajectory) -> String {
    let n = scenario.vehicles.len();
    let agents = n + 1;
    let len = trajectory.len();
    let tf = tf_step(scenario, trajectory);
    let keep: Vec<usize> = tf.into_iter().collect();
    let steps = decimate::steps(len, decimate::budget(agents, PANEL_POINTS), &keep);
    let panels: Vec<Vec<Panel>> = (0..3)
        .map(|r| {
            (0..3)
                .map(|c| panel(scenario, trajectory, &steps, tf, r, c))
                .collect()
        })
        .collect();

    let last_time = len
        .checked_sub(1)
        .map_or(scenario.t_end, |l| trajectory.time(l));
    let t_span = Span::new(trajectory.t0, last_time).padded(0.0);

    let mut legend = Legend::agents(scenario, true);
    legend.push("desired e at t_{f}", Swatch::Dot);
    legend.push("t_{f}", Swatch::Marker);
    let (legend_w, legend_h) = legend.size();
    let grid_right = MARGIN + 3.0 * (LEFT + PANEL_W + COL_GAP);
    let subtitle = header::summary(scenario, "inputs and configurations against t");
    let width =
        (grid_right + 12.0 + legend_w + MARGIN).max(header::width(&scenario.name, &subtitle));
    let grid_bottom = header::HEIGHT + 3.0 * ROW_PITCH + 18.0;
    let height = grid_bottom.max(header::HEIGHT + ROW_HEAD + legend_h + MARGIN);

    let mut svg = Svg::new(width, height, &scenario.name);
    header::draw(&mut svg, MARGIN, &scenario.name, &subtitle);
    let tf_time = tf.map(|s| trajectory.time(s));
    let width_line = palette::line_width(agents);
    let opacity = palette::line_opacity(agents);
    for (r, row) in panels.iter().enumerate() {
        let top = header::HEIGHT + r as f64 * ROW_PITCH;
        svg.text(
            MARGIN,
            top + 18.0,
            ROWS[r],
            TextStyle::new(14.0).bold().color("#333"),
        );
        for (c, p) in row.iter().enumerate() {
            let rect = Rect {
                x: MARGIN + LEFT + c as f64 * (LEFT + PANEL_W + COL_GAP),
                y: top + ROW_HEAD,
                w: PANEL_W,
                h: PANEL_H,
            };
            let mut values = None;
            for (_, pts) in &p.lines {
                pts.iter()
                    .for_each(|&(_, v)| scale::include(&mut values, v));
            }
            p.targets
                .iter()
                .for_each(|&(_, (_, v))| scale::include(&mut values, v));
            let y_span = values.unwrap_or(Span::new(-1.0, 1.0)).padded(0.06);
            let axes = Axes::linear(rect, t_span, y_span);
            axes.grid(&mut svg);
            svg.clipped(rect.x, rect.y, rect.w, rect.h);
            if let Some(t) = tf_time {
                axes.vline(
                    &mut svg,
                    t,
                    Style::stroke("#777", 1.0).dash("4 3"),
                    Some("t_{f}"),
                );
            }
            for (agent, pts) in &p.lines {
                let keep: Vec<usize> = pts
                    .iter()
                    .position(|p| Some(p.0) == tf_time)
                    .into_iter()
                    .collect();
                let px = axes.trace(pts, &keep);
                let color = palette::agent(*agent);
                let style = if *agent == 0 {
                    Style::stroke(&color, 1.4).dash(palette::REFERENCE_DASH)
                } else if opacity < 1.0 {
                    Style::stroke(&color, width_line).opacity(opacity)
                } else {
                    Style::stroke(&color, width_line)
                };
                svg.polyline(&px, style.class("series"));
            }
            for &(agent, (t, v)) in &p.targets {
                let (x, y) = axes.px(t, v);
                let color = palette::vehicle(agent - 1);
                svg.circle(x, y, 3.2, Style::stroke(&color, 1.2).with_fill("#fff"));
            }
            svg.end();
            let x_label = (r == 2).then_some("t");
            axes.frame(&mut svg, x_label, Some(LABELS[r][c]), true);
        }
    }
    legend.draw(&mut svg, grid_right + 12.0, header::HEIGHT + ROW_HEAD);
    svg.finish()
}

/// The lines of panel (row, col): every vehicle, then the reference on top (rows 0 and 1).
fn panel(
    scenario: &Scenario,
    trajectory: &Trajectory,
    steps: &[usize],
    tf: Option<usize>,
    row: usize,
    col: usize,
) -> Panel {
    let agents = scenario.vehicles.len() + 1;
    let reference = (row < 2).then_some(0);
    let mut lines = Vec::with_capacity(agents);
    for a in (1..agents).chain(reference) {
        let pts = match (row, col) {
            (0, c) => signals::sample(trajectory, steps, |s| {
                twist(trajectory, a, s).map(|t| t.to_array()[c])
            }),
            (1, 0) => signals::sample(trajectory, steps, |s| pose(trajectory, a, s).map(|g| g.x)),
            (1, 1) => signals::sample(trajectory, steps, |s| pose(trajectory, a, s).map(|g| g.y)),
            (1, _) => signals::sample_angle(trajectory, steps, |s| {
                pose(trajectory, a, s).map(|g| g.theta())
            }),
            (_, 0) => signals::sample(trajectory, steps, |s| {
                relative_to_reference(trajectory, a, s).map(|e| e.x)
            }),
            (_, 1) => signals::sample(trajectory, steps, |s| {
                relative_to_reference(trajectory, a, s).map(|e| e.y)
            }),
            _ => signals::sample_angle(trajectory, steps, |s| {
                relative_to_reference(trajectory, a, s).map(|e| e.theta())
            }),
        };
        lines.push((a, pts));
    }
    let mut targets = Vec::new();
    if let (2, Some(tf)) = (row, tf) {
        let t = trajectory.time(tf);
        for (k, desired) in desired_relative_to_reference(scenario)
            .into_iter()
            .enumerate()
        {
            let Some(d) = desired else { continue };
            let value = match col {
                0 => d.x,
                1 => d.y,
                _ => {
                    // Put the desired angle on the same turn as the drawn line at tf.
                    let drawn = lines
                        .get(k)
                        .filter(|(a, _)| *a == k + 1)
                        .and_then(|(_, pts)| pts.iter().find(|p| p.0 == t))
                        .map(|p| p.1);
                    drawn.map_or(d.theta(), |u| signals::unwrap(u, d.theta()))
                }
            };
            targets.push((k + 1, (t, value)));
        }
    }
    Panel { lines, targets }
}
