//! `formation simulate` on SE(3) scenario files, as a user runs it: the outputs it
//! writes (trajectory.csv with the SE(3) columns, report.json with its group, plane.svg
//! with its top and side views, states.svg, error.svg; the figures of docs/ are this
//! run's; run.mcap with `--mcap`: tests/mcap_records.rs) and what `check` says of an
//! SE(3) file. Launches of SE(3) files: tests/launch_se3.rs.

mod common;

use common::*;

const HEADER: &str = "step,t,id,x,y,z,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz";

#[test]
fn simulate_runs_se3_helix_4_and_writes_the_se3_record() {
    let dir = TestDir::new("se3-simulate");
    let out_dir = dir.path("helix");
    let file = scenario("se3-helix-4.toml");
    let out = formation(&[
        "simulate",
        file.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert_eq!(code(&out), 0, "{}\n{}", stdout(&out), stderr(&out));
    assert!(
        stdout(&out).contains("4 of 4 vehicles within tolerance"),
        "{}",
        stdout(&out)
    );
    assert!(
        !stderr(&out).contains("SE(2) runs only"),
        "{}",
        stderr(&out)
    );
    let csv = std::fs::read_to_string(out_dir.join("trajectory.csv")).expect("trajectory.csv");
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some(HEADER));
    // t0 = 0 to t_end = 10 by 0.01: 1001 steps of the reference and four vehicles.
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 1001 * 5);
    for row in &rows {
        let fields: Vec<&str> = row.split(',').collect();
        assert_eq!(fields.len(), 16, "{row}");
        let qw: f64 = fields[6].parse().expect("qw");
        assert!(qw >= 0.0 && !fields[6].starts_with('-'), "{row}");
    }
    assert!(rows[0].starts_with("0,0,reference,0,0,0,"), "{}", rows[0]);
    let report = json(&out_dir.join("report.json"));
    assert_eq!(report["group"], "SE3");
    assert_eq!(report["passed"], true);
    let v4 = vehicle(&report, "v4");
    assert_eq!(v4["parent"], "v3");
    assert_eq!(v4["desired"]["z"], 0.0);
    assert_eq!(v4["desired"]["qw"], 1.0);
    assert!(v4["terminal_error"].as_f64().unwrap() < 1e-3);
    let text = std::fs::read_to_string(out_dir.join("report.json")).unwrap();
    assert!(text.starts_with("{\n  \"group\": \"SE3\",\n"), "{text}");
    assert!(out_dir.join("error.svg").is_file());
    let plane = std::fs::read_to_string(out_dir.join("plane.svg")).expect("plane.svg");
    assert!(
        plane.contains(">Top view (x-y)</text>") && plane.contains(">Side view (x-z)</text>"),
        "both views"
    );
    // Every agent's path in each view: the reference and four vehicles, twice.
    assert_eq!(plane.matches("class=\"traj\"").count(), 2 * 5);
    let states = std::fs::read_to_string(out_dir.join("states.svg")).expect("states.svg");
    assert!(states.contains(">yaw \u{3c8}</text>") && states.contains(">v<tspan"));
    // Six panels per row: 5 lines in the input and configuration rows, 4 relative.
    assert_eq!(states.matches("class=\"series\"").count(), 6 * (5 + 5 + 4));
    // docs/ shows this run's figures (copied from such a run).
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    for (name, text) in [("plane", &plane), ("states", &states)] {
        let shown = root.join(format!("docs/se3-helix-4-{name}.svg"));
        let shown = std::fs::read_to_string(&shown).expect("the figure in docs/");
        assert!(
            &shown == text,
            "docs/se3-helix-4-{name}.svg is not this run's {name}.svg: copy it again"
        );
    }
}

#[test]
fn an_se2_report_has_no_group_key_as_before() {
    let dir = TestDir::new("se2-no-group");
    let out_dir = simulated(&scenario("paper-example-1.toml"), &dir);
    let text = std::fs::read_to_string(out_dir.join("report.json")).unwrap();
    assert!(!text.contains("\"group\""), "{text}");
    let csv = std::fs::read_to_string(out_dir.join("trajectory.csv")).unwrap();
    assert_eq!(csv.lines().next(), Some("step,t,id,x,y,theta,vx,vy,omega"));
}

#[test]
fn check_describes_an_se3_file_and_its_memory() {
    let out = formation(&["check", scenario("se3-geodesic.toml").to_str().unwrap()]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let text = stdout(&out);
    assert!(
        text.contains(": ok: SE3, 2 vehicles, depth 1, geodesic law (exact)"),
        "{text}"
    );
    assert!(
        text.contains("for simulate,")
            && text.contains("for the monitor of a deterministic launch"),
        "{text}"
    );
}
