//! Data ranges and the maps from data to pixels (linear and base-10 logarithmic).

/// The smallest value a log axis shows; smaller values (and zero) are drawn at it.
pub const LOG_FLOOR: f64 = 1e-16;

/// Values beyond this magnitude are clamped when ranges are measured, so that
/// `hi - lo` stays finite.
const HUGE: f64 = 1e300;

/// A closed data interval [lo, hi] built from finite values only.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Span {
    pub lo: f64,
    pub hi: f64,
}

impl Span {
    pub fn new(lo: f64, hi: f64) -> Self {
        Span {
            lo: lo.min(hi),
            hi: lo.max(hi),
        }
    }

    /// The range of the finite values, `None` if there are none.
    pub fn of(values: impl IntoIterator<Item = f64>) -> Option<Span> {
        let mut span: Option<Span> = None;
        for v in values {
            include(&mut span, v);
        }
        span
    }

    pub fn width(&self) -> f64 {
        self.hi - self.lo
    }

    pub fn center(&self) -> f64 {
        0.5 * (self.lo + self.hi)
    }

    /// Widened by `fraction` of its width on each side. A degenerate span (a single
    /// value, or a width lost in rounding) becomes `value +- max(|value| / 10, 1)`
    /// scaled down for tiny values so that the line sits in the middle of the panel.
    pub fn padded(self, fraction: f64) -> Span {
        let scale = self.lo.abs().max(self.hi.abs());
        if self.width() <= scale * 1e-12 || self.width() <= f64::MIN_POSITIVE {
            let c = self.center();
            let half = if c == 0.0 { 1.0 } else { c.abs() * 0.1 };
            return Span::new(c - half, c + half);
        }
        let pad = self.width() * fraction;
        Span::new(self.lo - pad, self.hi + pad)
    }

    /// Grown symmetrically to `width` (no change if already wider).
    pub fn widened_to(self, width: f64) -> Span {
        if width <= self.width() {
            return self;
        }
        let c = self.center();
        Span::new(c - 0.5 * width, c + 0.5 * width)
    }
}

/// Adds a value to an optional span; non-finite values are ignored.
pub fn include(span: &mut Option<Span>, v: f64) {
    if !v.is_finite() {
        return;
    }
    let v = v.clamp(-HUGE, HUGE);
    *span = Some(match *span {
        None => Span::new(v, v),
        Some(s) => Span::new(s.lo.min(v), s.hi.max(v)),
    });
}

/// How data values are spread along an axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scale {
    Linear(Span),
    /// Base-10 logarithmic between 10^lo and 10^hi (the span holds the exponents).
    Log10(Span),
}

impl Scale {
    /// The position of `v` as a fraction of the axis (0 at lo, 1 at hi; outside for
    /// values out of range). On a log axis values below [`LOG_FLOOR`] sit at the floor.
    pub fn fraction(&self, v: f64) -> f64 {
        match self {
            Scale::Linear(s) => (v - s.lo) / s.width(),
            Scale::Log10(s) => (v.max(LOG_FLOOR).log10() - s.lo) / s.width(),
        }
    }

    /// Whether `v` lies within the axis (with a little slack for rounding).
    pub fn contains(&self, v: f64) -> bool {
        let f = self.fraction(v);
        (-1e-9..=1.0 + 1e-9).contains(&f)
    }
}

/// A scale laid onto pixels: `p0` is where lo goes, `p1` where hi goes (for a y axis
/// `p0` is the bottom, so `p0 > p1`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axis {
    pub scale: Scale,
    pub p0: f64,
    pub p1: f64,
}

impl Axis {
    pub fn map(&self, v: f64) -> f64 {
        self.p0 + self.scale.fraction(v) * (self.p1 - self.p0)
    }
}

/// A log axis over whole decades that cover the finite values (floored at
/// [`LOG_FLOOR`]) with some room: the smallest value sits at least half a decade
/// above the bottom, the largest a little below the top.
pub fn log_span(values: impl IntoIterator<Item = f64>) -> Span {
    let span = Span::of(
        values
            .into_iter()
            .filter(|v| v.is_finite())
            .map(|v| v.max(LOG_FLOOR)),
    );
    let (lo, hi) = match span {
        Some(s) => ((s.lo.log10() - 0.5).floor(), (s.hi.log10() + 0.05).ceil()),
        None => (-1.0, 0.0),
    };
    if hi > lo {
        Span::new(lo, hi)
    } else {
        Span::new(lo, lo + 1.0)
    }
}

/// The fewest whole decades that cover the positive finite values (at least one;
/// 1 to 10 when there are none), as exponents: values may sit on the ends.
pub fn decade_span(values: impl IntoIterator<Item = f64>) -> Span {
    let span = Span::of(
        values
            .into_iter()
            .filter(|v| v.is_finite() && *v > 0.0)
            .map(|v| v.max(LOG_FLOOR)),
    );
    let (lo, hi) = match span {
        Some(s) => (s.lo.log10().floor(), s.hi.log10().ceil()),
        None => (0.0, 1.0),
    };
    if hi > lo {
        Span::new(lo, hi)
    } else {
        Span::new(lo, lo + 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spans_skip_non_finite_values() {
        let s = Span::of([f64::NAN, 2.0, f64::INFINITY, -1.0, f64::NEG_INFINITY]);
        assert_eq!(s, Some(Span::new(-1.0, 2.0)));
        assert_eq!(Span::of([f64::NAN]), None);
        let huge = Span::of([-f64::MAX, f64::MAX]).map(|s| s.width());
        assert!(huge.is_some_and(f64::is_finite));
    }

    #[test]
    fn degenerate_spans_get_a_width() {
        for v in [0.0, 5.0, -3.0, 1e-20, 1e12] {
            let s = Span::new(v, v).padded(0.05);
            assert!(s.width() > 0.0 && s.lo < v && s.hi > v, "{v}: {s:?}");
        }
        let rounding = Span::new(1.0, 1.0 + 1e-15).padded(0.05);
        assert!(rounding.width() > 0.1);
        let tiny = Span::new(-1e-15, 1e-15).padded(0.05);
        assert!(tiny.width() < 1e-14, "a real tiny range is kept: {tiny:?}");
    }

    #[test]
    fn log_mapping_is_monotone_and_floors_small_values() {
        let axis = Axis {
            scale: Scale::Log10(Span::new(-16.0, 2.0)),
            p0: 400.0,
            p1: 20.0,
        };
        let mut previous = f64::INFINITY;
        let mut v = 1e-20;
        while v < 1e3 {
            let y = axis.map(v);
            assert!(y.is_finite());
            if v > LOG_FLOOR {
                assert!(
                    y < previous,
                    "strictly decreasing pixel y above the floor at {v}"
                );
            } else {
                assert_eq!(y, 400.0, "{v} sits at the floor");
            }
            previous = y;
            v *= 1.7;
        }
        assert_eq!(axis.map(0.0), 400.0);
        assert!((axis.map(1.0) - (400.0 - 380.0 * 16.0 / 18.0)).abs() < 1e-9);
        assert!((axis.map(100.0) - 20.0).abs() < 1e-9);
    }

    #[test]
    fn log_spans_cover_whole_decades() {
        assert_eq!(log_span([3e-10, 0.2]), Span::new(-11.0, 0.0));
        assert_eq!(log_span([1e-9, 4.5]), Span::new(-10.0, 1.0));
        assert_eq!(log_span([0.0, f64::NAN]), Span::new(-17.0, -15.0));
        assert_eq!(log_span([1.0]), Span::new(-1.0, 1.0));
        assert_eq!(log_span([]), Span::new(-1.0, 0.0));
    }

    #[test]
    fn decade_spans_are_the_fewest_whole_decades() {
        assert_eq!(decade_span([3.0, 450.0]), Span::new(0.0, 3.0));
        assert_eq!(decade_span([1.0, 1024.0]), Span::new(0.0, 4.0));
        assert_eq!(decade_span([1.0, 1000.0]), Span::new(0.0, 3.0));
        assert_eq!(decade_span([7e5, 1.2e7]), Span::new(5.0, 8.0));
        assert_eq!(decade_span([100.0]), Span::new(2.0, 3.0));
        assert_eq!(decade_span([0.0, -5.0, f64::NAN]), Span::new(0.0, 1.0));
    }
}
