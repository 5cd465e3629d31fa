//! A minimal SVG writer: escaped text, compact deterministic numbers and the few elements the plots use.
//!
//! Every number goes through [`push_num`], so the output never holds `NaN`, `inf` or `-0`
//! and the same figure always gives the same bytes. Text may carry a tiny markup:
//! `_{..}` for a subscript and `^{..}` for a superscript (drawn with `tspan`s and `dy`,
//! which every renderer supports).

use std::fmt::Write;

/// The font stack of every figure.
pub const FONT: &str = "DejaVu Sans, Helvetica, Arial, sans-serif";

/// Pixel coordinates are clamped to this magnitude so that a wild data value still
/// gives a finite, parseable number.
const COORD_LIMIT: f64 = 1e6;

/// Appends `v` with at most `decimals` decimals, trailing zeros removed, never `-0`,
/// non-finite values written as `0`.
pub fn push_num(out: &mut String, v: f64, decimals: usize) {
    let v = if v.is_finite() {
        v.clamp(-COORD_LIMIT, COORD_LIMIT)
    } else {
        0.0
    };
    let start = out.len();
    let _ = write!(out, "{v:.decimals$}");
    if out[start..].contains('.') {
        let trimmed = out[start..]
            .trim_end_matches('0')
            .trim_end_matches('.')
            .len();
        out.truncate(start + trimmed);
    }
    if &out[start..] == "-0" {
        out.truncate(start);
        out.push('0');
    }
}

/// [`push_num`] with two decimals, as a new string.
#[cfg(test)]
fn num(v: f64) -> String {
    let mut s = String::new();
    push_num(&mut s, v, 2);
    s
}

/// Escapes the five XML special characters.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c if (c as u32) < 0x20 && c != '\t' && c != '\n' => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

/// The text with the markup removed (what is shown).
#[cfg(test)]
fn plain(text: &str) -> String {
    segments(text).into_iter().map(|(s, _)| s).collect()
}

/// A rough width of `text` at `size` px in the font stack (DejaVu Sans averages ~0.6 em).
pub fn text_width(text: &str, size: f64) -> f64 {
    let mut w = 0.0;
    for (s, shift) in segments(text) {
        let scale = if shift == Shift::None {
            1.0
        } else {
            SCRIPT_SCALE
        };
        w += s.chars().count() as f64 * 0.6 * size * scale;
    }
    w
}

/// Shortens `text` (plain, no markup) to at most `max_chars` characters with an ellipsis.
pub fn truncate(text: &str, max_chars: usize) -> String {
    if text.chars().count() <= max_chars {
        return text.to_string();
    }
    let mut s: String = text.chars().take(max_chars.saturating_sub(1)).collect();
    s.push('\u{2026}');
    s
}

const SCRIPT_SCALE: f64 = 0.72;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Shift {
    None,
    Sub,
    Sup,
}

/// Splits the markup into runs of text with their vertical shift.
fn segments(text: &str) -> Vec<(String, Shift)> {
    let mut out = Vec::new();
    let mut rest = text;
    while !rest.is_empty() {
        let next = [rest.find("_{"), rest.find("^{")]
            .into_iter()
            .flatten()
            .min();
        let Some(at) = next else {
            out.push((rest.to_string(), Shift::None));
            break;
        };
        let Some(close) = rest[at..].find('}') else {
            out.push((rest.to_string(), Shift::None));
            break;
        };
        if at > 0 {
            out.push((rest[..at].to_string(), Shift::None));
        }
        let shift = if rest[at..].starts_with('_') {
            Shift::Sub
        } else {
            Shift::Sup
        };
        out.push((rest[at + 2..at + close].to_string(), shift));
        rest = &rest[at + close + 1..];
    }
    out
}

/// Horizontal anchoring of a text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Anchor {
    Start,
    Middle,
    End,
}

/// How a text is drawn.
#[derive(Debug, Clone, Copy)]
pub struct TextStyle {
    pub size: f64,
    pub anchor: Anchor,
    pub bold: bool,
    pub color: &'static str,
    /// Rotated by -90 degrees about its anchor (for vertical axis labels).
    pub vertical: bool,
    /// Whether `_{..}` / `^{..}` are read as markup (false for names from the scenario).
    pub markup: bool,
}

impl TextStyle {
    pub fn new(size: f64) -> Self {
        TextStyle {
            size,
            anchor: Anchor::Start,
            bold: false,
            color: "#222",
            vertical: false,
            markup: true,
        }
    }
    /// Shown as written, without markup.
    pub fn literal(self) -> Self {
        TextStyle {
            markup: false,
            ..self
        }
    }
    pub fn anchor(self, anchor: Anchor) -> Self {
        TextStyle { anchor, ..self }
    }
    pub fn bold(self) -> Self {
        TextStyle { bold: true, ..self }
    }
    pub fn color(self, color: &'static str) -> Self {
        TextStyle { color, ..self }
    }
    pub fn vertical(self) -> Self {
        TextStyle {
            vertical: true,
            ..self
        }
    }
}

/// Presentation attributes of a shape or a group; `None` leaves the attribute out
/// (inherited from the enclosing group).
#[derive(Debug, Clone, Copy, Default)]
pub struct Style<'a> {
    pub stroke: Option<&'a str>,
    pub width: Option<f64>,
    pub dash: Option<&'a str>,
    pub fill: Option<&'a str>,
    pub opacity: Option<f64>,
    pub class: Option<&'a str>,
}

impl<'a> Style<'a> {
    /// A stroke without fill.
    pub fn stroke(color: &'a str, width: f64) -> Self {
        Style {
            stroke: Some(color),
            width: Some(width),
            fill: Some("none"),
            ..Style::default()
        }
    }
    /// A fill without stroke.
    pub fn fill(color: &'a str) -> Self {
        Style {
            fill: Some(color),
            ..Style::default()
        }
    }
    pub fn dash(self, dash: &'a str) -> Self {
        Style {
            dash: Some(dash),
            ..self
        }
    }
    pub fn with_fill(self, fill: &'a str) -> Self {
        Style {
            fill: Some(fill),
            ..self
        }
    }
    pub fn opacity(self, opacity: f64) -> Self {
        Style {
            opacity: Some(opacity),
            ..self
        }
    }
    pub fn class(self, class: &'a str) -> Self {
        Style {
            class: Some(class),
            ..self
        }
    }

    fn write(&self, out: &mut String) {
        if let Some(c) = self.class {
            let _ = write!(out, " class=\"{}\"", escape(c));
        }
        if let Some(c) = self.stroke {
            let _ = write!(out, " stroke=\"{}\"", escape(c));
        }
        if let Some(w) = self.width {
            out.push_str(" stroke-width=\"");
            push_num(out, w, 2);
            out.push('"');
        }
        if let Some(d) = self.dash {
            let _ = write!(out, " stroke-dasharray=\"{}\"", escape(d));
        }
        if let Some(f) = self.fill {
            let _ = write!(out, " fill=\"{}\"", escape(f));
        }
        if let Some(o) = self.opacity {
            out.push_str(" opacity=\"");
            push_num(out, o.clamp(0.0, 1.0), 2);
            out.push('"');
        }
    }
}

/// An SVG document being written.
#[derive(Debug)]
pub struct Svg {
    out: String,
    open_groups: usize,
    clips: usize,
}

impl Svg {
    /// A `width` x `height` px document on a white background, titled `title`.
    pub fn new(width: f64, height: f64, title: &str) -> Self {
        let mut out = String::with_capacity(1 << 16);
        out.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
        out.push_str("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"");
        push_num(&mut out, width, 0);
        out.push_str("\" height=\"");
        push_num(&mut out, height, 0);
        out.push_str("\" viewBox=\"0 0 ");
        push_num(&mut out, width, 0);
        out.push(' ');
        push_num(&mut out, height, 0);
        let _ = writeln!(
            out,
            "\" font-family=\"{FONT}\" stroke-linejoin=\"round\" stroke-linecap=\"round\">"
        );
        let _ = writeln!(out, "<title>{}</title>", escape(title));
        out.push_str("<rect width=\"100%\" height=\"100%\" fill=\"#fff\"/>\n");
        Svg {
            out,
            open_groups: 0,
            clips: 0,
        }
    }

    /// Opens a `<g>` whose attributes its children inherit.
    pub fn group(&mut self, style: Style) {
        self.out.push_str("<g");
        style.write(&mut self.out);
        self.out.push_str(">\n");
        self.open_groups += 1;
    }

    /// Opens a `<g>` clipped to the rectangle (closed by [`Svg::end`]).
    pub fn clipped(&mut self, x: f64, y: f64, w: f64, h: f64) {
        self.clips += 1;
        let id = self.clips;
        let _ = write!(self.out, "<clipPath id=\"c{id}\"><rect");
        self.rect_attrs(x, y, w, h);
        let _ = writeln!(self.out, "/></clipPath>\n<g clip-path=\"url(#c{id})\">");
        self.open_groups += 1;
    }

    /// Closes the innermost open group.
    pub fn end(&mut self) {
        if self.open_groups > 0 {
            self.out.push_str("</g>\n");
            self.open_groups -= 1;
        }
    }

    pub fn line(&mut self, x1: f64, y1: f64, x2: f64, y2: f64, style: Style) {
        self.out.push_str("<line x1=\"");
        push_num(&mut self.out, x1, 2);
        self.out.push_str("\" y1=\"");
        push_num(&mut self.out, y1, 2);
        self.out.push_str("\" x2=\"");
        push_num(&mut self.out, x2, 2);
        self.out.push_str("\" y2=\"");
        push_num(&mut self.out, y2, 2);
        self.out.push('"');
        style.write(&mut self.out);
        self.out.push_str("/>\n");
    }

    /// A polyline through `points` (pixel coordinates, one decimal); nothing for fewer than one point.
    pub fn polyline(&mut self, points: &[(f64, f64)], style: Style) {
        if points.is_empty() {
            return;
        }
        self.out.push_str("<polyline");
        style.write(&mut self.out);
        self.out.push_str(" points=\"");
        self.push_points(points);
        self.out.push_str("\"/>\n");
    }

    /// A closed polygon (markers).
    pub fn polygon(&mut self, points: &[(f64, f64)], style: Style) {
        if points.is_empty() {
            return;
        }
        self.out.push_str("<polygon");
        style.write(&mut self.out);
        self.out.push_str(" points=\"");
        self.push_points(points);
        self.out.push_str("\"/>\n");
    }

    pub fn circle(&mut self, cx: f64, cy: f64, r: f64, style: Style) {
        self.out.push_str("<circle cx=\"");
        push_num(&mut self.out, cx, 2);
        self.out.push_str("\" cy=\"");
        push_num(&mut self.out, cy, 2);
        self.out.push_str("\" r=\"");
        push_num(&mut self.out, r, 2);
        self.out.push('"');
        style.write(&mut self.out);
        self.out.push_str("/>\n");
    }

    pub fn rect(&mut self, x: f64, y: f64, w: f64, h: f64, style: Style) {
        self.out.push_str("<rect");
        self.rect_attrs(x, y, w, h);
        style.write(&mut self.out);
        self.out.push_str("/>\n");
    }

    /// A text at (x, y) (the baseline), with the `_{..}` / `^{..}` markup.
    pub fn text(&mut self, x: f64, y: f64, text: &str, style: TextStyle) {
        let out = &mut self.out;
        out.push_str("<text x=\"");
        push_num(out, x, 2);
        out.push_str("\" y=\"");
        push_num(out, y, 2);
        out.push_str("\" font-size=\"");
        push_num(out, style.size, 1);
        out.push('"');
        match style.anchor {
            Anchor::Start => {}
            Anchor::Middle => out.push_str(" text-anchor=\"middle\""),
            Anchor::End => out.push_str(" text-anchor=\"end\""),
        }
        if style.bold {
            out.push_str(" font-weight=\"bold\"");
        }
        if style.color != "#222" {
            let _ = write!(out, " fill=\"{}\"", escape(style.color));
        }
        if style.vertical {
            out.push_str(" transform=\"rotate(-90 ");
            push_num(out, x, 2);
            out.push(' ');
            push_num(out, y, 2);
            out.push_str(")\"");
        }
        let runs = if style.markup {
            segments(text)
        } else {
            vec![(text.to_string(), Shift::None)]
        };
        if runs.len() > 1 {
            // Some renderers (librsvg) drop spaces at tspan boundaries otherwise.
            out.push_str(" xml:space=\"preserve\"");
        }
        out.push('>');
        let mut raised = 0.0;
        for (s, shift) in runs {
            let target = match shift {
                Shift::None => 0.0,
                Shift::Sub => 0.25 * style.size,
                Shift::Sup => -0.4 * style.size,
            };
            if shift == Shift::None && raised == 0.0 {
                out.push_str(&escape(&s));
                continue;
            }
            out.push_str("<tspan dy=\"");
            push_num(out, target - raised, 2);
            out.push('"');
            if shift != Shift::None {
                out.push_str(" font-size=\"");
                push_num(out, style.size * SCRIPT_SCALE, 1);
                out.push('"');
            }
            out.push('>');
            out.push_str(&escape(&s));
            out.push_str("</tspan>");
            raised = target;
        }
        out.push_str("</text>\n");
    }

    /// Closes every open group and the document.
    pub fn finish(mut self) -> String {
        while self.open_groups > 0 {
            self.end();
        }
        self.out.push_str("</svg>\n");
        self.out
    }

    fn rect_attrs(&mut self, x: f64, y: f64, w: f64, h: f64) {
        self.out.push_str(" x=\"");
        push_num(&mut self.out, x, 2);
        self.out.push_str("\" y=\"");
        push_num(&mut self.out, y, 2);
        self.out.push_str("\" width=\"");
        push_num(&mut self.out, w.max(0.0), 2);
        self.out.push_str("\" height=\"");
        push_num(&mut self.out, h.max(0.0), 2);
        self.out.push('"');
    }

    fn push_points(&mut self, points: &[(f64, f64)]) {
        for (i, &(x, y)) in points.iter().enumerate() {
            if i > 0 {
                self.out.push(' ');
            }
            push_num(&mut self.out, x, 1);
            self.out.push(',');
            push_num(&mut self.out, y, 1);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_compact_finite_and_never_negative_zero() {
        assert_eq!(num(1.0), "1");
        assert_eq!(num(1.25), "1.25");
        assert_eq!(num(1.256), "1.26");
        assert_eq!(num(-0.001), "0");
        assert_eq!(num(-0.0), "0");
        assert_eq!(num(f64::NAN), "0");
        assert_eq!(num(f64::INFINITY), "0");
        assert_eq!(num(1e300), "1000000");
        assert_eq!(num(120.0), "120");
    }

    #[test]
    fn text_is_escaped_and_markup_becomes_tspans() {
        let mut svg = Svg::new(10.0, 10.0, "a & b");
        svg.text(1.0, 2.0, "<v_{x}> & \"q\"^{2}", TextStyle::new(10.0));
        let s = svg.finish();
        assert!(s.contains("<title>a &amp; b</title>"));
        assert!(s.contains("&lt;v<tspan dy=\"2.5\" font-size=\"7.2\">x</tspan>"));
        assert!(s.contains("<tspan dy=\"-2.5\">&gt; &amp; &quot;q&quot;</tspan>"));
        assert!(s.contains("xml:space=\"preserve\">&lt;v<tspan"));
        assert!(s.contains("<tspan dy=\"-4\" font-size=\"7.2\">2</tspan>"));
        assert_eq!(plain("v_{x} 10^{-3}"), "vx 10-3");
        assert!(!s.contains("NaN"));
    }

    #[test]
    fn literal_text_keeps_its_braces() {
        let mut svg = Svg::new(10.0, 10.0, "t");
        svg.text(0.0, 0.0, "id_{x}", TextStyle::new(10.0).literal());
        assert!(svg.finish().contains(">id_{x}</text>"));
    }

    #[test]
    fn unterminated_markup_is_kept_verbatim() {
        assert_eq!(plain("a_{b"), "a_{b");
        assert_eq!(plain("_{}"), "");
    }

    #[test]
    fn truncation_keeps_short_text_and_marks_cuts() {
        assert_eq!(truncate("abc", 3), "abc");
        assert_eq!(truncate("abcdef", 4), "abc\u{2026}");
    }

    #[test]
    fn finish_closes_open_groups() {
        let mut svg = Svg::new(10.0, 10.0, "t");
        svg.group(Style::stroke("#000", 1.0));
        svg.clipped(0.0, 0.0, 5.0, 5.0);
        let s = svg.finish();
        assert_eq!(s.matches("<g").count(), s.matches("</g>").count());
        assert!(s.ends_with("</svg>\n"));
    }
}
