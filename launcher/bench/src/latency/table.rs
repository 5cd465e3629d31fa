//! The printed table: percentiles per row, p50 relative to raw iceoryx2 and to the floor.

use std::fmt::Write;

use super::Row;

/// The raw row a row's p50 is compared with: the same wait strategy; a blocking
/// socket read (a Unix socket, or Zenoh's TCP link) is compared with iceoryx2's event
/// wait (both sleep in the kernel); the paths across hosts with plain Zenoh.
fn raw_counterpart<'a>(rows: &'a [Row], row: &Row) -> Option<&'a Row> {
    if row.transport == "formation-zenoh" || row.transport == "gateway-floor" {
        return rows.iter().find(|r| r.transport == "zenoh-raw");
    }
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
        "one-way latency (RTT/2) in ns\n{:<15} {:<16} {:>8} {:>9} {:>9} {:>9} {:>9} {:>10} {:>9} {:>9}",
        "transport", "wait", "samples", "p50", "p90", "p99", "p99.9", "max", "p50/raw", "p50/floor"
    );
    for r in rows {
        let raw = raw_counterpart(rows, r).map(|x| x.p50_ns);
        let _ = writeln!(
            out,
            "{:<15} {:<16} {:>8} {:>9} {:>9} {:>9} {:>9} {:>10} {:>9} {:>9}",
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
        "p50/raw: against iceoryx2-raw with the same wait (uds and zenoh-raw blocking against iceoryx2-raw event; formation-zenoh and gateway-floor against zenoh-raw)"
    );
    render_se3(&mut out, rows);
    for r in rows.iter().filter(|r| r.cross_host.is_some()) {
        render_cross_host(&mut out, r);
    }
    for r in rows.iter().filter(|r| !r.cpu.is_empty()) {
        render_cpu(&mut out, r);
    }
    out
}

/// The SE(3) sample against the SE(2) one, per wait strategy measured for both.
fn render_se3(out: &mut String, rows: &[Row]) {
    for se3 in rows.iter().filter(|r| r.transport == "formation-se3") {
        let Some(se2) = rows
            .iter()
            .find(|r| r.transport == "formation" && r.wait == se3.wait)
        else {
            continue;
        };
        let bytes = |r: &Row| r.sample_bytes.map_or("-".into(), |b| b.to_string());
        let _ = writeln!(
            out,
            "formation-se3/{}: {}-byte SE(3) samples against {}-byte SE(2): p50 {} vs {} ns ({}), p99 {} vs {} ns ({})",
            se3.wait,
            bytes(se3),
            bytes(se2),
            se3.p50_ns,
            se2.p50_ns,
            ratio(se3.p50_ns, Some(se2.p50_ns)),
            se3.p99_ns,
            se2.p99_ns,
            ratio(se3.p99_ns, Some(se2.p99_ns)),
        );
    }
}

fn render_cross_host(out: &mut String, r: &Row) {
    let Some(c) = &r.cross_host else { return };
    let _ = writeln!(
        out,
        "{}: p50 {} ns = zenoh-raw {} ns + {} ns ({:.1} local event hops of {} ns); bound zenoh-raw + 2 x formation event = {} ns: {}",
        r.transport,
        c.p50_ns,
        c.zenoh_raw_p50_ns,
        c.over_zenoh_raw_ns,
        c.over_zenoh_raw_in_event_hops,
        c.event_hop_p50_ns,
        c.bound_p50_ns,
        if c.met {
            "met".to_string()
        } else {
            format!("missed by {} ns", c.p50_ns as i64 - c.bound_p50_ns as i64)
        }
    );
    if let Some(floor) = c.gateway_floor_p50_ns {
        let _ = writeln!(
            out,
            "{}: gateway-floor (the same path, relays that only move the bytes) p50 {} ns = zenoh-raw + {} ns; {} is {} ns over it ({:.2}x)",
            r.transport,
            floor,
            floor as i64 - c.zenoh_raw_p50_ns as i64,
            r.transport,
            c.p50_ns as i64 - floor as i64,
            c.p50_ns as f64 / floor.max(1) as f64
        );
    }
}

fn render_cpu(out: &mut String, r: &Row) {
    let parts: Vec<String> = r
        .cpu
        .iter()
        .map(|p| {
            format!(
                "{} {:.1} us ({:.1} wake-ups)",
                p.process,
                p.cpu_per_round_trip_ns / 1e3,
                p.wakeups_per_round_trip
            )
        })
        .collect();
    let total: f64 = r.cpu.iter().map(|p| p.cpu_per_round_trip_ns).sum();
    let _ = writeln!(
        out,
        "{} CPU per round trip: {}; together {:.1} us, against a mean round trip of {:.1} us (p50 {:.1} us)",
        r.transport,
        parts.join(", "),
        total / 1e3,
        2.0 * r.mean_ns as f64 / 1e3,
        2.0 * r.p50_ns as f64 / 1e3
    );
}
