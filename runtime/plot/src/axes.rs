//! One plotting panel: its pixel rectangle, its two axes, and how grid, frame, ticks,
//! labels and reference lines are drawn.

use super::scale::{Axis, Scale, Span};
use super::simplify::{self, simplify};
use super::svg::{Anchor, Style, Svg, TextStyle, text_width};
use super::ticks::{self, Tick};

/// Tick label size (px).
pub const TICK_SIZE: f64 = 11.0;
/// Axis label size (px).
pub const LABEL_SIZE: f64 = 13.0;

const FRAME: &str = "#444";
const GRID: &str = "#e6e6e6";
const GRID_MINOR: &str = "#f3f3f3";
const TICK_LEN: f64 = 4.0;

/// A pixel rectangle (y grows downwards).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    pub x: f64,
    pub y: f64,
    pub w: f64,
    pub h: f64,
}

impl Rect {
    pub fn right(&self) -> f64 {
        self.x + self.w
    }
    pub fn bottom(&self) -> f64 {
        self.y + self.h
    }
}

/// A panel: where it is, how data maps into it and where its ticks are.
#[derive(Debug, Clone)]
pub struct Axes {
    pub rect: Rect,
    pub x: Axis,
    pub y: Axis,
    pub x_ticks: Vec<Tick>,
    pub y_ticks: Vec<Tick>,
}

impl Axes {
    /// Linear axes over the spans, with as many ticks as fit without labels colliding.
    pub fn linear(rect: Rect, x: Span, y: Span) -> Self {
        Axes::new(rect, Scale::Linear(x), Scale::Linear(y))
    }

    /// Linear x, logarithmic y (`y` holds the decade exponents).
    pub fn log_y(rect: Rect, x: Span, y: Span) -> Self {
        Axes::new(rect, Scale::Linear(x), Scale::Log10(y))
    }

    /// Axes on any two scales: on a linear one as many ticks as fit without labels
    /// colliding, on a log one a tick per decade, labels thinned to fit.
    pub fn new(rect: Rect, x: Scale, y: Scale) -> Self {
        let x_ticks = scale_ticks(x, rect.w, true);
        let y_ticks = scale_ticks(y, rect.h, false);
        Axes::with_ticks(rect, x, y, x_ticks, y_ticks)
    }

    pub fn with_ticks(
        rect: Rect,
        x: Scale,
        y: Scale,
        x_ticks: Vec<Tick>,
        y_ticks: Vec<Tick>,
    ) -> Self {
        Axes {
            rect,
            x: Axis {
                scale: x,
                p0: rect.x,
                p1: rect.right(),
            },
            y: Axis {
                scale: y,
                p0: rect.bottom(),
                p1: rect.y,
            },
            x_ticks,
            y_ticks,
        }
    }

    /// Data to pixels.
    pub fn px(&self, x: f64, y: f64) -> (f64, f64) {
        (self.x.map(x), self.y.map(y))
    }

    /// A data line in pixels, without the points that would not show, always keeping
    /// its ends and the points at the indices in `keep`.
    pub fn trace(&self, points: &[(f64, f64)], keep: &[usize]) -> Vec<(f64, f64)> {
        let px: Vec<(f64, f64)> = points.iter().map(|&(x, y)| self.px(x, y)).collect();
        simplify(&px, keep, simplify::TOLERANCE)
    }

    /// Grid lines at the ticks (drawn first, under the data): minor ones lighter.
    pub fn grid(&self, svg: &mut Svg) {
        self.grid_lines(svg, false, GRID_MINOR);
        self.grid_lines(svg, true, GRID);
    }

    fn grid_lines(&self, svg: &mut Svg, major: bool, color: &str) {
        let r = self.rect;
        let xs: Vec<f64> = visible(&self.x_ticks, &self.x, major);
        let ys: Vec<f64> = visible(&self.y_ticks, &self.y, major);
        if xs.is_empty() && ys.is_empty() {
            return;
        }
        svg.group(Style::stroke(color, 1.0));
        for x in xs {
            svg.line(x, r.y, x, r.bottom(), Style::default());
        }
        for y in ys {
            svg.line(r.x, y, r.right(), y, Style::default());
        }
        svg.end();
    }

    /// Frame, tick marks, tick labels and the axis labels (drawn last, over the data).
    /// `x_labels` false leaves out the x tick labels (panels sharing a time axis).
    pub fn frame(
        &self,
        svg: &mut Svg,
        x_label: Option<&str>,
        y_label: Option<&str>,
        x_labels: bool,
    ) {
        let r = self.rect;
        svg.rect(r.x, r.y, r.w, r.h, Style::stroke(FRAME, 1.0));
        svg.group(Style::stroke(FRAME, 1.0));
        for t in self
            .x_ticks
            .iter()
            .filter(|t| self.x.scale.contains(t.value))
        {
            let x = self.x.map(t.value);
            let len = if t.major { TICK_LEN } else { TICK_LEN * 0.5 };
            svg.line(x, r.bottom(), x, r.bottom() + len, Style::default());
        }
        for t in self
            .y_ticks
            .iter()
            .filter(|t| self.y.scale.contains(t.value))
        {
            let y = self.y.map(t.value);
            let len = if t.major { TICK_LEN } else { TICK_LEN * 0.5 };
            svg.line(r.x - len, y, r.x, y, Style::default());
        }
        svg.end();
        let tick_style = TextStyle::new(TICK_SIZE).color("#333");
        if x_labels {
            for t in self
                .x_ticks
                .iter()
                .filter(|t| self.x.scale.contains(t.value))
            {
                if let Some(label) = &t.label {
                    let x = self.x.map(t.value);
                    let y = r.bottom() + TICK_LEN + TICK_SIZE + 2.0;
                    svg.text(x, y, label, tick_style.anchor(Anchor::Middle));
                }
            }
        }
        let mut widest: f64 = 0.0;
        for t in self
            .y_ticks
            .iter()
            .filter(|t| self.y.scale.contains(t.value))
        {
            if let Some(label) = &t.label {
                let y = self.y.map(t.value) + 0.35 * TICK_SIZE;
                svg.text(
                    r.x - TICK_LEN - 3.0,
                    y,
                    label,
                    tick_style.anchor(Anchor::End),
                );
                widest = widest.max(text_width(label, TICK_SIZE));
            }
        }
        let label_style = TextStyle::new(LABEL_SIZE);
        if let Some(label) = x_label {
            let y = r.bottom() + TICK_LEN + TICK_SIZE + LABEL_SIZE + 8.0;
            svg.text(
                r.x + 0.5 * r.w,
                y,
                label,
                label_style.anchor(Anchor::Middle),
            );
        }
        if let Some(label) = y_label {
            let x = r.x - TICK_LEN - 8.0 - widest - 0.3 * LABEL_SIZE;
            svg.text(
                x,
                r.y + 0.5 * r.h,
                label,
                label_style.anchor(Anchor::Middle).vertical(),
            );
        }
    }

    /// A vertical line at data `x` across the panel, with an optional label at its top.
    pub fn vline(&self, svg: &mut Svg, x: f64, style: Style, label: Option<&str>) {
        if !self.x.scale.contains(x) {
            return;
        }
        let px = self.x.map(x);
        svg.line(px, self.rect.y, px, self.rect.bottom(), style);
        if let Some(label) = label {
            let s = TextStyle::new(TICK_SIZE).color("#555");
            let w = text_width(label, TICK_SIZE);
            let (tx, anchor) = if px + 4.0 + w < self.rect.right() {
                (px + 4.0, Anchor::Start)
            } else {
                (px - 4.0, Anchor::End)
            };
            svg.text(tx, self.rect.y + TICK_SIZE + 3.0, label, s.anchor(anchor));
        }
    }

    /// A horizontal line at data `y` across the panel, with an optional label above its right end.
    pub fn hline(&self, svg: &mut Svg, y: f64, style: Style, label: Option<&str>) {
        if !self.y.scale.contains(y) {
            return;
        }
        let py = self.y.map(y);
        svg.line(self.rect.x, py, self.rect.right(), py, style);
        if let Some(label) = label {
            let s = TextStyle::new(TICK_SIZE).color("#555").anchor(Anchor::End);
            let ty = if py - TICK_SIZE - 2.0 > self.rect.y {
                py - 4.0
            } else {
                py + TICK_SIZE + 2.0
            };
            svg.text(self.rect.right() - 5.0, ty, label, s);
        }
    }
}

/// Pixel positions of the major (or minor) ticks that lie on the axis.
fn visible(ticks: &[Tick], axis: &Axis, major: bool) -> Vec<f64> {
    ticks
        .iter()
        .filter(|t| t.major == major && axis.scale.contains(t.value))
        .map(|t| axis.map(t.value))
        .collect()
}

/// The ticks of `scale` along `pixels` px: fitting linear ticks, or decades with at
/// most one label per 28 px (vertical) or 55 px (horizontal).
fn scale_ticks(scale: Scale, pixels: f64, horizontal: bool) -> Vec<Tick> {
    match scale {
        Scale::Linear(span) => fitting_ticks(span, pixels, horizontal),
        Scale::Log10(span) => {
            let spacing = if horizontal { 55.0 } else { 28.0 };
            let max_labels = ((pixels / spacing).floor() as usize).max(2);
            ticks::decades(span.lo.round() as i32, span.hi.round() as i32, max_labels)
        }
    }
}

/// Linear ticks over `span` along `pixels` px: start from one per ~`spacing` px and
/// thin them until their labels no longer collide, keeping at least two ticks.
fn fitting_ticks(span: Span, pixels: f64, horizontal: bool) -> Vec<Tick> {
    let spacing = if horizontal { 55.0 } else { 36.0 };
    let start = ((pixels / spacing).floor() as usize).clamp(3, 12);
    let mut sparsest = None;
    for target in (2..=start).rev() {
        let ticks = ticks::linear(span.lo, span.hi, target);
        if ticks.len() < 2 {
            continue;
        }
        if fits(&ticks, span, pixels, horizontal) {
            return ticks;
        }
        sparsest = Some(ticks);
    }
    sparsest.unwrap_or_else(|| ticks::linear(span.lo, span.hi, start))
}

/// Whether neighbouring tick labels keep a gap between them.
pub fn fits(ticks: &[Tick], span: Span, pixels: f64, horizontal: bool) -> bool {
    if ticks.len() < 2 {
        return true;
    }
    let gap_px = (ticks[1].value - ticks[0].value).abs() / span.width() * pixels;
    let need = if horizontal {
        let widest = ticks
            .iter()
            .filter_map(|t| t.label.as_deref())
            .map(|l| text_width(l, TICK_SIZE))
            .fold(0.0, f64::max);
        widest + 12.0
    } else {
        TICK_SIZE * 2.0
    };
    gap_px >= need
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_fit_their_panel() {
        for (lo, hi, w) in [
            (0.0, 10.0, 300.0),
            (-123456.0, 987654.0, 200.0),
            (0.0, 1e-9, 120.0),
        ] {
            let span = Span::new(lo, hi);
            let ticks = fitting_ticks(span, w, true);
            assert!(ticks.len() >= 2, "{ticks:?}");
            assert!(fits(&ticks, span, w, true), "{ticks:?}");
        }
    }

    #[test]
    fn pixels_follow_the_data_with_y_pointing_up() {
        let rect = Rect {
            x: 50.0,
            y: 20.0,
            w: 200.0,
            h: 100.0,
        };
        let axes = Axes::linear(rect, Span::new(0.0, 2.0), Span::new(-1.0, 1.0));
        assert_eq!(axes.px(0.0, -1.0), (50.0, 120.0));
        assert_eq!(axes.px(2.0, 1.0), (250.0, 20.0));
        assert_eq!(axes.px(1.0, 0.0), (150.0, 70.0));
    }
}
