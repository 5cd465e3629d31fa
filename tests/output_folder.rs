//! Output folders are honest (issue #8): a run never leaves a folder that mixes its
//! files with another run's, two runs never share a folder at once, every output is
//! complete or absent, and everything is private to the user.

mod common;

use common::*;
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

fn example() -> PathBuf {
    scenario("paper-example-3.toml")
}

fn run(args: &[&str], out: &Path) -> Output {
    Command::new(FORMATION)
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .expect("running formation")
}

fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// A launch in the background, killed (with its agents, which follow it) on drop.
struct Background(Option<Child>);

impl Background {
    fn start(args: &[&str], out: &Path) -> Background {
        let child = Command::new(FORMATION)
            .args(args)
            .arg("--out")
            .arg(out)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("starting formation");
        Background(Some(child))
    }

    fn pid(&self) -> u32 {
        self.0.as_ref().expect("running").id()
    }

    fn finish(mut self) -> Output {
        let child = self.0.take().expect("running");
        child.wait_with_output().expect("waiting")
    }
}

impl Drop for Background {
    fn drop(&mut self) {
        if let Some(child) = self.0.as_mut() {
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

/// The agents of a launch once agents.json is written (the processes are up).
fn wait_for_agents(out: &Path) -> Vec<serde_json::Value> {
    let began = Instant::now();
    loop {
        if let Ok(text) = std::fs::read_to_string(out.join("agents.json")) {
            if let Ok(serde_json::Value::Array(agents)) = serde_json::from_str(&text) {
                return agents;
            }
        }
        assert!(
            began.elapsed() < Duration::from_secs(30),
            "no agents.json in {}",
            out.display()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn an_aborted_launch_leaves_none_of_the_previous_runs_outputs() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("out");
    let s = example();
    let r = run(&["simulate", s.to_str().unwrap()], &out);
    assert_eq!(code(&r), 0, "{}", stderr(&r));
    assert!(out.join("report.json").exists());
    // The same folder again: a launch that aborts (on_crash = abort, v2 killed).
    let text = std::fs::read_to_string(&s).expect("scenario");
    let abort = dir.path().join("abort.toml");
    std::fs::write(
        &abort,
        format!("{text}\n[supervision]\non_crash = \"abort\"\n"),
    )
    .expect("writing the scenario");
    let r = run(
        &["launch", abort.to_str().unwrap(), "--kill", "v2@1.0"],
        &out,
    );
    assert_eq!(code(&r), 3, "{}", stderr(&r));
    let left = names(&out);
    for stale in [
        "report.json",
        "trajectory.csv",
        "plane.svg",
        "states.svg",
        "error.svg",
    ] {
        assert!(
            !left.iter().any(|n| n == stale),
            "the aborted run left the previous run's {stale}: {left:?}"
        );
    }
    assert!(left.iter().any(|n| n == "supervision.json"), "{left:?}");
    assert!(!left.iter().any(|n| n.ends_with(".tmp")), "{left:?}");
}

#[test]
fn a_non_empty_folder_of_something_else_is_refused_and_left_as_it_was() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("mine");
    std::fs::create_dir(&out).expect("mkdir");
    std::fs::write(out.join("notes.txt"), "mine").expect("write");
    let s = example();
    for command in ["simulate", "launch"] {
        let r = run(&[command, s.to_str().unwrap()], &out);
        assert_eq!(code(&r), 2, "{command}: {}", stderr(&r));
        let err = stderr(&r);
        assert!(err.contains(out.to_str().unwrap()), "{command}: {err}");
        assert!(err.contains("not empty"), "{command}: {err}");
        assert_eq!(names(&out), ["notes.txt"], "{command} touched the folder");
    }
    // A file where a folder is expected, too.
    let file = dir.path().join("file");
    std::fs::write(&file, "x").expect("write");
    let r = run(&["simulate", s.to_str().unwrap()], &file);
    assert_eq!(code(&r), 2, "{}", stderr(&r));
    assert!(stderr(&r).contains("not a directory"), "{}", stderr(&r));
}

#[test]
fn a_second_run_into_a_folder_in_use_is_refused_naming_the_first() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("shared");
    let s = example();
    // Realtime at speed 2: about 5 s, long enough for the second attempts.
    let first = Background::start(
        &[
            "launch",
            s.to_str().unwrap(),
            "--mode",
            "realtime",
            "--speed",
            "2",
        ],
        &out,
    );
    let agents = wait_for_agents(&out);
    let marker = out.join(".formation-run").canonicalize().expect("marker");
    for command in ["launch", "simulate"] {
        let r = run(&[command, s.to_str().unwrap()], &out);
        let err = stderr(&r);
        assert_eq!(code(&r), 2, "{command} into a busy folder: {err}");
        assert!(
            err.contains(&format!("pid {}", first.pid())),
            "{command}: names the other run: {err}"
        );
    }
    // No agent holds the lock's descriptor (it is close-on-exec).
    for agent in &agents {
        let pid = agent["pid"].as_u64().expect("pid");
        let fds = std::fs::read_dir(format!("/proc/{pid}/fd")).expect("agent's fds");
        for fd in fds.filter_map(Result::ok) {
            let target = std::fs::read_link(fd.path()).unwrap_or_default();
            assert_ne!(target, marker, "agent {} inherited the lock", agent["id"]);
        }
    }
    let r = first.finish();
    assert_eq!(code(&r), 0, "the first run: {}", stderr(&r));
    // The first run's outputs are its own: one row per agent per step, a whole report.
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).expect("csv");
    assert_eq!(csv.lines().count(), 1 + 1001 * 5);
    assert_eq!(json(&out.join("report.json"))["mode"], "realtime");
    assert_nothing_left(&out);
    // Once it ended, the folder is free again.
    let r = run(&["simulate", s.to_str().unwrap()], &out);
    assert_eq!(code(&r), 0, "{}", stderr(&r));
    assert_eq!(json(&out.join("report.json"))["mode"], "simulate");
    assert!(
        !out.join("agents.json").exists(),
        "launch's files were cleared"
    );
}

#[test]
fn two_launches_started_together_never_share_a_folder() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("both");
    let s = example();
    let args = [
        "launch",
        s.to_str().unwrap(),
        "--mode",
        "realtime",
        "--speed",
        "4",
    ];
    let runs = [
        Background::start(&args, &out),
        Background::start(&args, &out),
    ];
    let pids: Vec<u32> = runs.iter().map(Background::pid).collect();
    let outs: Vec<Output> = runs.into_iter().map(Background::finish).collect();
    let codes: Vec<i32> = outs.iter().map(code).collect();
    assert!(
        codes == [0, 2] || codes == [2, 0],
        "one runs, the other is refused: {codes:?}\n{}\n{}",
        stderr(&outs[0]),
        stderr(&outs[1])
    );
    let (winner, loser) = if codes[0] == 0 { (0, 1) } else { (1, 0) };
    let err = stderr(&outs[loser]);
    assert!(
        err.contains(&format!("pid {}", pids[winner])) || err.contains("pid unknown"),
        "{err}"
    );
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).expect("csv");
    assert_eq!(csv.lines().count(), 1 + 1001 * 5, "one run's rows only");
    assert_eq!(
        json(&out.join("run.json"))["launcher_pid"].as_u64(),
        Some(u64::from(pids[winner]))
    );
}

#[test]
fn everything_a_launch_writes_is_private_including_the_scenario_copy() {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = dir.path().join("public.toml");
    std::fs::copy(example(), &file).expect("copy");
    std::fs::set_permissions(&file, std::fs::Permissions::from_mode(0o644)).expect("chmod");
    let out = dir.path().join("out");
    let r = run(&["launch", file.to_str().unwrap()], &out);
    assert_eq!(code(&r), 0, "{}", stderr(&r));
    let copy = out.join("scenario.toml");
    assert_eq!(
        std::fs::read(&copy).expect("copy"),
        std::fs::read(&file).expect("original")
    );
    let mut checked = 0;
    let mut folders = vec![out.clone()];
    while let Some(d) = folders.pop() {
        let mode = std::fs::metadata(&d).expect("folder").permissions().mode() & 0o777;
        assert_eq!(mode, 0o700, "{}", d.display());
        for e in std::fs::read_dir(&d).expect("list").filter_map(Result::ok) {
            let m = e.metadata().expect("metadata");
            if m.is_dir() {
                folders.push(e.path());
            } else {
                let mode = m.permissions().mode() & 0o777;
                assert_eq!(mode, 0o600, "{}", e.path().display());
                checked += 1;
            }
        }
    }
    assert!(checked >= 10, "{checked} files");
}

#[test]
fn an_output_folder_removed_during_a_launch_is_named_as_the_cause() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("doomed");
    let s = example();
    let run = Background::start(
        &[
            "launch",
            s.to_str().unwrap(),
            "--mode",
            "realtime",
            "--speed",
            "4",
        ],
        &out,
    );
    wait_for_agents(&out);
    // The agents keep writing into it: a file created while the folder is emptied
    // makes the last rmdir fail (ENOTEMPTY); go on removing until it is gone.
    let mut tries = 0;
    while let Err(e) = std::fs::remove_dir_all(&out) {
        tries += 1;
        assert!(tries < 100, "removing the folder: {e}");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    let r = run.finish();
    let err = stderr(&r);
    assert_eq!(code(&r), 3, "{err}");
    assert!(
        err.contains(&format!("{} was removed", out.display())),
        "the real cause: {err}"
    );
}
