//! The short per-vehicle table printed after a run.

use formation_runtime::record::Report;
use std::fmt::Write;
use std::path::Path;

/// One line per vehicle plus a verdict, e.g.
/// `v1  parent reference  terminal 2.1e-5  final 3.0e-9  cost 1.9421  ok`.
pub fn render(report: &Report, out_dir: &Path) -> String {
    let mut s = String::new();
    let width = report
        .vehicles
        .iter()
        .map(|v| v.id.len())
        .max()
        .unwrap_or(2)
        .max(7);
    let _ = writeln!(
        s,
        "{:<width$}  {:<10}  {:>11}  {:>11}  {:>10}  {:>9}",
        "vehicle", "parent", "terminal", "final", "cost", "verdict"
    );
    for v in &report.vehicles {
        let verdict = if v.terminal_error <= report.tolerance {
            "ok"
        } else {
            "MISSED"
        };
        let _ = writeln!(
            s,
            "{:<width$}  {:<10}  {:>11.3e}  {:>11.3e}  {:>10.4}  {:>9}",
            v.id, v.parent, v.terminal_error, v.final_error, v.cost, verdict
        );
    }
    let missed = report
        .vehicles
        .iter()
        .filter(|v| v.terminal_error > report.tolerance)
        .count();
    let _ = writeln!(
        s,
        "{} ({} law, {}): {} of {} vehicles within tolerance {:e} at tf -> {}",
        report.scenario,
        report.law,
        report.discretization,
        report.vehicles.len() - missed,
        report.vehicles.len(),
        report.tolerance,
        if report.passed { "PASSED" } else { "FAILED" }
    );
    let runtime = report.runtime.as_ref();
    let worst = runtime.and_then(|rt| rt.edges.iter().max_by_key(|e| e.p99_ns));
    if let (Some(rt), Some(worst)) = (runtime, worst) {
        let mut p50: Vec<u64> = rt.edges.iter().map(|e| e.p50_ns).collect();
        p50.sort_unstable();
        let misses: u64 = rt.edges.iter().map(|e| e.deadline_misses).sum();
        let _ = writeln!(
            s,
            "message age: median edge p50 {:.1} us; worst edge p99 {:.1} us ({} -> {}); deadline misses {misses} (edge-steps with no parent sample newer than 2 dt)",
            p50[p50.len() / 2] as f64 / 1e3,
            worst.p99_ns as f64 / 1e3,
            worst.parent,
            worst.child,
        );
    }
    let _ = write!(s, "outputs: {}", out_dir.display());
    s
}
