//! states.svg (the paper's Figs. 2, 4, 7): a grid of time series. Rows: control
//! input, configuration, configuration relative to the reference; one panel per
//! component of the group (see `components`): on SE(2) a 3x3 grid (x, y, theta), on
//! SE(3) 3 rows of six panels (x, y, z, then roll, pitch, yaw of
//! `R = Rz(yaw) Ry(pitch) Rx(roll)`, each angle unwrapped over time).

use super::axes::{Axes, Rect};
use super::components::StateComponents;
use super::decimate;
use super::header;
use super::legend::{Legend, Swatch};
use super::palette;
use super::scale::{self, Span};
use super::signals::{
    self, Point, desired_relative_to_reference, pose, relative_to_reference, tf_step, twist,
};
use super::svg::{Style, Svg, TextStyle};
use formation_core::scenario::Scenario;
use formation_core::trajectory::Trajectory;

/// Points allowed over all lines of one panel.
const PANEL_POINTS: usize = 60_000;
const PANEL_H: f64 = 150.0;
const COL_GAP: f64 = 14.0;
const ROW_HEAD: f64 = 30.0;
const ROW_PITCH: f64 = ROW_HEAD + PANEL_H + 28.0;
const MARGIN: f64 = 20.0;

/// One panel's lines: (agent, points), plus target dots.
struct Panel {
    lines: Vec<(usize, Vec<Point>)>,
    targets: Vec<(usize, Point)>,
}

pub fn render<G: StateComponents>(scenario: &Scenario<G>, trajectory: &Trajectory<G>) -> String {
    let n = scenario.vehicles.len();
    let agents = n + 1;
    let len = trajectory.len();
    let tf = tf_step(scenario, trajectory);
    let keep: Vec<usize> = tf.into_iter().collect();
    let steps = decimate::steps(len, decimate::budget(agents, PANEL_POINTS), &keep);
    let panels: Vec<Vec<Panel>> = (0..3)
        .map(|r| row_panels(scenario, trajectory, &steps, tf, r))
        .collect();

    let last_time = len
        .checked_sub(1)
        .map_or(scenario.t_end, |l| trajectory.time(l));
    let t_span = Span::new(trajectory.t0, last_time).padded(0.0);

    let mut legend = Legend::agents(scenario, true);
    legend.push("desired e at t_{f}", Swatch::Dot);
    legend.push("t_{f}", Swatch::Marker);
    let (legend_w, legend_h) = legend.size();
    let columns = G::LABELS.iter().map(|r| r.len()).max().unwrap_or(0);
    let (left, panel_w) = (G::LEFT, G::PANEL_W);
    let grid_right = MARGIN + columns as f64 * (left + panel_w + COL_GAP);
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
            G::ROWS[r],
            TextStyle::new(14.0).bold().color("#333"),
        );
        for (c, p) in row.iter().enumerate() {
            let rect = Rect {
                x: MARGIN + left + c as f64 * (left + panel_w + COL_GAP),
                y: top + ROW_HEAD,
                w: panel_w,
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
            axes.frame(&mut svg, x_label, Some(G::LABELS[r][c]), true);
        }
    }
    legend.draw(&mut svg, grid_right + 12.0, header::HEIGHT + ROW_HEAD);
    svg.finish()
}

/// The panels of `row`, one per component: every vehicle's line, then the
/// reference's on top (rows 0 and 1), and in row 2 the desired values at tf. Each
/// agent's components come from one pass over the run.
fn row_panels<G: StateComponents>(
    scenario: &Scenario<G>,
    trajectory: &Trajectory<G>,
    steps: &[usize],
    tf: Option<usize>,
    row: usize,
) -> Vec<Panel> {
    let agents = scenario.vehicles.len() + 1;
    let columns = G::LABELS[row].len();
    let reference = (row < 2).then_some(0);
    let mut panels: Vec<Panel> = (0..columns)
        .map(|_| Panel {
            lines: Vec::with_capacity(agents),
            targets: Vec::new(),
        })
        .collect();
    for a in (1..agents).chain(reference) {
        let lines = match row {
            0 => signals::sample_components(
                trajectory,
                steps,
                columns,
                |_| false,
                |s| twist(trajectory, a, s).map(|t| G::inputs(&t)),
            ),
            1 => signals::sample_components(trajectory, steps, columns, G::is_angle, |s| {
                pose(trajectory, a, s).map(|g| g.coordinates())
            }),
            _ => signals::sample_components(trajectory, steps, columns, G::is_angle, |s| {
                relative_to_reference(trajectory, a, s).map(|e| e.coordinates())
            }),
        };
        for (panel, pts) in panels.iter_mut().zip(lines) {
            panel.lines.push((a, pts));
        }
    }
    if let (2, Some(tf)) = (row, tf) {
        let t = trajectory.time(tf);
        for (k, desired) in desired_relative_to_reference(scenario)
            .into_iter()
            .enumerate()
        {
            let Some(d) = desired else { continue };
            let values = d.coordinates();
            for (col, panel) in panels.iter_mut().enumerate() {
                let raw = values[col];
                let value = if G::is_angle(col) {
                    // Put the desired angle on the same turn as the drawn line at tf.
                    let drawn = panel
                        .lines
                        .get(k)
                        .filter(|(a, _)| *a == k + 1)
                        .and_then(|(_, pts)| pts.iter().find(|p| p.0 == t))
                        .map(|p| p.1);
                    drawn.map_or(raw, |u| signals::unwrap(u, raw))
                } else {
                    raw
                };
                panel.targets.push((k + 1, (t, value)));
            }
        }
    }
    panels
}
