//! `study.svg`: each combination's terminal error (every run's largest over its
//! vehicles) against the first varied key, one line per law (and per value of the
//! other varied keys) through the medians, the p5-p95 band shaded, log scale.

use super::Study;
use super::results::RunResult;
use formation_runtime::record::nearest_rank;
use formation_runtime::record::plot::{Chart, Corner, Series};

/// `(x, median, p5, p95)` of one combination.
type Point = (f64, f64, f64, f64);

/// The figure, or `None` when the study varies no key or its first key's values are
/// not all numbers.
pub(super) fn svg(study: &Study, results: &[RunResult]) -> Option<String> {
    let first = study.varies.first()?;
    let xs = first.numbers()?;
    let log_x = xs.iter().all(|&x| x > 0.0);
    // A line per law and per value of the keys after the first.
    let mut lines: Vec<(String, Vec<Point>)> = Vec::new();
    for (i, c) in study.combinations.iter().enumerate() {
        let x_index = first.values.iter().position(|(v, _)| *v == c.values[0])?;
        let mut label = c.law.label();
        for (vary, value) in study.varies.iter().zip(&c.values).skip(1) {
            label.push_str(&format!(", {}={value}", vary.key));
        }
        let mut errors: Vec<f64> = results
            .iter()
            .filter(|r| r.combination == i)
            .map(RunResult::terminal_error)
            .collect();
        errors.sort_by(f64::total_cmp);
        let point = (
            xs[x_index],
            nearest_rank(&errors, 0.5),
            nearest_rank(&errors, 0.05),
            nearest_rank(&errors, 0.95),
        );
        match lines.iter_mut().find(|(l, _)| *l == label) {
            Some((_, points)) => points.push(point),
            None => lines.push((label, vec![point])),
        }
    }
    let seeds = study.seeds.end - study.seeds.start;
    let series = lines
        .into_iter()
        .map(|(label, mut points)| {
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            Series::measured(
                format!("{label} (median, p5-p95 shaded)"),
                points.iter().map(|p| (p.0, p.1)).collect(),
                false,
            )
            .with_band(points.iter().map(|p| (p.0, p.2, p.3)).collect())
        })
        .collect();
    Some(
        Chart {
            title: format!(
                "Terminal error at tf against {} ({seeds} seed{} per point)",
                first.key,
                if seeds == 1 { "" } else { "s" }
            ),
            x_label: first.key.clone(),
            y_label: "terminal error at tf (largest of the vehicles)".into(),
            log_x,
            log_y: true,
            series,
            legend: Corner::BottomRight,
        }
        .svg(),
    )
}
