//! Bad data at run time: a deliberately misbehaving vehicle (`--misbehave`, a mode of
//! the real vehicle process) publishes one malformed sample. Receivers reject it,
//! count it, hold the last good state instead, and nothing of it reaches the
//! children's trajectories.

mod common;

use common::*;

/// Rows of `id` in a trajectory.csv, as fields.
fn rows(csv: &str, id: &str) -> Vec<Vec<String>> {
    csv.lines()
        .skip(1)
        .filter(|l| l.split(',').nth(2) == Some(id))
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

#[test]
fn malformed_samples_are_rejected_and_never_propagated() {
    let dir = TestDir::new("bad-samples");
    let example = scenario("paper-example-3.toml");
    let sim = dir.path("simulate");
    assert_eq!(
        code(&formation(&[
            "simulate",
            example.to_str().unwrap(),
            "--out",
            sim.to_str().unwrap()
        ])),
        0
    );
    let clean = std::fs::read_to_string(sim.join("trajectory.csv")).unwrap();
    let bad_step = 250;
    for kind in ["nan", "non-rigid", "layout", "backwards"] {
        for mode in ["deterministic", "realtime"] {
            let out = dir.path(&format!("{kind}-{mode}"));
            let r = formation(&[
                "launch",
                example.to_str().unwrap(),
                "--mode",
                mode,
                "--speed",
                "8",
                "--out",
                out.to_str().unwrap(),
                "--misbehave",
                &format!("v1=kind@{bad_step}").replace("kind", kind),
            ]);
            assert!(
                (0..=1).contains(&code(&r)),
                "{kind} {mode}: {}{}",
                stdout(&r),
                stderr(&r)
            );
            let report = json(&out.join("report.json"));
            let v1 = vehicle(&report, "v1");
            assert!(
                v1["rejected"].as_u64().unwrap() >= 1,
                "{kind} {mode}: the monitor must count it: {v1}"
            );
            let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
            for child in ["v2", "v3", "v4"] {
                for row in rows(&csv, child) {
                    for field in &row[3..] {
                        let v: f64 = field.parse().unwrap();
                        assert!(
                            v.is_finite(),
                            "{kind} {mode}: {child} has {field} at step {}",
                            row[0]
                        );
                    }
                }
            }
            if mode == "deterministic" {
                // Before the bad step everything is the clean run's, bit for bit.
                for child in ["v2", "v3", "v4"] {
                    let (a, b) = (rows(&clean, child), rows(&csv, child));
                    assert!(
                        a[..bad_step] == b[..bad_step],
                        "{kind}: {child} differs before the bad sample"
                    );
                }
                if kind != "backwards" {
                    // The children held v1's last good state at the bad step.
                    let step = |rows: &[Vec<String>]| rows[bad_step + 1].clone();
                    assert!(
                        step(&rows(&clean, "v2")) != step(&rows(&csv, "v2")),
                        "{kind}: the hold must show"
                    );
                }
            }
            assert_nothing_left(&out);
        }
    }
}
