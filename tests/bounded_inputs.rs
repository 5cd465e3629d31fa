//! A scenario path that is not a regular file, or a file over the size limit, is
//! refused at once with exit code 2, naming the file and the problem, before anything
//! unbounded is read from it (issue #8: `formation check /dev/zero` read until memory
//! ran out, and a FIFO without a writer blocked forever); and a scenario whose numbers
//! are finite but beyond their bounds is refused as well (issue 18: `x = 1e300` passed
//! `check`, then `simulate` wrote `"terminal_error": null`).

mod common;

use common::*;
use formation_runtime::scenario::MAX_SCENARIO_BYTES;
use std::path::Path;
use std::process::Command;
use std::time::Duration;

fn assert_refused(path: &Path, problem: &str) {
    let p = path.to_str().expect("utf-8 path");
    for command in ["check", "simulate", "launch"] {
        let out_dir = path.with_extension("out");
        let mut args = vec![command, p];
        let out_str = out_dir.to_str().expect("utf-8 path").to_string();
        if command != "check" {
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
fn a_loop_of_symbolic_links_is_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    let looped = dir.path().join("scenario.toml");
    std::os::unix::fs::symlink(&looped, &looped).expect("symlink");
    assert_refused(&looped, "a loop of symbolic links");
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

#[test]
fn a_position_of_1e300_is_refused_by_check_simulate_and_launch_naming_the_place_and_the_bound() {
    let dir = TestDir::new("bounded-1e300");
    let text = std::fs::read_to_string(scenario("paper-example-1.toml")).expect("scenario");
    let file = dir.path("far.toml");
    // The initial pose of v1, the first vehicle.
    let v1 = text.find("[[vehicles]]").expect("a vehicle");
    let at = v1 + text[v1..].find("pose = { x = ").expect("a pose") + "pose = { x = ".len();
    let end = at + text[at..].find(',').expect("x's end");
    std::fs::write(&file, format!("{}1e300{}", &text[..at], &text[end..])).expect("write");
    let line = 1 + text[..at].matches('\n').count();
    let f = file.to_str().expect("utf-8");
    for command in ["check", "simulate", "launch"] {
        let out = dir.path(&format!("{command}-out"));
        let mut args = vec![command, f];
        if command != "check" {
            args.extend(["--out", out.to_str().expect("utf-8")]);
        }
        let r = formation_within(&args, Duration::from_secs(60));
        let err = stderr(&r);
        assert_eq!(code(&r), 2, "{command}: {err}");
        assert!(
            err.contains(&format!("{f}:{line}:")),
            "{command}: the file and line: {err}"
        );
        assert!(
            err.contains(
                "vehicle \"v1\": pose.x = 1e300 is out of bounds: a position must lie within ±1e9 m"
            ),
            "{command}: the key and the bound: {err}"
        );
        assert!(!out.exists(), "{command}: nothing is written");
    }
}
