//! `formation bench latency --quick --json` measures every row with sane percentiles.
//! No timing assertions: only that each row exists and its percentiles are ordered.

mod common;

use std::process::Command;

use common::TestDir;

#[test]
fn quick_bench_writes_every_row() {
    let dir = TestDir::new("bench-latency");
    let json = dir.path("latency.json");
    let out = Command::new(env!("CARGO_BIN_EXE_formation"))
        .args(["bench", "latency", "--quick", "--json"])
        .arg(&json)
        .output()
        .expect("run formation");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "bench failed: {stderr}");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("p50/floor"), "no table printed: {stdout}");
    let text = std::fs::read_to_string(&json).expect("json written");
    let rows: serde_json::Value = serde_json::from_str(&text).expect("valid json");
    let rows = rows.as_array().expect("an array of rows");
    let expected = [
        ("shm-floor", "busy"),
        ("iceoryx2-raw", "busy"),
        ("formation", "busy"),
        ("formation-se3", "busy"),
        ("iceoryx2-raw", "event"),
        ("formation", "event"),
        ("formation-se3", "event"),
        ("iceoryx2-raw", "spin-then-block"),
        ("formation", "spin-then-block"),
        ("uds", "busy"),
        ("uds", "blocking"),
        ("zenoh-raw", "blocking"),
        ("formation-zenoh", "event"),
        ("gateway-floor", "event"),
    ];
    assert_eq!(rows.len(), expected.len());
    for (transport, wait) in expected {
        let row = rows
            .iter()
            .find(|r| r["transport"] == transport && r["wait"] == wait)
            .unwrap_or_else(|| panic!("row {transport}/{wait} missing"));
        assert_eq!(row["samples"], 2000, "{transport}/{wait}");
        let p: Vec<u64> = ["p50_ns", "p90_ns", "p99_ns", "p999_ns", "max_ns"]
            .iter()
            .map(|k| {
                row[k]
                    .as_u64()
                    .unwrap_or_else(|| panic!("{transport}/{wait}: {k}"))
            })
            .collect();
        assert!(p[0] > 0, "{transport}/{wait}: p50 is 0");
        assert!(
            p.windows(2).all(|w| w[0] <= w[1]),
            "{transport}/{wait}: unordered {p:?}"
        );
    }
    // The rows that cross hosts: each process's CPU per round trip, and the
    // cross-host row against its bound (fields, not timings).
    for (transport, processes) in [
        ("zenoh-raw", &["ping", "pong"][..]),
        (
            "formation-zenoh",
            &["ping", "gateway-h0", "gateway-h1", "pong"][..],
        ),
        (
            "gateway-floor",
            &["ping", "relay-h0", "relay-h1", "pong"][..],
        ),
    ] {
        let row = rows.iter().find(|r| r["transport"] == transport).unwrap();
        let cpu = row["cpu"].as_array().expect("cpu");
        let names: Vec<&str> = cpu.iter().map(|p| p["process"].as_str().unwrap()).collect();
        assert_eq!(names, processes, "{transport}");
        for p in cpu {
            assert!(
                p["round_trips"].as_u64().unwrap() >= 2000,
                "{transport}: {p}"
            );
            assert!(
                p["cpu_per_round_trip_ns"].as_f64().unwrap() > 0.0,
                "{transport}: {p}"
            );
            assert!(
                p["wakeups_per_round_trip"].as_f64().is_some(),
                "{transport}: {p}"
            );
        }
    }
    let cross = &rows
        .iter()
        .find(|r| r["transport"] == "formation-zenoh")
        .unwrap()["cross_host"];
    let field = |k: &str| {
        cross[k]
            .as_u64()
            .unwrap_or_else(|| panic!("cross_host.{k}: {cross}"))
    };
    assert_eq!(
        field("bound_p50_ns"),
        field("zenoh_raw_p50_ns") + 2 * field("event_hop_p50_ns")
    );
    let floor = rows
        .iter()
        .find(|r| r["transport"] == "gateway-floor")
        .unwrap();
    assert_eq!(cross["gateway_floor_p50_ns"], floor["p50_ns"]);
    assert!(
        stdout.contains("formation-zenoh: gateway-floor"),
        "{stdout}"
    );
    assert_eq!(
        cross["met"].as_bool(),
        Some(field("p50_ns") <= field("bound_p50_ns"))
    );
    assert!(
        stdout.contains("bound zenoh-raw + 2 x formation event"),
        "{stdout}"
    );
    // The SE(3) sample's rows: their size against the SE(2) one's, and the line
    // comparing them.
    for (transport, bytes) in [("formation", 104), ("formation-se3", 152)] {
        for row in rows.iter().filter(|r| r["transport"] == transport) {
            assert_eq!(row["sample_bytes"], bytes, "{row}");
        }
    }
    for wait in ["busy", "event"] {
        assert!(
            stdout.contains(&format!(
                "formation-se3/{wait}: 152-byte SE(3) samples against 104-byte SE(2)"
            )),
            "{stdout}"
        );
    }
    // One progress line per row (start and result) on stderr.
    assert!(
        stderr.matches("bench latency [").count() >= 2 * expected.len(),
        "{stderr}"
    );
}
