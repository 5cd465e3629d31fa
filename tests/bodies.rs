//! Vehicles with bodies through the real binary: `check` prints each body and warns
//! where a law asks for more than `max_twist`; `simulate` writes plant.csv and the
//! report's body figures; scenarios without bodies write neither.

mod common;

use common::{TestDir, formation, scenario};

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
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
    let file = scenario("plant-lag-noise.toml");
    let run = dir.path("run");
    let out = formation(&[
        "simulate",
        file.to_str().unwrap(),
        "--out",
        run.to_str().unwrap(),
    ]);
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
}

#[test]
fn a_scenario_without_bodies_writes_no_plant_file_and_no_body_figures() {
    let dir = TestDir::new("bodies-none");
    let file = scenario("paper-example-1.toml");
    let run = dir.path("run");
    let out = formation(&[
        "simulate",
        file.to_str().unwrap(),
        "--out",
        run.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(!dir.path("run/plant.csv").exists());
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

#[test]
fn launch_refuses_bodies_it_cannot_carry_yet_and_changes_nothing() {
    let dir = TestDir::new("bodies-launch");
    let file = scenario("remark-4-disturbance.toml");
    let run = dir.path("run");
    let out = formation(&[
        "launch",
        file.to_str().unwrap(),
        "--out",
        run.to_str().unwrap(),
    ]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("remark-4-disturbance.toml"), "{stderr}");
    assert!(stderr.contains("bodies"), "{stderr}");
    assert!(!run.exists(), "the launch made its folder");
}
