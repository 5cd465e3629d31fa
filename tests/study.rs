//! `formation study` through the real binary: every combination of seeds, varied keys
//! and laws runs; each run is the `simulate` of its scenario; bad keys and values are
//! refused before anything runs.

mod common;

use common::{TestDir, formation, scenario};

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

#[test]
fn a_study_runs_every_combination_and_each_run_is_its_simulate() {
    let dir = TestDir::new("study");
    let file = scenario("remark-4-disturbance.toml");
    let out = dir.path("study");
    let r = formation(&[
        "study",
        file.to_str().unwrap(),
        "--seeds",
        "3..6",
        "--vary",
        "plant.pose_noise.x=0.0001,0.001",
        "--law",
        "switching,geodesic",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stdout = text(&r.stdout);
    assert!(
        matches!(r.status.code(), Some(0 | 1)),
        "{stdout}{}",
        text(&r.stderr)
    );
    // The table: a row per combination (2 values x 2 laws) with its 3 runs.
    let rows: Vec<&str> = stdout
        .lines()
        .filter(|l| l.starts_with("switching") || l.starts_with("geodesic"))
        .collect();
    assert_eq!(rows.len(), 4, "{stdout}");
    assert!(
        rows.iter()
            .all(|r| r.split_whitespace().nth(2) == Some("3")),
        "{stdout}"
    );
    let csv = std::fs::read_to_string(out.join("study.csv")).expect("study.csv");
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some(
            "seed,law,plant.pose_noise.x,id,terminal_error,measured_terminal_error,peak_twist,saturated_s,passed"
        )
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    // 3 seeds x 2 values x 2 laws x 2 vehicles.
    assert_eq!(rows.len(), 24);
    let svg = std::fs::read_to_string(out.join("study.svg")).expect("study.svg");
    assert!(
        svg.starts_with("<svg") || svg.contains("<svg"),
        "not an SVG"
    );
    assert!(svg.contains("switching") && svg.contains("geodesic"));
    // One run against `simulate` of its scenario: seed 4, x noise 0.001, geodesic.
    let row = rows
        .iter()
        .find(|r| r[0] == "4" && r[1] == "geodesic" && r[2] == "0.001" && r[3] == "v2")
        .expect("the run's row");
    let one = std::fs::read_to_string(&file)
        .expect("scenario")
        .replacen("kind = \"switching\"", "kind = \"geodesic\"", 1)
        .replacen(
            "[plant]\n",
            "[plant]\nseed = 4\npose_noise = { x = 0.001 }\n",
            1,
        );
    let one_file = dir.path("one.toml");
    std::fs::write(&one_file, one).expect("write");
    let sim = dir.path("sim");
    let r = formation(&[
        "simulate",
        one_file.to_str().unwrap(),
        "--out",
        sim.to_str().unwrap(),
    ]);
    assert!(
        matches!(r.status.code(), Some(0 | 1)),
        "{}",
        text(&r.stderr)
    );
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(sim.join("report.json")).expect("report"))
            .expect("json");
    let v2 = &report["vehicles"][1];
    assert_eq!(v2["id"], "v2");
    let simulated: f64 = v2["terminal_error"].as_f64().expect("error");
    let studied: f64 = row[4].parse().expect("a number");
    assert_eq!(studied.to_bits(), simulated.to_bits(), "{row:?} vs {v2}");
    // Noise makes seeds differ.
    let errors: Vec<&str> = rows
        .iter()
        .filter(|r| r[1] == "geodesic" && r[2] == "0.001" && r[3] == "v2")
        .map(|r| r[4])
        .collect();
    assert_eq!(errors.len(), 3);
    assert!(
        errors[0] != errors[1] && errors[1] != errors[2],
        "{errors:?}"
    );
}

#[test]
fn bad_keys_values_and_laws_are_refused_before_anything_runs() {
    let dir = TestDir::new("study-bad");
    let file = scenario("paper-example-1.toml");
    let out = dir.path("study");
    for (flags, expect) in [
        (vec!["--vary", "plant.lagg=0.1"], "unknown key `lagg`"),
        (vec!["--vary", "plant.lag=-1"], "plant.lag = -1"),
        (
            vec!["--vary", "vehicles.v9.plant.lag=0.1"],
            "no vehicle has id \"v9\"",
        ),
        (vec!["--vary", "dt=0.013"], "dt=0.013"),
        (vec!["--vary", "plant.lag"], "KEY=V1,V2"),
        (vec!["--law", "smooth"], "smooth:TAU"),
        (vec!["--law", "pid"], "laws are switching"),
        (vec!["--seeds", "5..5"], "holds no seed"),
    ] {
        let mut args = vec![
            "study",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend(flags.iter().copied());
        let r = formation(&args);
        let stderr = text(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{flags:?}: {stderr}");
        assert!(stderr.contains(expect), "{flags:?}: {stderr}");
        assert!(!out.exists(), "{flags:?} made the output folder");
    }
}

#[test]
fn a_study_into_the_folder_of_another_leaves_none_of_its_files() {
    let dir = TestDir::new("study-rerun");
    let file = scenario("paper-example-1.toml");
    let out = dir.path("study");
    let with_figure = formation(&[
        "study",
        file.to_str().unwrap(),
        "--seeds",
        "0..2",
        "--vary",
        "plant.lag=0,0.01",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(
        with_figure.status.code(),
        Some(0),
        "{}",
        text(&with_figure.stderr)
    );
    assert!(out.join("study.svg").exists());
    // No numeric key, no figure: the previous study's must not stay.
    let without = formation(&[
        "study",
        file.to_str().unwrap(),
        "--seeds",
        "0..2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(without.status.code(), Some(0), "{}", text(&without.stderr));
    assert!(
        !out.join("study.svg").exists(),
        "the previous study's figure stayed"
    );
    let csv = std::fs::read_to_string(out.join("study.csv")).expect("study.csv");
    assert_eq!(csv.lines().count(), 1 + 2 * 2, "{csv}");
}
