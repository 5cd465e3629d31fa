//! Vehicles with bodies through the real binary: `check` prints each body and warns
//! where a law asks for more than `max_twist`; `simulate` writes plant.csv and the
//! report's body figures; scenarios without bodies write neither.

mod common;

use common::{TestDir, formation, scenario};

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// `formation simulate scenarios/NAME --out DIR/run`.
fn simulate(dir: &TestDir, name: &str) -> std::process::Output {
    let (file, run) = (scenario(name), dir.path("run"));
    formation(&[
        "simulate",
        file.to_str().unwrap(),
        "--out",
        run.to_str().unwrap(),
    ])
}

fn report(dir: &TestDir) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.path("run/report.json")).expect("report.json");
    serde_json::from_str(&text).expect("json")
}

#[test]
fn check_prints_each_body_and_warns_where_the_law_asks_beyond_max_twist() {
    let file = scenario("plant-lag-noise.toml");
    let out = formation(&["check", file.to_str().unwrap()]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}{}", text(&out.stderr));
    for line in [
        "v1: body: lag 0.05 s, max_twist (4, 4, 1.5), pose noise std (0.001, 0.001, 0.0005), seed 1",
        "v2: body: lag 0.05 s, max_twist (4, 4, 1.5), pose noise std (0.001, 0.001, 0.0005), delay 3 steps (not compensated), seed 1",
        "delay 3 steps (compensated)",
        "dropout 0.1",
    ] {
        assert!(stdout.contains(line), "missing {line:?} in:\n{stdout}");
    }
    // v2's law winds up against the limit; v1's stays within it.
    assert!(
        stdout.contains("warning: v2: the law asks |vx| up to"),
        "{stdout}"
    );
    assert!(!stdout.contains("warning: v1:"), "{stdout}");
    // A scenario without bodies says nothing of them.
    let ideal = scenario("paper-example-1.toml");
    let out = formation(&["check", ideal.to_str().unwrap()]);
    assert!(!text(&out.stdout).contains("body:"));
}

#[test]
fn simulate_writes_what_each_body_measured_and_applied() {
    let dir = TestDir::new("bodies-simulate");
    let out = simulate(&dir, "plant-lag-noise.toml");
    // v2 misses the tolerance by design (see the scenario's header).
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    let plant = std::fs::read_to_string(dir.path("run/plant.csv")).expect("plant.csv");
    let mut lines = plant.lines();
    assert_eq!(lines.next(), Some("step,t,id,mx,my,mtheta,ux,uy,uomega"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    // 1001 steps of four vehicles, the reference has no body.
    assert_eq!(rows.len(), 1001 * 4);
    assert_eq!(rows[0][2], "v1");
    assert_eq!(rows[3][2], "v4");
    assert!(rows.iter().all(|r| r.len() == 9 && r[2] != "reference"));
    // The applied twist never exceeds max_twist.
    for r in &rows {
        let u: Vec<f64> = r[6..]
            .iter()
            .map(|v| v.parse().expect("a number"))
            .collect();
        assert!(
            u[0].abs() <= 4.0 && u[1].abs() <= 4.0 && u[2].abs() <= 1.5,
            "{r:?}"
        );
    }
    let r = report(&dir);
    let vehicles = r["vehicles"].as_array().expect("vehicles");
    let by_id = |id: &str| vehicles.iter().find(|v| v["id"] == id).expect("vehicle");
    let v2 = by_id("v2");
    assert!(v2["saturated_s"].as_f64().expect("saturated_s") > 0.0);
    assert!(v2["peak_twist"].as_f64().expect("peak_twist") > 4.0);
    assert_eq!(by_id("v4")["dropped"].as_u64().map(|n| n > 50), Some(true));
    assert_eq!(by_id("v1")["dropped"].as_u64(), Some(0));
    for v in vehicles {
        assert!(v["measured_terminal_error"].as_f64().is_some(), "{v}");
    }
    // error.svg draws the measured error of each of the four vehicles, dashed.
    let svg = std::fs::read_to_string(dir.path("run/error.svg")).expect("error.svg");
    assert!(
        svg.contains("as measured (dashed)"),
        "no measured error in error.svg"
    );
    assert_eq!(
        svg.matches(r#"stroke-dasharray="5 3""#).count(),
        4 + 1,
        "four lines and the legend's"
    );
    // plane.svg draws each vehicle's measured path beside its true one.
    let plane = std::fs::read_to_string(dir.path("run/plane.svg")).expect("plane.svg");
    assert_eq!(plane.matches(r#"class="measured""#).count(), 4);
}

#[test]
fn bodies_with_exact_sensors_write_the_true_pose_as_measured() {
    // A disturbance alone: every sensor exact and every command applied as it is, so
    // each plant.csv row is the vehicle's trajectory.csv row (the record keeps the
    // applied twists alone and takes the measured pose from the trajectory).
    let dir = TestDir::new("bodies-exact-sensors");
    let out = simulate(&dir, "remark-4-disturbance.toml");
    assert!(
        matches!(out.status.code(), Some(0 | 1)),
        "{}",
        text(&out.stderr)
    );
    let read = |name: &str| std::fs::read_to_string(dir.path(name)).expect(name);
    let (trajectory, plant) = (read("run/trajectory.csv"), read("run/plant.csv"));
    let vehicles: Vec<&str> = trajectory
        .lines()
        .skip(1)
        .filter(|l| l.split(',').nth(2) != Some("reference"))
        .collect();
    let measured: Vec<&str> = plant.lines().skip(1).collect();
    assert!(!measured.is_empty());
    assert_eq!(measured, vehicles);
    let r = report(&dir);
    for v in r["vehicles"].as_array().expect("vehicles") {
        assert_eq!(v["measured_terminal_error"], v["terminal_error"], "{v}");
        assert_eq!(v["dropped"].as_u64(), Some(0), "{v}");
    }
}

#[test]
fn a_scenario_without_bodies_writes_no_plant_file_and_no_body_figures() {
    let dir = TestDir::new("bodies-none");
    let out = simulate(&dir, "paper-example-1.toml");
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(!dir.path("run/plant.csv").exists());
    let svg = std::fs::read_to_string(dir.path("run/error.svg")).expect("error.svg");
    assert!(
        !svg.contains("measured"),
        "error.svg of ideal bodies names a measured error"
    );
    let plane = std::fs::read_to_string(dir.path("run/plane.svg")).expect("plane.svg");
    assert!(
        !plane.contains("measured"),
        "plane.svg of ideal bodies draws measured paths"
    );
    let report = std::fs::read_to_string(dir.path("run/report.json")).expect("report");
    for key in [
        "measured_terminal_error",
        "peak_twist",
        "saturated_s",
        "dropped",
    ] {
        assert!(!report.contains(key), "{key} in {report}");
    }
}

/// Example 3's tree with every part of a body somewhere: lag, limits, disturbance,
/// process and pose noise, a delay with and without compensation, dropout.
fn every_part(group: &str) -> String {
    let base = std::fs::read_to_string(scenario(match group {
        "SE3" => "se3-helix-4.toml",
        _ => "plant-lag-noise.toml",
    }))
    .expect("scenario");
    if group == "SE3" {
        let at = base.find("[[vehicles]]").expect("a vehicle");
        let plant = "[plant]\nlag = 0.05\nmax_twist = { vx = 3.0, vy = 3.0, vz = 3.0, wx = 2.0, wy = 2.0, wz = 2.0 }\n\
            disturbance = { vx = 0.02, vy = 0.0, vz = -0.01, wx = 0.0, wy = 0.01, wz = 0.0 }\n\
            process_noise = { vx = 0.01, vy = 0.01, vz = 0.01, wx = 0.005, wy = 0.005, wz = 0.005 }\n\
            pose_noise = { x = 0.001, y = 0.001, z = 0.001, roll = 0.001, pitch = 0.001, yaw = 0.001 }\n\
            delay_steps = 2\ncompensate_delay = true\ndropout = 0.05\nseed = 4\n\n";
        return format!("{}{plant}{}", &base[..at], &base[at..]);
    }
    base.replacen(
        "seed = 1\n",
        "seed = 1\ndisturbance = { vx = 0.02, vy = -0.01, omega = 0.01 }\nprocess_noise = { vx = 0.01, vy = 0.01, omega = 0.005 }\n",
        1,
    )
}

/// Runs `formation ARGS...`, which must pass or miss its tolerance (exit 0 or 1).
fn run(args: &[&str]) {
    let out = formation(args);
    assert!(
        matches!(out.status.code(), Some(0 | 1)),
        "{args:?}: {}",
        text(&out.stderr)
    );
}

#[test]
fn a_deterministic_launch_with_bodies_is_simulate_byte_for_byte_across_kills() {
    for group in ["SE2", "SE3"] {
        let dir = TestDir::new("bodies-launch");
        let file = dir.path("bodies.toml");
        std::fs::write(&file, every_part(group)).expect("scenario");
        let file = file.to_str().unwrap().to_string();
        let simulated = dir.path("simulate");
        run(&["simulate", &file, "--out", simulated.to_str().unwrap()]);
        for (i, kills) in [
            vec![],
            vec!["--kill", "v2@1.0", "--kill", "v3@2.5", "--kill", "v4@4.99"],
            vec!["--kill", "reference@2.0", "--kill", "monitor@3.0"],
        ]
        .into_iter()
        .enumerate()
        {
            let launched = dir.path(&format!("launch-{i}"));
            let mut args = vec!["launch", &file, "--out", launched.to_str().unwrap()];
            args.extend(kills.iter().copied());
            run(&args);
            for name in ["trajectory.csv", "plant.csv"] {
                let a = std::fs::read(simulated.join(name)).expect("simulate's file");
                let b = std::fs::read(launched.join(name)).expect("launch's file");
                assert!(a == b, "{group} {kills:?}: {name} differs from simulate's");
            }
            let report: serde_json::Value = serde_json::from_str(
                &std::fs::read_to_string(launched.join("report.json")).expect("report"),
            )
            .expect("json");
            let restarts: u64 = report["vehicles"]
                .as_array()
                .expect("vehicles")
                .iter()
                .map(|v| v["restarts"].as_u64().unwrap_or(0))
                .sum();
            if i == 1 {
                assert_eq!(restarts, 3, "{group}: {report}");
            }
        }
    }
}

#[test]
fn a_realtime_launch_with_bodies_records_them_and_judges_the_true_poses_across_a_kill() {
    let dir = TestDir::new("bodies-realtime");
    // Example 3's tree with lag, noise, a delay and limits: v2 misses on purpose.
    let file = scenario("plant-lag-noise.toml");
    let sim = simulate(&dir, "plant-lag-noise.toml");
    assert_eq!(sim.status.code(), Some(1), "{}", text(&sim.stderr));
    let simulated = report(&dir);
    let out_dir = dir.path("realtime");
    let out = formation(&[
        "launch",
        file.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
        "--mode",
        "realtime",
        "--speed",
        "4",
        "--kill",
        "v3@2",
    ]);
    let stderr = text(&out.stderr);
    // The same verdict as simulate: v2 misses.
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    let written = std::fs::read_to_string(out_dir.join("report.json")).expect("report.json");
    let launched: serde_json::Value = serde_json::from_str(&written).expect("json");
    assert_eq!(launched["mode"], "realtime");
    let vehicles = |r: &serde_json::Value| r["vehicles"].as_array().unwrap().clone();
    for (l, s) in vehicles(&launched).iter().zip(vehicles(&simulated).iter()) {
        let id = l["id"].as_str().unwrap();
        assert_eq!(l["passed"], s["passed"], "{id}: {l}\n{s}");
        // The true error (from the published commands) and the measured one, each
        // near simulate's: a realtime vehicle may take its parent's state a step
        // older, and v3 coasted with its last command while it was down.
        for key in ["terminal_error", "measured_terminal_error"] {
            let (a, b) = (l[key].as_f64().unwrap(), s[key].as_f64().unwrap());
            assert!(
                (a - b).abs() <= 0.05 * b.abs() + 1e-6,
                "{id} {key}: realtime {a}, simulate {b}"
            );
        }
    }
    let v3 = vehicles(&launched)
        .into_iter()
        .find(|v| v["id"] == "v3")
        .unwrap();
    assert_eq!(v3["restarts"], 1, "{v3}");
    // plant.csv: each vehicle's measured pose and applied twist at every step.
    let plant = std::fs::read_to_string(out_dir.join("plant.csv")).expect("plant.csv");
    let simulated_plant = std::fs::read_to_string(dir.path("run/plant.csv")).expect("plant.csv");
    assert_eq!(
        plant.lines().next(),
        Some("step,t,id,mx,my,mtheta,ux,uy,uomega")
    );
    assert_eq!(plant.lines().count(), simulated_plant.lines().count());
    assert!(
        plant.lines().count() > 4 * 500,
        "{} lines",
        plant.lines().count()
    );
    assert!(
        std::fs::read_to_string(out_dir.join("plane.svg"))
            .unwrap()
            .contains("class=\"measured\""),
        "no measured paths in the figure"
    );
    // `replay` recomputes laws, not bodies: it says so and writes nothing.
    let replay_dir = dir.path("replayed");
    let replayed = formation(&[
        "replay",
        out_dir.to_str().unwrap(),
        "--out",
        replay_dir.to_str().unwrap(),
    ]);
    let said = text(&replayed.stderr);
    assert_eq!(replayed.status.code(), Some(2), "{said}");
    assert!(said.contains("bodies"), "{said}");
    assert!(!replay_dir.exists());
}

#[test]
fn a_run_without_bodies_into_the_folder_of_one_with_them_leaves_no_plant_file() {
    let dir = TestDir::new("bodies-rerun");
    let folder = dir.path("run");
    let bodies = scenario("remark-4-disturbance.toml");
    let ideal = scenario("paper-example-1.toml");
    run(&[
        "simulate",
        bodies.to_str().unwrap(),
        "--out",
        folder.to_str().unwrap(),
    ]);
    assert!(folder.join("plant.csv").exists());
    run(&[
        "simulate",
        ideal.to_str().unwrap(),
        "--out",
        folder.to_str().unwrap(),
    ]);
    assert!(
        !folder.join("plant.csv").exists(),
        "the previous run's plant.csv stayed"
    );
}

#[test]
fn bodies_across_hosts_are_simulate_byte_for_byte() {
    let dir = TestDir::new("bodies-hosts");
    let base = std::fs::read_to_string(scenario("two-hosts.toml")).expect("scenario");
    let at = base.find("[[vehicles]]").expect("a vehicle");
    let text = format!(
        "{}[plant]\nlag = 0.05\npose_noise = {{ x = 0.001, y = 0.001, theta = 0.001 }}\n\
         process_noise = {{ vx = 0.01, vy = 0.0, omega = 0.01 }}\ndelay_steps = 2\n\
         compensate_delay = true\ndropout = 0.05\nseed = 3\n\n{}",
        &base[..at],
        &base[at..]
    );
    let file = dir.path("hosts.toml");
    std::fs::write(&file, text).expect("write");
    let (sim, launched) = (dir.path("sim"), dir.path("launch"));
    run(&[
        "simulate",
        file.to_str().unwrap(),
        "--out",
        sim.to_str().unwrap(),
    ]);
    // Every host on this machine, over mutual TLS on loopback.
    run(&[
        "launch",
        file.to_str().unwrap(),
        "--out",
        launched.to_str().unwrap(),
    ]);
    for name in ["trajectory.csv", "plant.csv"] {
        let a = std::fs::read(sim.join(name)).expect("simulate's file");
        let b = std::fs::read(launched.join(name)).expect("the launch's file");
        assert!(
            a == b,
            "{name} of the two-host launch differs from simulate's"
        );
    }
}
