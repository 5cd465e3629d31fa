//! Realtime launches: every process paced by CLOCK_MONOTONIC. The paper examples
//! meet their tolerance at speeds 1 and 4, the run lasts (t_end - t0) / speed, and
//! the monitor reports per-edge message age.

mod common;

use common::*;
use std::time::Instant;

/// Launches `example` in realtime at `speed`; returns (exit code, wall seconds, out dir).
fn launch_realtime(example: &str, speed: f64, dir: &TestDir) -> (i32, f64, std::path::PathBuf) {
    let out = dir.path(&format!("{example}-x{speed}"));
    let began = Instant::now();
    let result = formation(&[
        "launch",
        scenario(example).to_str().unwrap(),
        "--mode",
        "realtime",
        "--speed",
        &speed.to_string(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let wall = began.elapsed().as_secs_f64();
    assert_eq!(
        code(&result),
        0,
        "{example} at x{speed}: {}{}",
        stdout(&result),
        stderr(&result)
    );
    (code(&result), wall, out)
}

#[test]
fn paper_examples_pass_in_realtime_at_speeds_1_and_4() {
    let dir = TestDir::new("realtime");
    let examples = [
        "paper-example-1.toml",
        "paper-example-2.toml",
        "paper-example-3.toml",
    ];
    // All six runs at once: they are paced, not CPU-bound, and must not disturb each other.
    let runs: Vec<_> = std::thread::scope(|scope| {
        let handles: Vec<_> = examples
            .iter()
            .flat_map(|e| [1.0, 4.0].map(|speed| (e, speed)))
            .map(|(e, speed)| {
                let dir = &dir;
                scope.spawn(move || (e, speed, launch_realtime(e, speed, dir)))
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("launch thread"))
            .collect()
    });
    for (example, speed, (_, wall, out)) in runs {
        let report = json(&out.join("report.json"));
        assert_eq!(report["mode"], "realtime");
        assert_eq!(report["passed"], true, "{example} x{speed}: {report}");
        let scenario_seconds = 10.0; // t_end - t0 of the paper example files
        let runtime = &report["runtime"];
        let paced = runtime["wall_s"].as_f64().unwrap();
        let expected = scenario_seconds / speed;
        assert!(
            (paced - expected).abs() < 0.1 * expected + 0.3,
            "{example} x{speed}: monitor saw {paced} s for {expected} s of paced time"
        );
        assert!(
            wall >= expected && wall < expected + 10.0,
            "{example} x{speed}: launch took {wall} s"
        );
        let edges = runtime["edges"].as_array().unwrap();
        assert_eq!(edges.len(), report["vehicles"].as_array().unwrap().len());
        for e in edges {
            // A step with no parent sample yet counts as a deadline miss. How many there are is
            // the machine's business (benchmarks measure it, `bench tree`); here every step is
            // accounted for and the parent's states did arrive for most of them.
            let (samples, misses) = (
                e["samples"].as_u64().unwrap(),
                e["deadline_misses"].as_u64().unwrap(),
            );
            assert!(samples + misses >= 1001, "{example}: {e}");
            assert!(
                misses < samples,
                "{example}: the edge carried almost nothing: {e}"
            );
            let (p50, p99, max) = (
                e["p50_ns"].as_u64().unwrap(),
                e["p99_ns"].as_u64().unwrap(),
                e["max_ns"].as_u64().unwrap(),
            );
            assert!(0 < p50 && p50 <= p99 && p99 <= max, "{example}: {e}");
        }
        assert_eq!(runtime["missing_states"], 0);
        assert_nothing_left(&out);
    }
}
