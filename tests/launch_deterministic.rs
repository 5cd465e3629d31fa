//! Deterministic launches (real processes over real iceoryx2 shared memory) give
//! exactly what the single-process simulator gives, and leave nothing behind.

mod common;

use common::*;
use formation_runtime::scenario::{Shape, generate};

/// Launches and simulates `scenario`, and asserts byte-identical trajectories,
/// equal report numbers and equal exit codes (returned).
fn assert_launch_equals_simulate(scenario: &std::path::Path, dir: &TestDir) -> i32 {
    let (sim, launch) = (dir.path("simulate"), dir.path("launch"));
    let s = scenario.to_str().expect("utf-8 path");
    let out = formation(&["simulate", s, "--out", sim.to_str().unwrap()]);
    let simulate_code = code(&out);
    assert!(
        simulate_code == 0 || simulate_code == 1,
        "simulate failed: {}",
        stderr(&out)
    );
    let out = formation(&["launch", s, "--out", launch.to_str().unwrap()]);
    assert_eq!(
        code(&out),
        simulate_code,
        "launch vs simulate: {}{}",
        stdout(&out),
        stderr(&out)
    );
    let a = std::fs::read(sim.join("trajectory.csv")).expect("simulate's trajectory");
    let b = std::fs::read(launch.join("trajectory.csv")).expect("launch's trajectory");
    assert!(a.len() > 1000, "trajectory too short: {} bytes", a.len());
    assert!(
        a == b,
        "{}: trajectory.csv differs between simulate and launch",
        s
    );
    assert_same_report_numbers(&sim.join("report.json"), &launch.join("report.json"));
    let (ra, rb) = (
        json(&sim.join("report.json")),
        json(&launch.join("report.json")),
    );
    assert_eq!(rb["mode"], "deterministic");
    for name in ["plane.svg", "states.svg", "error.svg"] {
        assert!(
            launch
                .join(name)
                .metadata()
                .map(|m| m.len() > 1000)
                .unwrap_or(false),
            "{name} missing"
        );
    }
    let agents = json(&launch.join("agents.json"));
    let roles: Vec<_> = agents
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a["role"].as_str().unwrap().to_string())
        .collect();
    assert_eq!(roles.iter().filter(|r| *r == "reference").count(), 1);
    assert_eq!(roles.iter().filter(|r| *r == "monitor").count(), 1);
    assert_eq!(roles.len(), ra["vehicles"].as_array().unwrap().len() + 2);
    assert_nothing_left(&launch);
    simulate_code
}

#[test]
fn paper_examples_launch_bit_identical_to_simulate() {
    for example in [
        "paper-example-1.toml",
        "paper-example-2.toml",
        "paper-example-3.toml",
    ] {
        let dir = TestDir::new(example);
        assert_eq!(
            assert_launch_equals_simulate(&scenario(example), &dir),
            0,
            "{example} must pass"
        );
    }
}

#[test]
fn a_64_vehicle_tree_of_depth_5_launches_bit_identical_to_simulate() {
    let dir = TestDir::new("tree64");
    let text = generate(Shape::Random, 64, 7);
    let file = dir.path("tree64.toml");
    std::fs::write(&file, &text).unwrap();
    let parsed =
        formation_runtime::scenario::parse(&text, &file).expect("generated scenario is valid");
    assert!(parsed.depth() >= 5, "depth {}", parsed.depth());
    assert!(
        parsed
            .vehicles
            .iter()
            .all(|v| v.desired != formation_runtime::lie::Se2::IDENTITY)
    );
    // Deep zero-order-hold chains may miss the 1e-3 tolerance (each level adds its
    // parent's O(dt^2) miss); the verdict must simply be the simulator's.
    assert_launch_equals_simulate(&file, &dir);
}

#[test]
fn two_simultaneous_launches_both_pass() {
    // Realtime at speed 4 (2.5 s each), so the two runs certainly overlap; then the
    // same deterministically, where both must also give the simulator's bits.
    let dirs = [TestDir::new("twin-a"), TestDir::new("twin-b")];
    let example = scenario("paper-example-3.toml");
    for (mode, name) in [("realtime", "rt"), ("deterministic", "det")] {
        let handles: Vec<_> = dirs
            .iter()
            .map(|d| {
                std::process::Command::new(FORMATION)
                    .args([
                        "launch",
                        example.to_str().unwrap(),
                        "--mode",
                        mode,
                        "--speed",
                        "4",
                    ])
                    .arg("--out")
                    .arg(d.path(name))
                    .stdout(std::process::Stdio::null())
                    .stderr(std::process::Stdio::piped())
                    .spawn()
                    .expect("starting a launch")
            })
            .collect();
        for (h, d) in handles.into_iter().zip(&dirs) {
            let out = h.wait_with_output().unwrap();
            assert_eq!(
                code(&out),
                0,
                "{mode}: simultaneous launch failed: {}",
                stderr(&out)
            );
            assert_eq!(json(&d.path(name).join("report.json"))["passed"], true);
            assert_nothing_left(&d.path(name));
        }
        let ids: Vec<_> = dirs
            .iter()
            .map(|d| json(&d.path(name).join("run.json"))["run_id"].clone())
            .collect();
        assert_ne!(ids[0], ids[1], "each run has its own namespace");
    }
    let a = std::fs::read(dirs[0].path("det").join("trajectory.csv")).unwrap();
    let b = std::fs::read(dirs[1].path("det").join("trajectory.csv")).unwrap();
    assert!(a == b, "the two simultaneous deterministic runs differ");
}
