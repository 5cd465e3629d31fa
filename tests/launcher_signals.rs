//! Every way the launcher can end (issue 8): each catchable signal that would end it
//! (a closed terminal's SIGHUP, SIGQUIT, SIGUSR1/2, SIGALRM, a real-time signal, as
//! well as SIGINT and SIGTERM) stops the agents, removes everything of the run
//! (shared memory, the iceoryx2 folder, the journals) and exits 3 naming the signal.

mod common;

use common::*;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn wait_for_start(out: &std::path::Path) {
    let began = Instant::now();
    // agents.json comes once every process is spawned; a moment later they run.
    while !out.join("agents.json").exists() {
        assert!(began.elapsed() < Duration::from_secs(20), "no agents.json");
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(600));
}

/// Launches Example 3 in realtime (10 s), sends `signal` to the launcher once it
/// runs, and checks the launch's end.
fn ended_by(signal: i32, name: &str, dir: &TestDir) {
    let out = dir.path(name);
    let child = Command::new(FORMATION)
        .args([
            "launch",
            scenario("paper-example-3.toml").to_str().unwrap(),
            "--mode",
            "realtime",
        ])
        .arg("--out")
        .arg(&out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starting a launch");
    wait_for_start(&out);
    let agents = json(&out.join("agents.json"));
    assert_eq!(agents.as_array().unwrap().len(), 6);
    // SAFETY: kill(2) of the launcher this test started and has not reaped.
    unsafe { libc::kill(child.id() as i32, signal) };
    let sent = Instant::now();
    let done = child.wait_with_output().expect("waiting for the launch");
    let said = String::from_utf8_lossy(&done.stderr).to_string();
    assert_eq!(done.status.code(), Some(3), "{name}: {said}");
    assert!(
        said.contains(&format!("interrupted by {name}")),
        "{name} is named: {said}"
    );
    assert!(
        sent.elapsed() < Duration::from_secs(5),
        "the launch ended soon after {name}"
    );
    assert_nothing_left(&out);
    assert!(!out.join("journal").exists(), "{name}: journals removed");
    let record = json(&out.join("supervision.json"));
    assert!(
        record["aborted"].as_str().is_some_and(|a| a.contains(name)),
        "{name}: supervision.json says why: {record}"
    );
}

#[test]
fn every_terminating_signal_ends_the_run_cleanly() {
    let dir = TestDir::new("signals");
    let rt = libc::SIGRTMIN() + 2;
    let signals = [
        (libc::SIGHUP, "SIGHUP".to_string()),
        (libc::SIGQUIT, "SIGQUIT".to_string()),
        (libc::SIGUSR1, "SIGUSR1".to_string()),
        (libc::SIGUSR2, "SIGUSR2".to_string()),
        (libc::SIGALRM, "SIGALRM".to_string()),
        (libc::SIGINT, "SIGINT".to_string()),
        (libc::SIGTERM, "SIGTERM".to_string()),
        (rt, "SIGRTMIN+2".to_string()),
    ];
    std::thread::scope(|scope| {
        for (signal, name) in &signals {
            let dir = &dir;
            scope.spawn(move || ended_by(*signal, name, dir));
        }
    });
}
