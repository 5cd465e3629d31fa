//! The printed table: percentiles per row, p50 relative to raw iceoryx2 and to the floor.

use std::fmt::Write;

use super::Row;

/// The raw iceoryx2 row a row's p50 is compared with: the same wait strategy; a blocking
/// socket read (a Unix socket, or Zenoh's TCP link) is compared with iceoryx2's event
/// wait (both sleep in the kernel).
fn raw_counterpart<'a>(rows: &'a [Row], row: &Row) -> Option<&'a Row> {
    let wait = if row.wait == "blocking" {
        "event"
    } else {
        row.wait
    };
    rows.iter()
        .find(|r| r.transport == "iceoryx2-raw" && r.wait == wait)
}

fn ratio(a: u64, b: Option<u64>) -> String {
    match b {
        Some(b) if b > 0 => format!("{:.2}x", a as f64 / b as f64),
        _ => "-".into(),
    }
}

pub fn render(rows: &[Row]) -> String {
    let floor = rows
        .iter()
        .find(|r| r.transport == "shm-floor")
        .map(|r| r.p50_ns);
    let mut out = String::new();
    let _ = writeln!(
        out,
        "one-way latency (RTT/2) in ns\n{:<13} {:<16} {:>8} {:>9} {:>9} {:>9} {:>9} {:>10} {:>9} {:>9}",
        "transport", "wait", "samples", "p50", "p90", "p99", "p99.9", "max", "p50/raw", "p50/floor"
    );
    for r in rows {
        let raw = raw_counterpart(rows, r).map(|x| x.p50_ns);
        let _ = writeln!(
            out,
            "{:<13} {:<16} {:>8} {:>9} {:>9} {:>9} {:>9} {:>10} {:>9} {:>9}",
            r.transport,
            r.wait,
            r.samples,
            r.p50_ns,
            r.p90_ns,
            r.p99_ns,
            r.p999_ns,
            r.max_ns,
            ratio(r.p50_ns, raw),
            ratio(r.p50_ns, floor),
        );
    }
    let _ = writeln!(
        out,
        "p50/raw: against iceoryx2-raw with the same wait (uds and zenoh-raw blocking against iceoryx2-raw event)"
    );
    out
}
