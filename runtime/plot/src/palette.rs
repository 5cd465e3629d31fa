//! Colors and line weights: the same vehicle has the same color in every figure.

/// The reference trajectory is drawn black and dashed.
pub const REFERENCE: &str = "#000000";
pub const REFERENCE_DASH: &str = "7 4";

/// Tableau 10 without its grey (kept for edges) for the first vehicles.
const BASE: [&str; 9] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#bcbd22",
    "#17becf",
];

/// The color of vehicle `k` (index into `scenario.vehicles`): the base palette, then
/// hues spread by the golden angle with alternating lightness.
pub fn vehicle(k: usize) -> String {
    if let Some(c) = BASE.get(k) {
        return (*c).to_string();
    }
    let i = k - BASE.len();
    let hue = (i as f64 * 137.507_764_050_037_85 + 15.0) % 360.0;
    let lightness = [0.42, 0.55, 0.34][i % 3];
    hsl_hex(hue, 0.68, lightness)
}

/// The color of trajectory agent `agent` (0 the reference, k + 1 vehicle k).
pub fn agent(agent: usize) -> String {
    match agent {
        0 => REFERENCE.to_string(),
        a => vehicle(a - 1),
    }
}

/// Line width for one of `lines` lines in a panel: thinner as there are more.
pub fn line_width(lines: usize) -> f64 {
    match lines {
        0..=13 => 1.6,
        14..=65 => 1.1,
        66..=257 => 0.7,
        _ => 0.45,
    }
}

/// Opacity of a vehicle line, lower when many overlap.
pub fn line_opacity(lines: usize) -> f64 {
    if lines > 65 { 0.75 } else { 1.0 }
}

fn hsl_hex(hue: f64, s: f64, l: f64) -> String {
    let c = (1.0 - (2.0 * l - 1.0).abs()) * s;
    let h = hue / 60.0;
    let x = c * (1.0 - (h % 2.0 - 1.0).abs());
    let (r, g, b) = match h as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = l - 0.5 * c;
    let byte = |v: f64| ((v + m).clamp(0.0, 1.0) * 255.0).round() as u8;
    format!("#{:02x}{:02x}{:02x}", byte(r), byte(g), byte(b))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colors_are_hex_and_distinct_for_neighbours() {
        let colors: Vec<String> = (0..1024).map(vehicle).collect();
        for c in &colors {
            assert!(c.len() == 7 && c.starts_with('#'), "{c}");
            assert!(c[1..].chars().all(|ch| ch.is_ascii_hexdigit()), "{c}");
            assert_ne!(c, REFERENCE);
        }
        for w in colors.windows(2) {
            assert_ne!(w[0], w[1]);
        }
        assert_eq!(vehicle(0), "#1f77b4");
        assert_eq!(hsl_hex(0.0, 1.0, 0.5), "#ff0000");
        assert_eq!(hsl_hex(240.0, 1.0, 0.5), "#0000ff");
    }

    #[test]
    fn lines_thin_out_with_their_number() {
        assert!(line_width(3) > line_width(50));
        assert!(line_width(50) > line_width(200));
        assert!(line_width(200) > line_width(1025));
    }
}
