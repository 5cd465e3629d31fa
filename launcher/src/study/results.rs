//! A study's results: `study.csv` (one row per run per vehicle) and the summary table
//! (one row per combination).

use super::Study;
use formation_runtime::record::nearest_rank;
use std::io::{self, Write};

/// One vehicle of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleResult {
    pub id: String,
    pub terminal_error: f64,
    pub measured_terminal_error: f64,
    pub peak_twist: f64,
    pub saturated_s: f64,
    pub passed: bool,
}

/// One run: its combination (index into [`Study::combinations`]), its seed.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    pub combination: usize,
    pub seed: u64,
    /// Every vehicle within the tolerance at tf.
    pub passed: bool,
    pub vehicles: Vec<VehicleResult>,
}

impl RunResult {
    /// The largest terminal error of its vehicles.
    pub fn terminal_error(&self) -> f64 {
        self.vehicles
            .iter()
            .map(|v| v.terminal_error)
            .fold(0.0, f64::max)
    }

    /// The largest peak twist of its vehicles.
    pub fn peak_twist(&self) -> f64 {
        self.vehicles
            .iter()
            .map(|v| v.peak_twist)
            .fold(0.0, f64::max)
    }
}

/// Writes `study.csv`: `seed,law,<each varied key>,id,terminal_error,
/// measured_terminal_error,peak_twist,saturated_s,passed`, floats in the shortest form
/// that reads back to the same bits.
pub fn write_csv(study: &Study, results: &[RunResult], out: &mut impl Write) -> io::Result<()> {
    let keys: Vec<&str> = study.varies.iter().map(|v| v.key.as_str()).collect();
    let mut header = vec!["seed", "law"];
    header.extend(&keys);
    header.extend([
        "id",
        "terminal_error",
        "measured_terminal_error",
        "peak_twist",
        "saturated_s",
        "passed",
    ]);
    writeln!(out, "{}", header.join(","))?;
    for r in results {
        let c = &study.combinations[r.combination];
        for v in &r.vehicles {
            write!(out, "{},{}", r.seed, c.law.label())?;
            for value in &c.values {
                write!(out, ",{value}")?;
            }
            writeln!(
                out,
                ",{},{},{},{},{},{}",
                v.id,
                v.terminal_error,
                v.measured_terminal_error,
                v.peak_twist,
                v.saturated_s,
                v.passed
            )?;
        }
    }
    Ok(())
}

/// Per combination: its runs, the fraction passed, the terminal error's p50, p95 and
/// max over its runs (each run's largest over its vehicles), and the peak twist's p95.
pub fn summary_table(study: &Study, results: &[RunResult]) -> String {
    let keys: Vec<&str> = study.varies.iter().map(|v| v.key.as_str()).collect();
    let mut rows = vec![{
        let mut h = vec!["law".to_string()];
        h.extend(keys.iter().map(|k| k.to_string()));
        h.extend(
            [
                "runs",
                "passed",
                "error p50",
                "error p95",
                "error max",
                "peak twist p95",
            ]
            .map(String::from),
        );
        h
    }];
    for (i, c) in study.combinations.iter().enumerate() {
        let runs: Vec<&RunResult> = results.iter().filter(|r| r.combination == i).collect();
        let mut errors: Vec<f64> = runs.iter().map(|r| r.terminal_error()).collect();
        let mut peaks: Vec<f64> = runs.iter().map(|r| r.peak_twist()).collect();
        errors.sort_by(f64::total_cmp);
        peaks.sort_by(f64::total_cmp);
        let passed = runs.iter().filter(|r| r.passed).count();
        let mut row = vec![c.law.label()];
        row.extend(c.values.iter().cloned());
        row.extend([
            runs.len().to_string(),
            format!("{:.3}", passed as f64 / runs.len().max(1) as f64),
            format!("{:.3e}", nearest_rank(&errors, 0.5)),
            format!("{:.3e}", nearest_rank(&errors, 0.95)),
            format!("{:.3e}", errors.last().copied().unwrap_or(0.0)),
            format!("{:.4}", nearest_rank(&peaks, 0.95)),
        ]);
        rows.push(row);
    }
    let widths: Vec<usize> = (0..rows[0].len())
        .map(|c| rows.iter().map(|r| r[c].len()).max().unwrap_or(0))
        .collect();
    rows.iter()
        .map(|r| {
            r.iter()
                .zip(&widths)
                .map(|(cell, w)| format!("{cell:<w$}"))
                .collect::<Vec<_>>()
                .join("  ")
                .trim_end()
                .to_string()
        })
        .collect::<Vec<_>>()
        .join("\n")
}
