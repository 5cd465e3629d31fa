//! A generic line chart: measured series (lines through dots) and reference levels
//! against linear or base-10 log axes, under a title, with the legend in a corner of
//! the panel. The benchmark sweep draws its figures with it.

use super::axes::{Axes, Rect};
use super::header;
use super::legend::{Legend, Swatch};
use super::palette;
use super::scale::{self, Scale, Span};
use super::svg::{Style, Svg};

const LEFT: f64 = 90.0;
const TOP: f64 = 48.0;
const PANEL_W: f64 = 640.0;
const PANEL_H: f64 = 360.0;
const BOTTOM: f64 = 58.0;
const RIGHT: f64 = 24.0;
/// Between the legend box and the panel's frame.
const INSET: f64 = 8.0;
const LINE_WIDTH: f64 = 1.8;
const DASH: &str = "6 4";
const DOT_RADIUS: f64 = 3.0;
/// The opacity of a series' band.
const BAND_OPACITY: f64 = 0.18;

/// One line of a chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub dashed: bool,
    /// A dot at every point (off for reference lines such as a target).
    pub markers: bool,
    /// A shaded band in the series' color, `(x, low, high)` per point (empty: none).
    pub band: Vec<(f64, f64, f64)>,
}

impl Series {
    /// Measured points: a solid or dashed line with dots.
    pub fn measured(label: impl Into<String>, points: Vec<(f64, f64)>, dashed: bool) -> Series {
        Series {
            label: label.into(),
            points,
            dashed,
            markers: true,
            band: Vec::new(),
        }
    }

    /// [`Series::measured`] with a shaded band from `low` to `high` at each `x`.
    pub fn with_band(mut self, band: Vec<(f64, f64, f64)>) -> Series {
        self.band = band;
        self
    }

    /// A horizontal dashed line at `y` over `[x0, x1]`, without dots.
    pub fn level(label: impl Into<String>, y: f64, x0: f64, x1: f64) -> Series {
        Series {
            label: label.into(),
            points: vec![(x0, y), (x1, y)],
            dashed: true,
            markers: false,
            band: Vec::new(),
        }
    }
}

/// Where the legend goes, inside the panel (away from the data).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Corner {
    TopLeft,
    BottomRight,
}

/// A chart of series sharing two axes. Points that a log axis cannot show (zero,
/// negative) and non-finite points are left out; the axes cover all the others.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub log_y: bool,
    pub series: Vec<Series>,
    pub legend: Corner,
}

impl Chart {
    /// The chart as an SVG document; series `i` is drawn in vehicle color `i`.
    pub fn svg(&self) -> String {
        let shown: Vec<Vec<(f64, f64)>> = self
            .series
            .iter()
            .map(|s| {
                s.points
                    .iter()
                    .copied()
                    .filter(|&(x, y)| usable(x, self.log_x) && usable(y, self.log_y))
                    .collect()
            })
            .collect();
        let bands: Vec<Vec<(f64, f64, f64)>> = self
            .series
            .iter()
            .map(|s| {
                s.band
                    .iter()
                    .copied()
                    .filter(|&(x, lo, hi)| {
                        usable(x, self.log_x) && usable(lo, self.log_y) && usable(hi, self.log_y)
                    })
                    .collect()
            })
            .collect();
        let band_points = bands
            .iter()
            .flatten()
            .flat_map(|&(x, lo, hi)| [(x, lo), (x, hi)])
            .collect::<Vec<_>>();
        let all = || shown.iter().flatten().chain(&band_points);
        let rect = Rect {
            x: LEFT,
            y: TOP,
            w: PANEL_W,
            h: PANEL_H,
        };
        let axes = Axes::new(
            rect,
            covering(all().map(|p| p.0), self.log_x),
            covering(all().map(|p| p.1), self.log_y),
        );
        let width = (rect.right() + RIGHT).max(header::title_width(&self.title));
        let mut svg = Svg::new(width, rect.bottom() + BOTTOM, &self.title);
        header::title(&mut svg, LEFT, &self.title);
        axes.grid(&mut svg);
        for (i, band) in bands.iter().enumerate().filter(|(_, b)| b.len() >= 2) {
            let color = palette::vehicle(i);
            let outline: Vec<(f64, f64)> = band
                .iter()
                .map(|&(x, _, hi)| axes.px(x, hi))
                .chain(band.iter().rev().map(|&(x, lo, _)| axes.px(x, lo)))
                .collect();
            svg.polygon(
                &outline,
                Style::fill(&color).opacity(BAND_OPACITY).class("band"),
            );
        }
        let mut legend = Legend::default();
        for (i, (series, points)) in self.series.iter().zip(&shown).enumerate() {
            let color = palette::vehicle(i);
            let dash = series.dashed.then_some(DASH);
            let px: Vec<(f64, f64)> = points.iter().map(|&(x, y)| axes.px(x, y)).collect();
            let mut style = Style::stroke(&color, LINE_WIDTH).class("series");
            if let Some(d) = dash {
                style = style.dash(d);
            }
            svg.polyline(&px, style);
            if series.markers {
                for &(x, y) in &px {
                    svg.circle(x, y, DOT_RADIUS, Style::fill(&color).class("point"));
                }
            }
            legend.push_whole(&series.label, Swatch::Line { color, dash });
        }
        axes.frame(&mut svg, Some(&self.x_label), Some(&self.y_label), true);
        let (w, h) = legend.size();
        let (x, y) = match self.legend {
            Corner::TopLeft => (rect.x + INSET, rect.y + INSET),
            Corner::BottomRight => (rect.right() - INSET - w, rect.bottom() - INSET - h),
        };
        legend.draw(&mut svg, x, y);
        svg.finish()
    }
}

/// Whether `v` can be drawn on a (log) axis.
fn usable(v: f64, log: bool) -> bool {
    v.is_finite() && (!log || v > 0.0)
}

/// A scale over the values: whole decades on a log axis; on a linear one from zero
/// (or the smallest value, if negative) to 5 % above the largest.
fn covering(values: impl Iterator<Item = f64>, log: bool) -> Scale {
    if log {
        return Scale::Log10(scale::decade_span(values));
    }
    let span = Span::of(values).unwrap_or(Span::new(0.0, 1.0));
    let lo = span.lo.min(0.0);
    let hi = if span.hi > lo {
        span.hi + 0.05 * (span.hi - lo)
    } else {
        lo + 1.0
    };
    Scale::Linear(Span::new(lo, hi))
}
