//! A run too large for the memory this process may use is refused up front with exit
//! code 2 and the estimate, instead of dying of SIGABRT half-way (issue #8: 10,000,000
//! steps under a 1 GB address-space limit gave exit 134).

mod common;

use common::*;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const ONE_GB: u64 = 1_000_000_000;

/// `formation ARGS` with its address space limited to `bytes` (RLIMIT_AS, as
/// `prlimit --as` sets it).
fn formation_limited(args: &[&str], bytes: u64) -> Output {
    let mut cmd = Command::new(FORMATION);
    cmd.args(args);
    // SAFETY: setrlimit is async-signal-safe; nothing else runs in the child.
    unsafe {
        cmd.pre_exec(move || {
            let limit = libc::rlimit {
                rlim_cur: bytes,
                rlim_max: bytes,
            };
            if libc::setrlimit(libc::RLIMIT_AS, &limit) == 0 {
                Ok(())
            } else {
                Err(std::io::Error::last_os_error())
            }
        });
    }
    cmd.output().expect("running formation")
}

/// Example 3 (5 agents) run to t_end = 100000: 10,000,001 steps, the most a scenario
/// may have, about 2.6 GiB of trajectory.
fn ten_million_steps(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(scenario("paper-example-3.toml")).expect("example 3");
    assert!(text.contains("t_end = 10.0"));
    let file = dir.join("long.toml");
    std::fs::write(&file, text.replace("t_end = 10.0", "t_end = 100000.0")).expect("write");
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
fn simulate_and_launch_refuse_a_run_that_cannot_fit_with_the_estimate() {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = ten_million_steps(dir.path());
    let out_dir = dir.path().join("out");
    for (command, estimate, per) in [
        ("simulate", "2.6 GiB", "x 56 bytes"),
        ("launch", "3.5 GiB", "x 73 bytes"),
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
