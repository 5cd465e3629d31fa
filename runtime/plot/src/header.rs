//! The title block shared by every figure: the scenario name and a one-line summary of the run.

use super::svg::{Svg, TextStyle, text_width};
use super::ticks::short;
use formation_core::scenario::Scenario;
use formation_lie::LieGroup;

/// Height of the title block (px).
pub const HEIGHT: f64 = 64.0;
const TITLE: f64 = 18.0;
const SUBTITLE: f64 = 12.5;

/// "law switching (zoh), alpha = 0.6, t_f = 5, dt = 0.01, 2 vehicles", then `what`.
pub fn summary<G: LieGroup>(scenario: &Scenario<G>, what: &str) -> String {
    let law = scenario.law;
    let n = scenario.vehicles.len();
    let plural = if n == 1 { "" } else { "s" };
    format!(
        "{what} \u{b7} law {} ({}), \u{3b1} = {} \u{b7} t_{{f}} = {}, dt = {} \u{b7} {n} vehicle{plural}",
        law.kind.name(),
        law.discretization.name(),
        short(law.alpha),
        short(scenario.tf),
        short(scenario.dt),
    )
}

/// Width the title block needs (px).
pub fn width(title: &str, subtitle: &str) -> f64 {
    text_width(title, TITLE).max(text_width(subtitle, SUBTITLE)) + 40.0
}

/// Draws the title and subtitle from the left edge `x`.
pub fn draw(svg: &mut Svg, x: f64, title: &str, subtitle: &str) {
    self::title(svg, x, title);
    svg.text(x, 50.0, subtitle, TextStyle::new(SUBTITLE).color("#555"));
}

/// Draws the title alone (a figure without a subtitle) from the left edge `x`.
pub fn title(svg: &mut Svg, x: f64, title: &str) {
    svg.text(x, 30.0, title, TextStyle::new(TITLE).bold().literal());
}

/// Width the title alone needs (px).
pub fn title_width(title: &str) -> f64 {
    text_width(title, TITLE) + 40.0
}
