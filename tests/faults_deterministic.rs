//! Fault injection in deterministic mode, with real signals to real processes: the
//! run's results stay bit-identical to the fault-free run whatever is killed, and
//! nothing is left behind.

mod common;

use common::*;
use formation_runtime::scenario::{Shape, generate};
use std::path::{Path, PathBuf};

fn simulate_csv(scenario: &Path, dir: &TestDir) -> Vec<u8> {
    let out = dir.path("simulate");
    let r = formation(&[
        "simulate",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!((0..=1).contains(&code(&r)), "{}", stderr(&r));
    std::fs::read(out.join("trajectory.csv")).unwrap()
}

fn launch(scenario: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "launch",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    formation(&args)
}

fn faults(report: &serde_json::Value) -> Vec<serde_json::Value> {
    report["supervision"]["faults"]
        .as_array()
        .cloned()
        .unwrap_or_default()
}

#[test]
fn killing_each_role_keeps_the_trajectory_bit_identical() {
    let dir = TestDir::new("kill-roles");
    let example = scenario("paper-example-3.toml");
    let expected = simulate_csv(&example, &dir);
    // reference (root), v1 (inner, two children), v3 (inner), v4 (leaf), monitor.
    for (i, target) in [
        "reference@1.5",
        "v1@2.0",
        "v3@0.5",
        "v4@4.99",
        "monitor@3.0",
    ]
    .iter()
    .enumerate()
    {
        let out = dir.path(&format!("run{i}"));
        let r = launch(&example, &out, &["--kill", target]);
        assert_eq!(code(&r), 0, "--kill {target}: {}{}", stdout(&r), stderr(&r));
        let got = std::fs::read(out.join("trajectory.csv")).unwrap();
        assert!(
            got == expected,
            "--kill {target}: trajectory differs from the fault-free run"
        );
        let report = json(&out.join("report.json"));
        let f = faults(&report);
        assert_eq!(f.len(), 1, "{target}: {f:?}");
        assert_eq!(
            f[0]["injected"], true,
            "{target}: the kill must have hit a live process: {f:?}"
        );
        assert_eq!(f[0]["outcome"], "restarted");
        // How soon: benches/detection.sh (a benchmark, not a test).
        let detected = f[0]["detected_after_ms"].as_f64();
        assert!(
            detected.is_some_and(|ms| ms.is_finite() && ms >= 0.0),
            "{target}: the death was detected, after a time: {f:?}"
        );
        let agent = target.split('@').next().unwrap();
        let restarts: u64 = report["supervision"]["agents"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|a| a["id"] == agent)
            .map(|a| a["restarts"].as_u64().unwrap())
            .sum();
        assert_eq!(restarts, 1, "{target}");
        if agent.starts_with('v') {
            let v = vehicle(&report, agent);
            assert_eq!(v["restarts"], 1);
            assert!(
                v["downtime_s"].as_f64().unwrap() > 0.0,
                "{target}: {v} {}",
                report["supervision"]
            );
        }
        // agents.json names the new process.
        let agents = json(&out.join("agents.json"));
        let pid = agents
            .as_array()
            .unwrap()
            .iter()
            .find(|a| a["id"] == agent)
            .unwrap()["pid"]
            .as_u64()
            .unwrap();
        assert_ne!(
            pid,
            f[0]["pid"].as_u64().unwrap(),
            "{target}: agents.json must list the restarted pid"
        );
        assert_nothing_left(&out);
    }
}

#[test]
fn twenty_random_kills_over_fifteen_vehicles_change_nothing() {
    let dir = TestDir::new("chaos");
    let file = dir.path("tree15.toml");
    std::fs::write(&file, generate(Shape::Random, 15, 3)).unwrap();
    let expected = simulate_csv(&file, &dir);
    let out = dir.path("chaos");
    let r = launch(&file, &out, &["--chaos", "20", "--seed", "11"]);
    assert!((0..=1).contains(&code(&r)), "{}{}", stdout(&r), stderr(&r));
    let got = std::fs::read(out.join("trajectory.csv")).unwrap();
    assert!(
        got == expected,
        "trajectory after 20 kills differs from the fault-free run"
    );
    let report = json(&out.join("report.json"));
    let f = faults(&report);
    assert_eq!(f.len(), 20, "{f:?}");
    let hit = f.iter().filter(|x| x["injected"] == true).count();
    assert!(
        hit >= 18,
        "only {hit} of 20 kills hit a live process: {f:?}"
    );
    assert!(
        f.iter()
            .filter(|x| x["injected"] == true)
            .all(|x| x["outcome"] == "restarted")
    );
    // Reproducible: the same seed plans the same kills.
    let out2 = dir.path("chaos2");
    let r2 = launch(&file, &out2, &["--chaos", "20", "--seed", "11"]);
    assert!((0..=1).contains(&code(&r2)));
    let plan = |r: &serde_json::Value| -> Vec<(String, String)> {
        faults(r)
            .iter()
            .map(|x| (x["agent"].to_string(), x["at"].to_string()))
            .collect()
    };
    assert_eq!(plan(&report), plan(&json(&out2.join("report.json"))));
    assert_nothing_left(&out);
    assert_nothing_left(&out2);
}

#[test]
fn a_stopped_agent_is_counted_as_a_stall_and_changes_nothing() {
    let dir = TestDir::new("stop");
    let example = scenario("paper-example-3.toml");
    let expected = simulate_csv(&example, &dir);
    let out = dir.path("run");
    let r = launch(&example, &out, &["--stop", "v1@2.0+0.6"]);
    assert_eq!(code(&r), 0, "{}{}", stdout(&r), stderr(&r));
    assert!(std::fs::read(out.join("trajectory.csv")).unwrap() == expected);
    let report = json(&out.join("report.json"));
    let v1 = vehicle(&report, "v1");
    assert_eq!(v1["stalls"], 1, "{v1}");
    let stalled = v1["stall_s"].as_f64().unwrap();
    // Stopped 0.6 s; detected after the 0.2 s stall timeout.
    assert!(stalled > 0.2 && stalled < 0.7, "stall length {stalled}");
    assert_eq!(faults(&report)[0]["outcome"], "continued");
    assert_nothing_left(&out);
}

fn with_supervision(dir: &TestDir, name: &str, table: &str) -> PathBuf {
    let text = std::fs::read_to_string(scenario("paper-example-3.toml")).unwrap();
    let file = dir.path(name);
    std::fs::write(&file, format!("{text}\n[supervision]\n{table}\n")).unwrap();
    file
}

#[test]
fn restarts_beyond_the_limit_abort_cleanly() {
    let dir = TestDir::new("max-restarts");
    let file = with_supervision(&dir, "limited.toml", "max_restarts = 1");
    let out = dir.path("run");
    let r = launch(&file, &out, &["--kill", "v3@1.0", "--kill", "v3@2.0"]);
    assert_eq!(code(&r), 3, "{}{}", stdout(&r), stderr(&r));
    assert!(stderr(&r).contains("max_restarts"), "{}", stderr(&r));
    let record = json(&out.join("supervision.json"));
    assert!(
        record["aborted"].as_str().unwrap().contains("v3"),
        "{record}"
    );
    assert_nothing_left(&out);
}

#[test]
fn abort_policy_stops_everything_with_exit_3() {
    let dir = TestDir::new("abort");
    let file = with_supervision(&dir, "abort.toml", "on_crash = \"abort\"");
    let out = dir.path("run");
    let r = launch(&file, &out, &["--kill", "v2@1.0"]);
    assert_eq!(code(&r), 3, "{}{}", stdout(&r), stderr(&r));
    assert!(stderr(&r).contains("abort"), "{}", stderr(&r));
    assert_nothing_left(&out);
}

#[test]
fn reparent_policy_attaches_the_children_to_the_grandparent() {
    let dir = TestDir::new("reparent");
    // Non-identity formation, so that the composition e*_{k,p} = e*_{j,p} e*_{k,j} matters.
    let text = std::fs::read_to_string(scenario("paper-example-3.toml"))
        .unwrap()
        .replace(
            "desired = { x = 0.0, y = 0.0, theta = 0.0 }",
            "desired = { x = -1.0, y = 1.0, theta = 0.2 }",
        );
    let file = dir.path("reparent.toml");
    std::fs::write(
        &file,
        format!("{text}\n[supervision]\non_crash = \"reparent\"\n"),
    )
    .unwrap();
    let out = dir.path("run");
    let r = launch(&file, &out, &["--kill", "v1@1.0"]);
    assert_eq!(code(&r), 0, "{}{}", stdout(&r), stderr(&r));
    let report = json(&out.join("report.json"));
    let by_id = |id: &str| vehicle(&report, id);
    assert_eq!(by_id("v1")["lost"], true);
    for id in ["v2", "v3"] {
        let v = by_id(id);
        assert_eq!(v["parent"], "reference", "{id} follows the reference now");
        // e* composed: (-1, 1, 0.2) * (-1, 1, 0.2).
        let (c, s) = (0.2f64.cos(), 0.2f64.sin());
        // (x, y) = p1 + R(0.2) p2 with p1 = p2 = (-1, 1).
        let (x, y) = (-1.0 - c - s, 1.0 - s + c);
        assert!(
            (v["desired"]["x"].as_f64().unwrap() - x).abs() < 1e-12,
            "{v}"
        );
        assert!(
            (v["desired"]["y"].as_f64().unwrap() - y).abs() < 1e-12,
            "{v}"
        );
        assert!(
            (v["desired"]["theta"].as_f64().unwrap() - 0.4).abs() < 1e-12,
            "{v}"
        );
        assert!(v["terminal_error"].as_f64().unwrap() < 1e-3, "{v}");
    }
    assert_eq!(by_id("v4")["parent"], "v3");
    assert_eq!(report["passed"], true);
    let agents = json(&out.join("agents.json"));
    assert!(
        agents.as_array().unwrap().iter().all(|a| a["id"] != "v1"),
        "the lost vehicle leaves agents.json"
    );
    assert_nothing_left(&out);
}

#[test]
fn bad_fault_arguments_exit_2() {
    let example = scenario("paper-example-3.toml");
    for bad in [
        ["--kill", "v9@1.0"],
        ["--kill", "v1@99"],
        ["--stop", "v1@1.0"],
        ["--kill", "v1"],
    ] {
        let r = formation(&["launch", example.to_str().unwrap(), bad[0], bad[1]]);
        assert_eq!(code(&r), 2, "{bad:?}: {}", stderr(&r));
        assert!(stderr(&r).contains(bad[1]), "{bad:?}: {}", stderr(&r));
    }
}
