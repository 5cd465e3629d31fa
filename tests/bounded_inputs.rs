//! A scenario path that is not a regular file, or a file over the size limit, is
//! refused at once with exit code 2, naming the file and the problem, before anything
//! unbounded is read from it (issue #8: `formation check /dev/zero` read until memory
//! ran out, and a FIFO without a writer blocked forever).

mod common;

use common::*;
use formation_runtime::scenario::MAX_SCENARIO_BYTES;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Runs `formation ARGS` and kills it if it is still running after `limit` (a safety
/// net so that a regression hangs no test; the assertions are on the exit code).
fn formation_within(args: &[&str], limit: Duration) -> Output {
    let mut child = Command::new(FORMATION)
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("running formation");
    let began = Instant::now();
    while child.try_wait().expect("waiting").is_none() {
        if began.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("formation {args:?} still running after {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    child.wait_with_output().expect("output")
}

fn assert_refused(path: &Path, problem: &str) {
    let p = path.to_str().expect("utf-8 path");
    for command in ["check", "simulate"] {
        let out_dir = path.with_extension("out");
        let mut args = vec![command, p];
        let out_str = out_dir.to_str().expect("utf-8 path").to_string();
        if command == "simulate" {
            args.extend(["--out", &out_str]);
        }
        let out = formation_within(&args, Duration::from_secs(60));
        let err = stderr(&out);
        assert_eq!(code(&out), 2, "{command} {p}: {err}");
        assert!(
            err.contains(p),
            "{command} {p}: the message names the file: {err}"
        );
        assert!(
            err.contains(problem),
            "{command} {p}: expected {problem:?}: {err}"
        );
        assert!(
            !out_dir.exists(),
            "{command} {p}: no output folder on bad input"
        );
    }
}

#[test]
fn dev_zero_is_refused_as_a_device() {
    assert_refused(
        Path::new("/dev/zero"),
        "not a regular file (a character device)",
    );
}

#[test]
fn a_fifo_without_a_writer_is_refused_without_blocking() {
    let dir = tempfile::tempdir().expect("temp dir");
    let fifo = dir.path().join("scenario.toml");
    let status = Command::new("mkfifo").arg(&fifo).status().expect("mkfifo");
    assert!(status.success(), "mkfifo failed");
    assert_refused(&fifo, "not a regular file (a FIFO)");
}

#[test]
fn a_directory_is_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    let sub = dir.path().join("scenario.toml");
    std::fs::create_dir(&sub).expect("mkdir");
    assert_refused(&sub, "not a regular file (a directory)");
}

#[test]
fn a_file_over_the_size_limit_is_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    let big = dir.path().join("big.toml");
    // 17 MiB of comment lines: valid TOML, so only the size can be what is refused.
    let line = format!("#{}\n", "x".repeat(1023));
    let text = line.repeat(17 * 1024);
    assert!(text.len() as u64 > MAX_SCENARIO_BYTES);
    std::fs::write(&big, text).expect("writing 17 MiB");
    assert_refused(
        &big,
        &format!("larger than the limit of {MAX_SCENARIO_BYTES} bytes"),
    );
}

#[test]
fn a_scenario_of_ordinary_size_is_still_read() {
    let out = formation(&["check", scenario("paper-example-1.toml").to_str().unwrap()]);
    assert_eq!(code(&out), 0, "{}", stderr(&out));
}
