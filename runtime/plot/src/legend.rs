//! The legend box: a swatch and a label per entry, at most [`MAX_AGENTS`] agents then "... and N more".

use super::palette;
use super::svg::{Style, Svg, TextStyle, text_width, truncate};
use formation_core::scenario::Scenario;
use formation_lie::LieGroup;

/// Agents (reference and vehicles) listed by name before the rest are summarised.
pub const MAX_AGENTS: usize = 12;
/// Labels are cut to this many characters.
const MAX_LABEL: usize = 22;

const SIZE: f64 = 12.0;
const ROW: f64 = 19.0;
const SWATCH: f64 = 26.0;
const PAD: f64 = 9.0;

/// What is drawn next to a label.
#[derive(Debug, Clone, PartialEq)]
pub enum Swatch {
    /// A line in a color, optionally dashed.
    Line {
        color: String,
        dash: Option<&'static str>,
    },
    /// A heading triangle on a thin tree edge (the formation at t0 / tf).
    Formation { filled: bool },
    /// A small circle (a target value).
    Dot,
    /// A thin dashed vertical line (a time marker such as tf).
    Marker,
    /// Nothing (the "... and N more" line).
    None,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    pub label: String,
    pub swatch: Swatch,
    /// Whether the label uses the `_{..}` markup (not for vehicle ids).
    pub markup: bool,
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct Legend {
    pub entries: Vec<Entry>,
}

impl Legend {
    /// The reference (if `reference`) and the vehicles, each in its color, at most
    /// [`MAX_AGENTS`] of them, then "... and N more".
    pub fn agents<G: LieGroup>(scenario: &Scenario<G>, reference: bool) -> Self {
        let mut legend = Legend::default();
        let n = scenario.vehicles.len() + usize::from(reference);
        let shown = if n > MAX_AGENTS { MAX_AGENTS - 1 } else { n };
        if reference {
            legend.push(
                "reference",
                Swatch::Line {
                    color: palette::REFERENCE.to_string(),
                    dash: Some(palette::REFERENCE_DASH),
                },
            );
        }
        let vehicles = shown - usize::from(reference);
        for (k, v) in scenario.vehicles.iter().enumerate().take(vehicles) {
            let swatch = Swatch::Line {
                color: palette::vehicle(k),
                dash: None,
            };
            legend.entries.push(Entry {
                label: truncate(&v.id, MAX_LABEL),
                swatch,
                markup: false,
            });
        }
        if n > shown {
            legend.push(&format!("\u{2026} and {} more", n - shown), Swatch::None);
        }
        legend
    }

    pub fn push(&mut self, label: &str, swatch: Swatch) {
        self.entries.push(Entry {
            label: truncate(label, MAX_LABEL),
            swatch,
            markup: true,
        });
    }

    /// As [`Legend::push`], without cutting the label (captions written by the
    /// program, not names from a scenario).
    pub fn push_whole(&mut self, label: &str, swatch: Swatch) {
        self.entries.push(Entry {
            label: label.to_string(),
            swatch,
            markup: true,
        });
    }

    /// Width and height of the box in px.
    pub fn size(&self) -> (f64, f64) {
        let widest = self
            .entries
            .iter()
            .map(|e| text_width(&e.label, SIZE))
            .fold(0.0, f64::max);
        (
            2.0 * PAD + SWATCH + 8.0 + widest,
            2.0 * PAD + ROW * self.entries.len() as f64 - 4.0,
        )
    }

    /// Draws the box with its top-left corner at (x, y).
    pub fn draw(&self, svg: &mut Svg, x: f64, y: f64) {
        if self.entries.is_empty() {
            return;
        }
        let (w, h) = self.size();
        let frame = Style::stroke("#bbb", 1.0).with_fill("#fff").opacity(0.92);
        svg.rect(x, y, w, h, frame);
        for (i, e) in self.entries.iter().enumerate() {
            let cy = y + PAD + ROW * i as f64 + 0.5 * (ROW - 4.0);
            let (x0, x1) = (x + PAD, x + PAD + SWATCH);
            match &e.swatch {
                Swatch::Line { color, dash } => {
                    let mut s = Style::stroke(color, 2.0);
                    if let Some(d) = dash {
                        s = s.dash(d);
                    }
                    svg.line(x0, cy, x1, cy, s);
                }
                Swatch::Formation { filled } => {
                    // As the tree edges of plane.svg: dashed grey at t0, solid dark at tf.
                    let edge = if *filled {
                        Style::stroke("#444", 0.9)
                    } else {
                        Style::stroke("#9a9a9a", 0.9).dash("4 3")
                    };
                    svg.line(x0, cy, x1, cy, edge);
                    let c = 0.5 * (x0 + x1);
                    let tri = [(c + 7.0, cy), (c - 5.0, cy - 4.5), (c - 5.0, cy + 4.5)];
                    let fill = if *filled { "#555" } else { "#fff" };
                    svg.polygon(&tri, Style::stroke("#555", 1.2).with_fill(fill));
                }
                Swatch::Dot => {
                    let c = 0.5 * (x0 + x1);
                    svg.circle(c, cy, 3.5, Style::stroke("#555", 1.2).with_fill("#fff"));
                }
                Swatch::Marker => {
                    let c = 0.5 * (x0 + x1);
                    svg.line(
                        c,
                        cy - 7.0,
                        c,
                        cy + 7.0,
                        Style::stroke("#777", 1.0).dash("4 3"),
                    );
                }
                Swatch::None => {}
            }
            let style = TextStyle::new(SIZE);
            let style = if e.swatch == Swatch::None {
                style.color("#666")
            } else {
                style
            };
            let style = if e.markup { style } else { style.literal() };
            svg.text(x1 + 8.0, cy + 0.35 * SIZE, &e.label, style);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixture;

    #[test]
    fn few_agents_are_all_listed() {
        let s = fixture::scenario(2, 10, 20);
        let legend = Legend::agents(&s, true);
        let labels: Vec<_> = legend.entries.iter().map(|e| e.label.as_str()).collect();
        assert_eq!(labels, ["reference", "follower 1", "follower 2"]);
    }

    #[test]
    fn many_agents_are_summarised() {
        let s = fixture::scenario(1024, 2, 4);
        let with_ref = Legend::agents(&s, true);
        assert_eq!(with_ref.entries.len(), MAX_AGENTS);
        assert_eq!(
            with_ref.entries[MAX_AGENTS - 1].label,
            "\u{2026} and 1014 more"
        );
        let without = Legend::agents(&s, false);
        assert_eq!(without.entries[0].label, "follower 1");
        assert_eq!(
            without.entries[MAX_AGENTS - 1].label,
            "\u{2026} and 1013 more"
        );
        let twelve = Legend::agents(&fixture::scenario(11, 2, 4), true);
        assert_eq!(
            twelve.entries.len(),
            12,
            "exactly MAX_AGENTS agents need no summary"
        );
        assert!(twelve.entries.iter().all(|e| e.swatch != Swatch::None));
    }

    #[test]
    fn long_labels_are_cut() {
        let mut legend = Legend::default();
        legend.push(&"x".repeat(100), Swatch::Dot);
        assert_eq!(legend.entries[0].label.chars().count(), MAX_LABEL);
        assert!(legend.size().0 < 250.0);
    }
}
