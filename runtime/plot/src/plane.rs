//! plane.svg (the paper's Figs. 1, 3, 6): trajectories with heading markers, the
//! formation tree at t0 and at tf, at equal aspect ratio, in every view of the group
//! (see `projection`): SE(2) the x-y plane; SE(3) a top view (x-y) and a side view
//! (x-z) side by side, each with its own equal axes, under one legend. A run with
//! bodies also draws each vehicle's measured path, thin and dashed.

use super::axes::{self, Axes, Rect};
use super::decimate;
use super::header;
use super::legend::{Legend, Swatch};
use super::palette;
use super::projection::{Placed, PlaneViews, Projection};
use super::scale::{self, Scale, Span};
use super::signals::{pose, tf_step};
use super::svg::{Style, Svg, TextStyle};
use super::ticks;
use formation_core::scenario::Scenario;
use formation_core::trajectory::Trajectory;

/// Points allowed over all lines of the figure.
const PANEL_POINTS: usize = 240_000;
const LEFT: f64 = 76.0;
const BOTTOM: f64 = 58.0;
const GAP: f64 = 26.0;
const MARGIN: f64 = 20.0;
/// Room above a titled view for its title.
const VIEW_HEAD: f64 = 30.0;

/// The limits a view's rectangle is shaped within (px).
#[derive(Debug, Clone, Copy)]
struct Frame {
    /// Width of a view wider than tall, and the most height it may have.
    wide: f64,
    min_h: f64,
    /// Height of a view taller than wide, and the least width it may have.
    tall: f64,
    min_w: f64,
}

/// A figure of one view.
const SINGLE: Frame = Frame {
    wide: 680.0,
    min_h: 400.0,
    tall: 620.0,
    min_w: 420.0,
};
/// Each of several views side by side.
const SEVERAL: Frame = Frame {
    wide: 520.0,
    min_h: 260.0,
    tall: 480.0,
    min_w: 300.0,
};

/// One view laid out: its projection, every agent's drawn path (and, in a run with
/// bodies, every agent's measured path) and its axes.
struct View<G> {
    projection: Projection<G>,
    paths: Vec<Vec<(usize, Placed)>>,
    measured: Vec<Vec<(usize, Placed)>>,
    axes: Axes,
}

/// The dash of a measured path.
const MEASURED_DASH: &str = "3 3";

/// `measured`: the poses vehicles with bodies measured, drawn dashed beside their paths.
pub fn render<G: PlaneViews>(
    scenario: &Scenario<G>,
    trajectory: &Trajectory<G>,
    measured: Option<&Trajectory<G>>,
) -> String {
    let projections = G::views();
    let n = scenario.vehicles.len();
    let agents = n + 1;
    let len = trajectory.len();
    let tf = tf_step(scenario, trajectory);
    let keep: Vec<usize> = tf.into_iter().collect();
    let lines = agents * projections.len();
    let steps = decimate::steps(len, decimate::budget(lines, PANEL_POINTS), &keep);
    let style = MarkerStyle::for_agents(agents);
    let heading_steps = decimate::marker_steps(len, style.count);
    let formation_steps: Vec<usize> = std::iter::once(0).chain(tf).filter(|&s| s < len).collect();

    let frame = if projections.len() > 1 {
        SEVERAL
    } else {
        SINGLE
    };
    let mut left = MARGIN + LEFT;
    let mut views = Vec::with_capacity(projections.len());
    for projection in projections {
        let placed = |t: &Trajectory<G>| -> Vec<Vec<(usize, Placed)>> {
            (0..agents)
                .map(|a| {
                    steps
                        .iter()
                        .filter_map(|&s| pose(t, a, s).map(|g| (s, projection.place(&g))))
                        .collect()
                })
                .collect()
        };
        let paths = placed(trajectory);
        let measured = measured.map(placed).unwrap_or_default();
        let (x_span, y_span) = data_spans(&paths);
        let head = if projection.title.is_some() {
            VIEW_HEAD
        } else {
            10.0
        };
        let (rect, x_span, y_span) = layout(frame, left, header::HEIGHT + head, x_span, y_span);
        left = rect.right() + GAP + LEFT;
        let axes = equal_axes(rect, x_span, y_span);
        views.push(View {
            projection,
            paths,
            measured,
            axes,
        });
    }

    let mut legend = Legend::agents(scenario, true);
    if measured.is_some() {
        legend.push(
            "measured",
            Swatch::Line {
                color: "#555".to_string(),
                dash: Some(MEASURED_DASH),
            },
        );
    }
    legend.push("formation at t_{0}", Swatch::Formation { filled: false });
    legend.push("formation at t_{f}", Swatch::Formation { filled: true });
    let (legend_w, legend_h) = legend.size();
    let subtitle = header::summary(scenario, G::CAPTION);
    let right = views.last().map_or(MARGIN, |v| v.axes.rect.right());
    let bottom = views
        .iter()
        .map(|v| v.axes.rect.bottom())
        .fold(header::HEIGHT, f64::max);
    let legend_top = views.first().map_or(header::HEIGHT, |v| v.axes.rect.y);
    let width = (right + GAP + legend_w + MARGIN).max(header::width(&scenario.name, &subtitle));
    let height = (bottom + BOTTOM).max(legend_top + legend_h + MARGIN);

    let mut svg = Svg::new(width, height, &scenario.name);
    header::draw(&mut svg, MARGIN, &scenario.name, &subtitle);
    for view in &views {
        draw_view(
            &mut svg,
            view,
            scenario,
            trajectory,
            &style,
            &heading_steps,
            &formation_steps,
            tf,
        );
    }
    legend.draw(&mut svg, right + GAP, legend_top);
    svg.finish()
}

/// One view: grid, tree edges at t0, paths, heading markers, edges and formation
/// markers at tf, frame.
#[allow(clippy::too_many_arguments)]
fn draw_view<G: PlaneViews>(
    svg: &mut Svg,
    view: &View<G>,
    scenario: &Scenario<G>,
    trajectory: &Trajectory<G>,
    style: &MarkerStyle,
    heading_steps: &[usize],
    formation_steps: &[usize],
    tf: Option<usize>,
) {
    let (axes, projection) = (&view.axes, &view.projection);
    let rect = axes.rect;
    let agents = scenario.vehicles.len() + 1;
    if let Some(title) = projection.title {
        svg.group(Style::default().class(projection.class));
        svg.text(
            rect.x,
            rect.y - 10.0,
            title,
            TextStyle::new(14.0).bold().color("#333"),
        );
    }
    axes.grid(svg);
    svg.clipped(rect.x, rect.y, rect.w, rect.h);
    let edges_at = |svg: &mut Svg, step: Option<usize>, final_edges: bool| {
        draw_edges(
            svg,
            axes,
            projection,
            scenario,
            trajectory,
            step,
            final_edges,
        )
    };
    edges_at(svg, formation_steps.first().copied(), false);
    let width_line = palette::line_width(agents);
    let opacity = palette::line_opacity(agents);
    for (k, path) in view.paths.iter().enumerate().skip(1) {
        let color = palette::vehicle(k - 1);
        let pts = trace(axes, path, tf);
        let s = Style::stroke(&color, width_line).class("traj");
        svg.polyline(&pts, if opacity < 1.0 { s.opacity(opacity) } else { s });
    }
    for (k, path) in view.measured.iter().enumerate().skip(1) {
        let color = palette::vehicle(k - 1);
        let pts = trace(axes, path, tf);
        let s = Style::stroke(&color, width_line * 0.6)
            .dash(MEASURED_DASH)
            .class("measured");
        svg.polyline(&pts, s);
    }
    if let Some(path) = view.paths.first() {
        let pts = trace(axes, path, tf);
        let s = Style::stroke(palette::REFERENCE, 1.6)
            .dash(palette::REFERENCE_DASH)
            .class("traj");
        svg.polyline(&pts, s);
    }
    for agent in 0..agents {
        let color = palette::agent(agent);
        svg.group(Style::fill(&color));
        for &s in heading_steps {
            if let Some(g) = pose(trajectory, agent, s) {
                let placed = projection.place(&g);
                svg.polygon(&triangle(axes, &placed, style.heading), Style::default());
            }
        }
        svg.end();
    }
    edges_at(svg, formation_steps.get(1).copied(), true);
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
            let placed = projection.place(&g);
            svg.polygon(&triangle(axes, &placed, style.formation), marker);
        }
    }
    svg.end();
    axes.frame(
        svg,
        Some(projection.x_label),
        Some(projection.y_label),
        true,
    );
    if projection.title.is_some() {
        svg.end();
    }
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
fn data_spans(paths: &[Vec<(usize, Placed)>]) -> (Span, Span) {
    let (mut xs, mut ys) = (None, None);
    for (_, p) in paths.iter().flatten() {
        scale::include(&mut xs, p.at.0);
        scale::include(&mut ys, p.at.1);
    }
    let fallback = Span::new(-1.0, 1.0);
    (xs.unwrap_or(fallback), ys.unwrap_or(fallback))
}

/// The plot rectangle at (`left`, `top`), shaped after the data within the frame's
/// limits, and the spans widened to fill it at one scale for both axes.
fn layout(frame: Frame, left: f64, top: f64, x: Span, y: Span) -> (Rect, Span, Span) {
    let (x, y) = (x.padded(0.05), y.padded(0.05));
    let (x, y) = (
        x.widened_to(y.width() * 1e-3),
        y.widened_to(x.width() * 1e-3),
    );
    let aspect = y.width() / x.width();
    let (w, h) = if aspect <= 1.0 {
        (
            frame.wide,
            (frame.wide * aspect).clamp(frame.min_h, frame.wide),
        )
    } else {
        (
            (frame.tall / aspect).clamp(frame.min_w, frame.tall),
            frame.tall,
        )
    };
    let px_per_unit = (w / x.width()).min(h / y.width());
    let rect = Rect {
        x: left,
        y: top,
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
fn trace(axes: &Axes, path: &[(usize, Placed)], tf: Option<usize>) -> Vec<(f64, f64)> {
    let points: Vec<(f64, f64)> = path.iter().map(|(_, p)| p.at).collect();
    let keep: Vec<usize> = path
        .iter()
        .position(|(s, _)| Some(*s) == tf)
        .into_iter()
        .collect();
    axes.trace(&points, &keep)
}

/// A triangle pointing along the heading of `p`: (length, half width) in px, the
/// length shortened as the view foreshortens the body x axis. Equal aspect keeps
/// angles, and the screen's y points down, hence the negated vertical component.
fn triangle(axes: &Axes, p: &Placed, (length, half): (f64, f64)) -> [(f64, f64); 3] {
    let (cx, cy) = axes.px(p.at.0, p.at.1);
    let (dx, dy) = (p.heading.0, -p.heading.1);
    let (nx, ny) = (-dy, dx);
    let length = length * p.length;
    let (bx, by) = (cx - 0.4 * length * dx, cy - 0.4 * length * dy);
    [
        (cx + 0.6 * length * dx, cy + 0.6 * length * dy),
        (bx + half * nx, by + half * ny),
        (bx - half * nx, by - half * ny),
    ]
}

/// The tree edges (vehicle to parent) at `step`: dashed grey at t0, solid dark at tf.
fn draw_edges<G: PlaneViews>(
    svg: &mut Svg,
    axes: &Axes,
    projection: &Projection<G>,
    scenario: &Scenario<G>,
    trajectory: &Trajectory<G>,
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
        let parent = pose(trajectory, v.parent.agent(), step);
        if let (Some(a), Some(b)) = (parent, pose(trajectory, k + 1, step)) {
            let (a, b) = (projection.place(&a).at, projection.place(&b).at);
            let (x1, y1) = axes.px(a.0, a.1);
            let (x2, y2) = axes.px(b.0, b.1);
            svg.line(x1, y1, x2, y2, Style::default());
        }
    }
    svg.end();
}
