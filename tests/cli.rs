//! The command line: exit codes, errors that name file, place and problem, and the
//! outputs of `simulate`.

mod common;

use common::*;

#[test]
fn check_accepts_the_paper_examples() {
    for example in [
        "paper-example-1.toml",
        "paper-example-2.toml",
        "paper-example-3.toml",
    ] {
        let out = formation(&["check", scenario(example).to_str().unwrap()]);
        assert_eq!(code(&out), 0, "{example}: {}", stderr(&out));
        assert!(stdout(&out).contains("ok"), "{}", stdout(&out));
    }
    let out = formation(&["check", scenario("paper-example-2.toml").to_str().unwrap()]);
    assert!(
        stdout(&out).contains("0.1149") && stdout(&out).contains("0.2111"),
        "{}",
        stdout(&out)
    );
}

#[test]
fn bad_scenarios_exit_2_naming_file_line_and_key_and_write_nothing() {
    let dir = TestDir::new("bad");
    let good = std::fs::read_to_string(scenario("paper-example-1.toml")).unwrap();
    let cases = [
        ("dt = 0.01", "dt = -0.01", "dt"),
        ("parent = \"reference\"", "parent = \"nobody\"", "nobody"),
        ("tf = 5.0", "tf = 5.0\nspeed = 3", "speed"),
    ];
    for (i, (from, to, named)) in cases.iter().enumerate() {
        assert!(good.contains(from), "the example no longer contains {from}");
        let file = dir.path(&format!("bad{i}.toml"));
        std::fs::write(&file, good.replacen(from, to, 1)).unwrap();
        let out_dir = dir.path(&format!("out{i}"));
        for command in ["check", "simulate", "launch"] {
            let mut args = vec![command, file.to_str().unwrap()];
            if command != "check" {
                args.extend(["--out", out_dir.to_str().unwrap()]);
            }
            let out = formation(&args);
            let err = stderr(&out);
            assert_eq!(code(&out), 2, "{command} {to}: {err}");
            assert!(
                err.contains(file.to_str().unwrap()),
                "{command}: message must name the file: {err}"
            );
            assert!(
                err.contains(named),
                "{command}: message must name {named}: {err}"
            );
            let line = good
                .replacen(from, to, 1)
                .lines()
                .position(|l| l.contains(named))
                .unwrap()
                + 1;
            assert!(
                err.contains(&format!(":{line}:")),
                "{command}: message must give line {line}: {err}"
            );
            assert!(!err.contains("panicked"), "{err}");
            assert!(
                !out_dir.exists(),
                "{command} wrote outputs for a bad scenario"
            );
        }
    }
}

#[test]
fn unreadable_file_and_bad_usage_exit_2() {
    let out = formation(&["simulate", "/nonexistent/scenario.toml"]);
    assert_eq!(code(&out), 2);
    assert!(
        stderr(&out).contains("/nonexistent/scenario.toml"),
        "{}",
        stderr(&out)
    );
    // The cause is said once, not once by the message and again as its source.
    assert_eq!(
        stderr(&out).matches("No such file or directory").count(),
        1,
        "{}",
        stderr(&out)
    );
    assert_eq!(code(&formation(&["simulate"])), 2);
    assert_eq!(code(&formation(&["no-such-command"])), 2);
    let example = scenario("paper-example-1.toml");
    let out = formation(&["launch", example.to_str().unwrap(), "--speed", "0"]);
    assert_eq!(code(&out), 2, "{}", stderr(&out));
}

#[test]
fn simulate_writes_every_output_and_passes_the_paper_examples() {
    let dir = TestDir::new("simulate");
    for example in [
        "paper-example-1.toml",
        "paper-example-2.toml",
        "paper-example-3.toml",
    ] {
        let out_dir = dir.path(example);
        let out = formation(&[
            "simulate",
            scenario(example).to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
        ]);
        assert_eq!(code(&out), 0, "{example}: {}", stderr(&out));
        let report = json(&out_dir.join("report.json"));
        assert_eq!(report["passed"], true);
        assert_eq!(report["mode"], "simulate");
        for v in report["vehicles"].as_array().unwrap() {
            let e = v["terminal_error"].as_f64().unwrap();
            assert!(e < 1e-3, "{example} {}: terminal error {e}", v["id"]);
            assert_eq!(v["restarts"], 0);
        }
        let csv = std::fs::read_to_string(out_dir.join("trajectory.csv")).unwrap();
        let mut lines = csv.lines();
        assert_eq!(lines.next(), Some("step,t,id,x,y,theta,vx,vy,omega"));
        let agents = report["vehicles"].as_array().unwrap().len() + 1;
        assert_eq!(
            lines.count(),
            1001 * agents,
            "{example}: one row per agent per step"
        );
        for plot in ["plane.svg", "states.svg", "error.svg"] {
            let svg = std::fs::read_to_string(out_dir.join(plot)).unwrap();
            assert!(
                svg.starts_with("<svg") || svg.starts_with("<?xml"),
                "{plot}"
            );
            assert!(svg.trim_end().ends_with("</svg>"), "{plot}");
        }
    }
}

#[test]
fn example_2_holds_the_formation_without_lateral_velocity() {
    // Theorem 3: with the eq. 31 headings the held formation needs no vy. Example 1's
    // headings (theta* = 0) do need it. Compare the two after tf.
    let dir = TestDir::new("lateral");
    let lateral = |example: &str| -> Vec<f64> {
        let out_dir = dir.path(example);
        let out = formation(&[
            "simulate",
            scenario(example).to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
        ]);
        assert_eq!(code(&out), 0);
        let report = json(&out_dir.join("report.json"));
        report["vehicles"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v["max_lateral_after_tf"].as_f64().unwrap())
            .collect()
    };
    let (holonomic, nonholonomic) = (
        lateral("paper-example-1.toml"),
        lateral("paper-example-2.toml"),
    );
    for (h, n) in holonomic.iter().zip(&nonholonomic) {
        assert!(*h > 0.1, "example 1 needs lateral velocity, got {h}");
        assert!(*n < 0.01 * h, "example 2 lateral {n} vs example 1 {h}");
    }
}

#[test]
fn tolerance_not_met_exits_1() {
    let dir = TestDir::new("tolerance");
    let text = std::fs::read_to_string(scenario("paper-example-1.toml")).unwrap();
    assert!(text.contains("tolerance = 1e-3"));
    let file = dir.path("tight.toml");
    std::fs::write(&file, text.replace("tolerance = 1e-3", "tolerance = 1e-9")).unwrap();
    let out = formation(&[
        "simulate",
        file.to_str().unwrap(),
        "--out",
        dir.path("out").to_str().unwrap(),
    ]);
    assert_eq!(code(&out), 1, "{}", stderr(&out));
    assert!(stdout(&out).contains("FAILED"));
}

/// `formation-agent` (the executable of the reference, the vehicles and the monitor,
/// which the launcher starts) refuses what it is not for with exit 2, naming why:
/// no arguments, a configuration of another agent than `--role`/`--id` say, and a
/// gateway's (which runs as `formation agent`).
#[test]
fn formation_agent_refuses_bad_usage_and_a_gateway_with_exit_2() {
    use formation_agents::{AgentConfig, Mode, Role};
    let agent = std::path::Path::new(FORMATION).with_file_name("formation-agent");
    let run = |args: &[&str]| {
        std::process::Command::new(&agent)
            .args(args)
            .output()
            .expect("run formation-agent")
    };
    let out = run(&[]);
    assert_eq!(code(&out), 2, "{}", stderr(&out));
    assert!(stderr(&out).contains("--role"), "{}", stderr(&out));
    let dir = TestDir::new("agent-usage");
    let config = |role, id: &str| {
        AgentConfig::new(
            role,
            id,
            "run",
            scenario("paper-example-1.toml"),
            Mode::Deterministic,
            dir.path("out"),
        )
        .encode()
    };
    let out = run(&[
        "--role",
        "vehicle",
        "--id",
        "v2",
        "--config",
        &config(Role::Vehicle, "v1"),
    ]);
    assert_eq!(code(&out), 2, "{}", stderr(&out));
    assert!(
        stderr(&out).contains("--role vehicle --id v2: the configuration is of the vehicle v1"),
        "{}",
        stderr(&out)
    );
    let gateway = config(Role::Gateway, "gateway-h1");
    let out = run(&[
        "--role",
        "gateway",
        "--id",
        "gateway-h1",
        "--config",
        &gateway,
    ]);
    assert_eq!(code(&out), 2, "{}", stderr(&out));
    assert!(
        stderr(&out).contains("a gateway runs as `formation agent`"),
        "{}",
        stderr(&out)
    );
    assert!(
        !dir.path("out").exists(),
        "formation-agent wrote its outputs"
    );
}

/// A `formation` without a `formation-agent` of its build beside it (copied alone, or
/// rebuilt alone by `cargo run`) starts every agent as `formation agent`, and the run
/// is the same: its trajectory byte for byte that of a launch from the build folder.
#[test]
fn a_formation_alone_runs_its_agents_as_formation_agent_and_the_run_is_the_same() {
    let dir = TestDir::new("formation-alone");
    let alone = dir.path("bin/formation");
    std::fs::create_dir_all(alone.parent().unwrap()).unwrap();
    std::fs::copy(FORMATION, &alone).expect("copy formation");
    let file = scenario("paper-example-1.toml");
    // A launch that passed: what it said on stderr, and its trajectory.
    let launch = |exe: &std::path::Path, out: &str| {
        let out = dir.path(out);
        let result = std::process::Command::new(exe)
            .args(["launch", file.to_str().unwrap(), "--out"])
            .arg(&out)
            .output()
            .expect("launch");
        assert_eq!(code(&result), 0, "{}", stderr(&result));
        let trajectory = std::fs::read(out.join("trajectory.csv")).expect("trajectory.csv");
        (stderr(&result), trajectory)
    };
    // A stale formation-agent beside it (here: one that says another build) is named,
    // and not started.
    let stale = dir.path("bin/formation-agent");
    std::fs::write(
        &stale,
        "#!/bin/sh\necho 'formation-agent 0.0.0 (build 0)'\n",
    )
    .unwrap();
    {
        use std::os::unix::fs::PermissionsExt as _;
        std::fs::set_permissions(&stale, std::fs::Permissions::from_mode(0o700)).unwrap();
    }
    let (said, stale_run) = launch(&alone, "stale");
    assert!(
        said.contains("formation-agent is not of this build"),
        "{said}"
    );
    std::fs::remove_file(&stale).unwrap();
    let (_, from_alone) = launch(&alone, "alone");
    let (_, from_build) = launch(std::path::Path::new(FORMATION), "build");
    assert!(from_alone == from_build, "the trajectories differ");
    assert!(stale_run == from_build, "the trajectories differ");
}
