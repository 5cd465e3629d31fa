//! Fault injection in realtime mode: a killed agent is restarted and its vehicle
//! coasted with its last twist meanwhile; the terminal error still meets the
//! tolerance when the kill is before tf - 1 s. Stops are seen as stalls.

mod common;

use common::*;

fn realtime(out: &std::path::Path, extra: &[&str]) -> (std::process::Output, serde_json::Value) {
    let example = scenario("paper-example-3.toml");
    let mut args = vec![
        "launch",
        example.to_str().unwrap(),
        "--mode",
        "realtime",
        "--speed",
        "4",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let r = formation(&args);
    assert_eq!(code(&r), 0, "{extra:?}: {}{}", stdout(&r), stderr(&r));
    let report = json(&out.join("report.json"));
    (r, report)
}

#[test]
fn every_role_killed_in_realtime_still_meets_the_tolerance() {
    let dir = TestDir::new("rt-kill");
    // All before tf - 1 s = 4 s; run concurrently (paced runs barely load the CPU).
    let kills = ["reference@1.0", "v1@2.0", "v3@3.5", "v4@2.5", "monitor@3.0"];
    let results: Vec<_> = std::thread::scope(|scope| {
        let handles: Vec<_> = kills
            .iter()
            .map(|k| {
                let out = dir.path(&k.replace('@', "-at-"));
                scope.spawn(move || (k, out.clone(), realtime(&out, &["--kill", k])))
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (kill, out, (_, report)) in results {
        assert_eq!(report["passed"], true, "{kill}: {report}");
        let faults = report["supervision"]["faults"].as_array().unwrap();
        assert_eq!(faults.len(), 1);
        assert_eq!(faults[0]["injected"], true, "{kill}");
        assert_eq!(faults[0]["outcome"], "restarted", "{kill}");
        assert!(
            faults[0]["recovered_after_ms"].as_f64().is_some(),
            "{kill}: {faults:?}"
        );
        assert_eq!(
            report["runtime"]["missing_states"], 0,
            "{kill}: the record has every step"
        );
        assert_nothing_left(&out);
    }
}

#[test]
fn a_restarted_vehicle_coasts_with_its_last_twist_while_down() {
    let dir = TestDir::new("rt-coast");
    let out = dir.path("run");
    let (_, report) = realtime(&out, &["--kill", "v2@2.0"]);
    let v2 = vehicle(&report, "v2");
    assert_eq!(v2["restarts"], 1);
    let down = v2["downtime_s"].as_f64().unwrap();
    assert!(down > 0.0 && down < 1.0, "downtime {down}");
    // While down, each recorded step holds the twist of the step before the kill.
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let rows: Vec<Vec<String>> = csv
        .lines()
        .skip(1)
        .filter(|l| l.split(',').nth(2) == Some("v2"))
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    let kill_step = (report["supervision"]["faults"][0]["at"].as_f64().unwrap() / 0.01) as usize;
    let twist = |r: &Vec<String>| (r[6].clone(), r[7].clone(), r[8].clone());
    // Before tf the law changes the twist every step; only the coasting holds it.
    let held = rows[..500]
        .windows(2)
        .filter(|w| twist(&w[0]) == twist(&w[1]))
        .count();
    let down_steps = (down * 4.0 / 0.01) as usize;
    assert!(
        held >= 1 && held + 2 >= down_steps,
        "{held} held steps for {down_steps} steps down"
    );
    let first_held = rows[..500]
        .windows(2)
        .position(|w| twist(&w[0]) == twist(&w[1]))
        .unwrap();
    assert!(
        first_held + 3 >= kill_step && first_held <= kill_step + 10,
        "coasting from step {first_held}, kill at {kill_step}"
    );
    assert_eq!(rows.len(), 1001);
    assert_nothing_left(&out);
}

#[test]
fn a_stopped_vehicle_is_a_stall_its_children_ride_through() {
    let dir = TestDir::new("rt-stop");
    let out = dir.path("run");
    let (_, report) = realtime(&out, &["--stop", "v1@1.0+0.4"]);
    let v1 = vehicle(&report, "v1");
    // The stop is one stall; on a loaded machine a later scheduling hiccup of more than
    // 5 periods (12.5 ms at speed 4) may count as another, short one.
    let stalls = v1["stalls"].as_u64().unwrap();
    assert!((1..=3).contains(&stalls), "{v1}");
    // Stopped 0.4 s of scenario time = 0.1 s at speed 4, seen after 5 periods (12.5 ms).
    let stalled = v1["stall_s"].as_f64().unwrap();
    assert!(stalled > 0.05 && stalled < 0.25, "stall {stalled}");
    assert_eq!(report["passed"], true);
    let edges = report["runtime"]["edges"].as_array().unwrap();
    let v2_edge = edges.iter().find(|e| e["child"] == "v2").unwrap();
    assert!(
        v2_edge["deadline_misses"].as_u64().unwrap() > 0,
        "v2 must have noticed: {v2_edge}"
    );
    assert_nothing_left(&out);
}
