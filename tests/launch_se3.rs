//! `formation launch` on SE(3) scenarios: real processes over real iceoryx2 shared
//! memory carrying 152-byte SE(3) samples. Deterministic launches give exactly what
//! `simulate` gives, also across kills of vehicles, the reference and the monitor;
//! realtime launches with kills reach the tolerance; the reparent policy composes
//! e* on SE(3); `--mcap` records the run; a tree split over two hosts carries its
//! SE(3) states over Zenoh, byte-identical to `simulate` in deterministic mode.

mod common;

use common::*;
use formation_runtime::lie::Se3;

fn launch(file: &std::path::Path, out: &std::path::Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "launch",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    formation(&args)
}

/// Simulates `file` into `dir`'s `simulate` folder: the folder and the exit code (0 or
/// 1; anything else fails the test).
fn simulate(file: &std::path::Path, dir: &TestDir) -> (std::path::PathBuf, i32) {
    let sim = dir.path("simulate");
    let s = file.to_str().expect("utf-8 path");
    let r = formation(&["simulate", s, "--out", sim.to_str().unwrap()]);
    let simulate_code = code(&r);
    assert!(
        simulate_code == 0 || simulate_code == 1,
        "simulate failed: {}",
        stderr(&r)
    );
    (sim, simulate_code)
}

/// Simulates `file`, launches it with `extra`, and asserts byte-identical trajectories,
/// equal report numbers and equal exit codes.
fn assert_launch_equals_simulate(file: &std::path::Path, dir: &TestDir, extra: &[&str]) {
    let (sim, simulate_code) = simulate(file, dir);
    let out = dir.path("launch");
    let r = launch(file, &out, extra);
    assert_eq!(code(&r), simulate_code, "{}{}", stdout(&r), stderr(&r));
    assert!(
        bytes(&sim.join("trajectory.csv")) == bytes(&out.join("trajectory.csv")),
        "{}: launch {extra:?} and simulate differ",
        file.display()
    );
    assert_same_report_numbers(&sim.join("report.json"), &out.join("report.json"));
    assert_eq!(json(&out.join("report.json"))["group"], "SE3");
    assert_nothing_left(&out);
}

#[test]
fn deterministic_se3_launches_equal_simulate_byte_for_byte() {
    let dir = TestDir::new("se3-launch-geodesic");
    assert_launch_equals_simulate(&scenario("se3-geodesic.toml"), &dir, &[]);
}

#[test]
fn deterministic_se3_launches_equal_simulate_across_kills() {
    let dir = TestDir::new("se3-launch-kills");
    assert_launch_equals_simulate(
        &scenario("se3-helix-4.toml"),
        &dir,
        &[
            "--kill",
            "v1@2.0",
            "--kill",
            "v3@3.1",
            "--kill",
            "reference@1.0",
            "--kill",
            "monitor@4.0",
        ],
    );
    let report = json(&dir.path("launch").join("report.json"));
    let faults = report["supervision"]["faults"].as_array().expect("faults");
    assert_eq!(faults.len(), 4, "{report}");
    assert!(
        faults.iter().all(|f| f["outcome"] == "restarted"),
        "{report}"
    );
}

#[test]
fn a_generated_64_vehicle_se3_tree_launches_as_it_simulates() {
    let dir = TestDir::new("se3-launch-64");
    let file = dir.path("tree.toml");
    let out = formation(&[
        "generate",
        "--group",
        "SE3",
        "--vehicles",
        "64",
        "--seed",
        "5",
        "--out",
        file.to_str().unwrap(),
    ]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert_launch_equals_simulate(&file, &dir, &[]);
}

#[test]
fn a_realtime_se3_launch_with_a_kill_reaches_the_tolerance() {
    let dir = TestDir::new("se3-realtime");
    let out = dir.path("run");
    let r = launch(
        &scenario("se3-helix-4.toml"),
        &out,
        &["--mode", "realtime", "--speed", "2", "--kill", "v3@2.0"],
    );
    assert_eq!(code(&r), 0, "{}{}", stdout(&r), stderr(&r));
    let report = json(&out.join("report.json"));
    assert_eq!(report["group"], "SE3");
    assert_eq!(report["mode"], "realtime");
    assert_eq!(report["passed"], true);
    for id in ["v1", "v2", "v3", "v4"] {
        let v = vehicle(&report, id);
        assert!(v["terminal_error"].as_f64().unwrap() < 1e-3, "{v}");
    }
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).expect("trajectory.csv");
    assert!(csv.starts_with("step,t,id,x,y,z,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz\n"));
    assert_eq!(csv.lines().count(), 1 + 1001 * 5);
    let inputs = std::fs::read_to_string(out.join("inputs.csv")).expect("inputs.csv");
    assert_eq!(inputs.lines().count(), 1 + 1001 * 5);
    assert_eq!(
        report["supervision"]["faults"][0]["outcome"], "restarted",
        "{report}"
    );
    assert_nothing_left(&out);
}

#[test]
fn the_reparent_policy_composes_e_star_on_se3() {
    let dir = TestDir::new("se3-reparent");
    let e = "desired = { x = -1.0, y = 1.0, z = 0.5, roll = 0.1, pitch = 0.2, yaw = 0.3 }";
    let text = std::fs::read_to_string(scenario("se3-helix-4.toml"))
        .unwrap()
        .replace(
            "desired = { x = 0.0, y = 0.0, z = 0.0, roll = 0.0, pitch = 0.0, yaw = 0.0 }",
            e,
        )
        .replace(
            "desired = { x = 0.0, y = 0.0, z = 0.0, qw = 1.0, qx = 0.0, qy = 0.0, qz = 0.0 }",
            e,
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
    assert_eq!(vehicle(&report, "v1")["lost"], true);
    // e*_{k,ref} = e*_{1,ref} e*_{k,1}, both (x, y, z) = (-1, 1, 0.5) with
    // R = Rz(0.3) Ry(0.2) Rx(0.1).
    let one = Se3::new([-1.0, 1.0, 0.5], 0.1, 0.2, 0.3);
    let composed = one.compose(&one);
    let q = formation_runtime::record::written_quaternion(composed.q);
    for id in ["v2", "v3"] {
        let v = vehicle(&report, id);
        assert_eq!(v["parent"], "reference", "{id} follows the reference now");
        let d = &v["desired"];
        let got = [
            &d["x"], &d["y"], &d["z"], &d["qw"], &d["qx"], &d["qy"], &d["qz"],
        ]
        .map(|x| x.as_f64().expect("a number"));
        let want = [
            composed.p[0],
            composed.p[1],
            composed.p[2],
            q[0],
            q[1],
            q[2],
            q[3],
        ];
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 1e-12, "{id}: {got:?} vs {want:?}");
        }
        assert!(v["terminal_error"].as_f64().unwrap() < 1e-3, "{v}");
    }
    // The composition is not the sum: the rotation part moves the offset.
    assert!((composed.p[0] - -2.0).abs() > 0.1);
    assert_eq!(vehicle(&report, "v4")["parent"], "v3");
    assert_eq!(report["passed"], true);
    assert_nothing_left(&out);
}

/// A generated SE(3) tree split over two hosts (`generate --hosts 2`): the reference
/// and the monitor on h0, whole subtrees on h0 and h1, states between them over Zenoh.
fn two_hosts(dir: &TestDir) -> std::path::PathBuf {
    let file = dir.path("hosts.toml");
    let out = formation(&[
        "generate",
        "--group",
        "SE3",
        "--vehicles",
        "8",
        "--hosts",
        "2",
        "--seed",
        "2",
        "--out",
        file.to_str().unwrap(),
    ]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    file
}

/// Every host's part of a one-command run in `dir` is gone.
fn assert_hosts_left_nothing(dir: &std::path::Path) {
    for h in ["h0", "h1"] {
        let part = dir.join("hosts").join(h);
        assert!(
            part.join("supervision.json").is_file(),
            "{}",
            part.display()
        );
        assert_nothing_left(&part);
    }
}

#[test]
fn an_se3_tree_on_two_hosts_launches_as_it_simulates_also_with_a_gateway_killed() {
    let dir = TestDir::new("se3-two-hosts");
    let file = two_hosts(&dir);
    let (sim, simulate_code) = simulate(&file, &dir);
    for (name, extra) in [
        ("plain", &[][..]),
        (
            "gateway-kill",
            &["--kill", "gateway-h1@1.0", "--kill", "v2@2.0"][..],
        ),
    ] {
        let out = dir.path(name);
        let r = launch(&file, &out, extra);
        assert_eq!(
            code(&r),
            simulate_code,
            "{name}: {}{}",
            stdout(&r),
            stderr(&r)
        );
        assert!(
            bytes(&sim.join("trajectory.csv")) == bytes(&out.join("trajectory.csv")),
            "{name}: the two-host launch and simulate differ"
        );
        assert_eq!(json(&out.join("report.json"))["group"], "SE3");
        if name == "gateway-kill" {
            let record = json(&out.join("hosts").join("h1").join("supervision.json"));
            let faults = record["faults"].as_array().expect("faults");
            assert!(
                faults.iter().any(|f| f["agent"] == "gateway-h1"
                    && f["kind"] == "kill"
                    && f["outcome"] == "restarted"),
                "{record}"
            );
        }
        assert_hosts_left_nothing(&out);
    }
}

#[test]
fn an_se3_tree_on_two_hosts_in_realtime_reaches_the_tolerance() {
    let dir = TestDir::new("se3-two-hosts-realtime");
    let file = two_hosts(&dir);
    assert_eq!(
        simulate(&file, &dir).1,
        0,
        "the generated tree reaches the tolerance"
    );
    let out = dir.path("run");
    let r = launch(&file, &out, &["--mode", "realtime", "--speed", "2"]);
    assert_eq!(code(&r), 0, "{}{}", stdout(&r), stderr(&r));
    let report = json(&out.join("report.json"));
    assert_eq!(
        (&report["group"], &report["passed"]),
        (&"SE3".into(), &true.into())
    );
    assert_hosts_left_nothing(&out);
}

#[test]
fn launch_mcap_records_an_se3_run_as_export_does() {
    let dir = TestDir::new("se3-launch-mcap");
    let out = dir.path("run");
    let r = launch(&scenario("se3-geodesic.toml"), &out, &["--mcap"]);
    assert_eq!(code(&r), 0, "{}{}", stdout(&r), stderr(&r));
    let recorded = bytes(&out.join("run.mcap"));
    assert!(recorded.starts_with(b"\x89MCAP0\r\n"), "an MCAP file");
    // The record is a function of the run's folder: export rewrites the same bytes.
    std::fs::remove_file(out.join("run.mcap")).unwrap();
    let e = formation(&["export", out.to_str().unwrap(), "--mcap"]);
    assert_eq!(code(&e), 0, "{}", stderr(&e));
    assert!(
        recorded == bytes(&out.join("run.mcap")),
        "launch --mcap and export differ"
    );
    assert_nothing_left(&out);
}
