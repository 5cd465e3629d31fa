//! A run too large for the memory this process may use is refused up front with exit
//! code 2 and the estimate, instead of dying of SIGABRT half-way (issue #8: 10,000,000
//! steps under a 1 GB address-space limit gave exit 134).

mod common;

use common::*;
use rustix::process::{Resource, Rlimit, setrlimit};
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const ONE_GB: u64 = 1_000_000_000;

/// `formation ARGS` with its address space limited to `bytes` (RLIMIT_AS, as
/// `prlimit --as` sets it).
fn formation_limited(args: &[&str], bytes: u64) -> Output {
    formation_with_limit(args, Resource::As, bytes)
}

/// `formation ARGS` with `resource` limited to `bytes` (soft and hard).
fn formation_with_limit(args: &[&str], resource: Resource, bytes: u64) -> Output {
    let mut cmd = Command::new(FORMATION);
    cmd.args(args);
    let limit = Rlimit {
        current: Some(bytes),
        maximum: Some(bytes),
    };
    // SAFETY: setrlimit is one system call (async-signal-safe), nothing allocates.
    unsafe {
        cmd.pre_exec(move || Ok(setrlimit(resource, limit)?));
    }
    cmd.output().expect("running formation")
}

/// Example 3 (5 agents) run to t_end = 100000: 10,000,001 steps, the most a scenario
/// may have, about 2.6 GiB of trajectory.
fn ten_million_steps(dir: &Path) -> PathBuf {
    example_3_until(dir, "100000.0")
}

fn example_3_until(dir: &Path, t_end: &str) -> PathBuf {
    let text = std::fs::read_to_string(scenario("paper-example-3.toml")).expect("example 3");
    assert!(text.contains("t_end = 10.0"));
    let file = dir.join("long.toml");
    std::fs::write(
        &file,
        text.replace("t_end = 10.0", &format!("t_end = {t_end}")),
    )
    .expect("write");
    file
}

#[test]
fn check_accepts_ten_million_steps() {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = ten_million_steps(dir.path());
    let out = formation(&["check", file.to_str().unwrap()]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert!(stdout(&out).contains("10000000 steps"), "{}", stdout(&out));
    assert!(
        stdout(&out).contains("memory: about 2.6 GiB for simulate, 3.5 GiB for the monitor"),
        "check tells the estimate: {}",
        stdout(&out)
    );
}

#[test]
fn simulate_launch_and_study_refuse_a_run_that_cannot_fit_with_the_estimate() {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = ten_million_steps(dir.path());
    let out_dir = dir.path().join("out");
    for (command, estimate, per) in [
        ("simulate", "2.6 GiB", "x 56 bytes"),
        ("launch", "3.5 GiB", "x 73 bytes"),
        ("study", "2.6 GiB", "x 56 bytes"),
    ] {
        let out = formation_limited(
            &[
                command,
                file.to_str().unwrap(),
                "--out",
                out_dir.to_str().unwrap(),
            ],
            ONE_GB,
        );
        let err = stderr(&out);
        assert_eq!(code(&out), 2, "{command}: {err}");
        assert!(
            err.contains(file.to_str().unwrap()),
            "{command}: names the file: {err}"
        );
        assert!(
            err.contains(&format!("needs about {estimate}")),
            "{command}: {err}"
        );
        assert!(
            err.contains(&format!("5 agents x 10000001 steps {per}")),
            "{command}: {err}"
        );
        assert!(
            err.contains("RLIMIT_AS"),
            "{command}: names the limit: {err}"
        );
        assert!(!out_dir.exists(), "{command}: no output folder on exit 2");
    }
}

#[test]
fn a_run_that_fits_under_the_same_limit_still_runs() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out_dir = dir.path().join("out");
    let example = scenario("paper-example-3.toml");
    let out = formation_limited(
        &[
            "simulate",
            example.to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
        ],
        ONE_GB,
    );
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    assert!(out_dir.join("report.json").exists());
}

#[test]
fn memory_that_runs_out_despite_the_estimate_is_exit_3_not_an_abort() {
    // RLIMIT_DATA (private memory) is not one of the limits the estimate is checked
    // against, so the check passes (about 300 MB, 400 MB for the monitor) and the
    // trajectory (5 arrays of 53 MiB, 70 MiB in the monitor) cannot be had under
    // 200 MB, deterministically. Before: SIGABRT (exit 134).
    let dir = tempfile::tempdir().expect("temp dir");
    let file = example_3_until(dir.path(), "10000.0");
    for command in ["simulate", "launch"] {
        let out_dir = dir.path().join(command);
        let out = formation_with_limit(
            &[
                command,
                file.to_str().unwrap(),
                "--out",
                out_dir.to_str().unwrap(),
            ],
            Resource::Data,
            200_000_000,
        );
        let err = stderr(&out);
        assert_eq!(code(&out), 3, "{command}: {err}");
        assert!(
            err.contains("out of memory: cannot allocate") && err.contains("for the trajectory"),
            "{command}: says what could not be had: {err}"
        );
        assert!(
            !out_dir.join("report.json").exists(),
            "{command}: no report"
        );
    }
}
