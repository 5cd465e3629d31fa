//! plane.svg (the paper's Figs. 1, 3, 6): x-y trajectories with heading markers, the
//! formation tree at t0 and at tf, at equal aspect ratio.

use super::axes::{self, Axes, Rect};
use super::decimate;
use super::header;
use super::legend::{Legend, Swatch};
use super::palette;
use super::scale::{self, Scale, Span};
use super::signals::{pose, tf_step};
use super::svg::{Style, Svg};
use super::ticks;
use crate::lie::Se2;
use crate::record::Trajectory;
use crate::scenario::Scenario;

/// Points allowed over all lines of the figure.
const PANEL_POINTS: usize = 240_000;
const LEFT: f64 = 76.0;
const BOTTOM: f64 = 58.0;
const GAP: f64 = 26.0;
const MARGIN: f64 = 20.0;

pub fn render(scenario: &Scenario, trajectory: &Trajectory) -> String {
    let n = scenario.vehicles.len();
    let agents = n + 1;
    let len = trajectory.len();
    let tf = tf_step(scenario, trajectory);
    let keep: Vec<usize> = tf.into_iter().collect();
    let steps = decimate::steps(len, decimate::budget(agents, PANEL_POINTS), &keep);
    let paths: Vec<Vec<(usize, Se2)>> = (0..agents)
        .map(|a| {
            steps
                .iter()
                .filter_map(|&s| pose(trajectory, a, s).map(|g| (s, g)))
                .collect()
        })
        .collect();
    let style = MarkerStyle::for_agents(agents);
    let heading_steps = decimate::marker_steps(len, style.count);
    let formation_steps: Vec<usize> = std::iter::once(0).chain(tf).filter(|&s| s < len).collect();

    let (x_span, y_span) = data_spans(&paths);
    let (rect, x_span, y_span) = layout(x_span, y_span);
    let axes = equal_axes(rect, x_span, y_span);

    let mut legend = Legend::agents(scenario, true);
    legend.push("formation at t_{0}", Swatch::Formation { filled: false });
    legend.push("formation at t_{f}", Swatch::Formation { filled: true });
    let (legend_w, legend_h) = legend.size();
    let subtitle = header::summary(scenario, "x-y trajectories and headings");
    let width =
        (rect.right() + GAP + legend_w + MARGIN).max(header::width(&scenario.name, &subtitle));
    let height = (rect.bottom() + BOTTOM).max(header::HEIGHT + legend_h + MARGIN);

    let mut svg = Svg::new(width, height, &scenario.name);
    header::draw(&mut svg, MARGIN, &scenario.name, &subtitle);
    axes.grid(&mut svg);
    svg.clipped(rect.x, rect.y, rect.w, rect.h);
    draw_edges(
        &mut svg,
        &axes,
        scenario,
        trajectory,
        formation_steps.first().copied(),
        false,
    );
    let width_line = palette::line_width(agents);
    let opacity = palette::line_opacity(agents);
    for (k, path) in paths.iter().enumerate().skip(1) {
        let color = palette::vehicle(k - 1);
        let pts = trace(&axes, path, tf);
        let s = Style::stroke(&color, width_line).class("traj");
        svg.polyline(&pts, if opacity < 1.0 { s.opacity(opacity) } else { s });
    }
    if let Some(path) = paths.first() {
        let pts = trace(&axes, path, tf);
        let s = Style::stroke(palette::REFERENCE, 1.6)
            .dash(palette::REFERENCE_DASH)
            .class("traj");
        svg.polyline(&pts, s);
    }
    for agent in 0..agents {
        let color = palette::agent(agent);
        svg.group(Style::fill(&color));
        for &s in &heading_steps {
            if let Some(g) = pose(trajectory, agent, s) {
                svg.polygon(&triangle(&axes, &g, style.heading), Style::default());
            }
        }
        svg.end();
    }
    draw_edges(
        &mut svg,
        &axes,
        scenario,
        trajectory,
        formation_steps.get(1).copied(),
        true,
    );
    for (i, &s) in formation_steps.iter().enumerate() {
        let filled = i == 1;
        for agent in 0..agents {
            let Some(g) = pose(trajectory, agent, s) else {
                continue;
            };
            let color = palette::agent(agent);
            let marker = if filled {
                Style::stroke("#222", 0.8).with_fill(&color)
            } else {
                Style::stroke(&color, 1.3).with_fill("#fff")
            };
            svg.polygon(&triangle(&axes, &g, style.formation), marker);
        }
    }
    svg.end();
    axes.frame(&mut svg, Some("x"), Some("y"), true);
    legend.draw(&mut svg, rect.right() + GAP, rect.y);
    svg.finish()
}

/// Sizes (px) and count of the markers, smaller and fewer with many agents.
struct MarkerStyle {
    count: usize,
    heading: (f64, f64),
    formation: (f64, f64),
}

impl MarkerStyle {
    fn for_agents(agents: usize) -> Self {
        let (count, s) = match agents {
            0..=17 => (10, 1.0),
            18..=129 => (6, 0.75),
            _ => (3, 0.5),
        };
        MarkerStyle {
            count,
            heading: (10.0 * s, 3.6 * s),
            formation: (16.0 * s, 6.0 * s),
        }
    }
}

/// The finite extent of every path.
fn data_spans(paths: &[Vec<(usize, Se2)>]) -> (Span, Span) {
    let (mut xs, mut ys) = (None, None);
    for (_, g) in paths.iter().flatten() {
        scale::include(&mut xs, g.x);
        scale::include(&mut ys, g.y);
    }
    let fallback = Span::new(-1.0, 1.0);
    (xs.unwrap_or(fallback), ys.unwrap_or(fallback))
}

/// The plot rectangle, shaped after the data within limits, and the spans widened to
/// fill it at one scale for both axes.
fn layout(x: Span, y: Span) -> (Rect, Span, Span) {
    let (x, y) = (x.padded(0.05), y.padded(0.05));
    let (x, y) = (
        x.widened_to(y.width() * 1e-3),
        y.widened_to(x.width() * 1e-3),
    );
    let aspect = y.width() / x.width();
    let (w, h) = if aspect <= 1.0 {
        (680.0, (680.0 * aspect).clamp(400.0, 680.0))
    } else {
        ((620.0 / aspect).clamp(420.0, 620.0), 620.0)
    };
    let px_per_unit = (w / x.width()).min(h / y.width());
    let rect = Rect {
        x: MARGIN + LEFT,
        y: header::HEIGHT + 10.0,
        w,
        h,
    };
    (
        rect,
        x.widened_to(w / px_per_unit),
        y.widened_to(h / px_per_unit),
    )
}

/// Axes with one tick step for x and y (the same length on screen), as many as fit,
/// at least two on each axis when possible.
fn equal_axes(rect: Rect, x: Span, y: Span) -> Axes {
    let longest = x.width().max(y.width());
    let start = ((rect.w.max(rect.h) / 80.0).floor() as usize).clamp(3, 12);
    let mut sparsest = None;
    for target in (2..=start).rev() {
        let step = ticks::step_for(0.0, longest, target);
        let xt = ticks::linear_with_step(x.lo, x.hi, step);
        let yt = ticks::linear_with_step(y.lo, y.hi, step);
        if xt.len() < 2 || yt.len() < 2 {
            continue;
        }
        if axes::fits(&xt, x, rect.w, true) {
            return Axes::with_ticks(rect, Scale::Linear(x), Scale::Linear(y), xt, yt);
        }
        sparsest = Some((xt, yt));
    }
    let (xt, yt) = sparsest.unwrap_or_else(|| {
        let step = ticks::step_for(0.0, longest, start);
        (
            ticks::linear_with_step(x.lo, x.hi, step),
            ticks::linear_with_step(y.lo, y.hi, step),
        )
    });
    Axes::with_ticks(rect, Scale::Linear(x), Scale::Linear(y), xt, yt)
}

/// A path in pixels, simplified but through its tf point.
fn trace(axes: &Axes, path: &[(usize, Se2)], tf: Option<usize>) -> Vec<(f64, f64)> {
    let points: Vec<(f64, f64)> = path.iter().map(|(_, g)| (g.x, g.y)).collect();
    let keep: Vec<usize> = path
        .iter()
        .position(|(s, _)| Some(*s) == tf)
        .into_iter()
        .collect();
    axes.trace(&points, &keep)
}

/// A triangle pointing along the heading of `g`: (length, half width) in px. Equal
/// aspect keeps angles, and the screen's y points down, hence `-sin`.
fn triangle(axes: &Axes, g: &Se2, (length, half): (f64, f64)) -> [(f64, f64); 3] {
    let (cx, cy) = axes.px(g.x, g.y);
    let (dx, dy) = (g.cos, -g.sin);
    let (nx, ny) = (-dy, dx);
    let (bx, by) = (cx - 0.4 * length * dx, cy - 0.4 * length * dy);
    [
        (cx + 0.6 * length * dx, cy + 0.6 * length * dy),
        (bx + half * nx, by + half * ny),
        (bx - half * nx, by - half * ny),
    ]
}

/// The tree edges (vehicle to parent) at `step`: dashed grey at t0, solid dark at tf.
fn draw_edges(
    svg: &mut Svg,
    axes: &Axes,
    scenario: &Scenario,
    trajectory: &Trajectory,
    step: Option<usize>,
    final_edges: bool,
) {
    let Some(step) = step else { return };
    let group = if final_edges {
        Style::stroke("#444", 0.9)
    } else {
        Style::stroke("#9a9a9a", 0.9).dash("4 3")
    };
    svg.group(group.class("edge"));
    for (k, v) in scenario.vehicles.iter().enumerate() {
        let parent = pose(trajectory, Trajectory::parent_agent(v.parent), step);
        if let (Some(a), Some(b)) = (parent, pose(trajectory, k + 1, step)) {
            let (x1, y1) = axes.px(a.x, a.y);
            let (x2, y2) = axes.px(b.x, b.y);
            svg.line(x1, y1, x2, y2, Style::default());
        }
    }
    svg.end();
}
