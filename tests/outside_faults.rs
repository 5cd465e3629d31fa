//! Faults from outside the runtime: `kill -9` of a pid taken from agents.json, and
//! the launcher itself SIGKILLed (its agents follow it within 1 s; `formation clean`
//! then removes the dead run's files without touching a live run).

mod common;

use common::procs::{alive, pid_of};
use common::progress::await_every_agent_at;
use common::*;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// Kills the launch on drop so that a failing test leaves nothing running (its
/// agents follow their launcher).
struct Running(Option<Child>);

impl Running {
    /// Waits for the launch to end by itself.
    fn finish(mut self) -> std::process::Output {
        self.0
            .take()
            .expect("running")
            .wait_with_output()
            .expect("waiting for the launch")
    }

    fn kill(&mut self) {
        if let Some(child) = self.0.as_mut() {
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        self.kill();
    }
}

fn start_realtime(out: &std::path::Path, speed: &str) -> Running {
    let example = scenario("paper-example-3.toml");
    let child = Command::new(FORMATION)
        .args([
            "launch",
            example.to_str().unwrap(),
            "--mode",
            "realtime",
            "--speed",
            speed,
        ])
        .arg("--out")
        .arg(out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starting a launch");
    Running(Some(child))
}

/// Waits for agents.json and the run's start (all agents listed).
fn agents_of(out: &std::path::Path) -> Vec<serde_json::Value> {
    let began = Instant::now();
    loop {
        if let Ok(text) = std::fs::read_to_string(out.join("agents.json")) {
            if let Ok(v) = serde_json::from_str::<serde_json::Value>(&text) {
                return v.as_array().cloned().unwrap();
            }
        }
        assert!(
            began.elapsed() < Duration::from_secs(20),
            "no agents.json in {}",
            out.display()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn kill_9_of_an_agent_from_outside_is_survived() {
    let dir = TestDir::new("outside-kill");
    let out = dir.path("run");
    let run = start_realtime(&out, "2");
    let agents = agents_of(&out);
    // Killed while the run is under way, not in its start-up.
    await_every_agent_at(&out, 50, Duration::from_secs(30));
    let victim = pid_of(&agents, "v3");
    assert!(alive(victim));
    // SAFETY: kill(2) of a pid this test read from the run's agents.json, still alive.
    unsafe { libc::kill(victim, libc::SIGKILL) };
    let output = run.finish();
    assert_eq!(
        output.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let report = json(&out.join("report.json"));
    assert_eq!(report["passed"], true);
    let faults = report["supervision"]["faults"].as_array().unwrap();
    assert_eq!(faults.len(), 1);
    assert_eq!(faults[0]["kind"], "crash");
    assert_eq!(faults[0]["agent"], "v3");
    assert_eq!(faults[0]["outcome"], "restarted");
    let new_pid = pid_of(
        &json(&out.join("agents.json")).as_array().unwrap().clone(),
        "v3",
    );
    assert_ne!(new_pid, victim, "agents.json must list the new v3");
    assert_nothing_left(&out);
}

#[test]
fn agents_follow_a_killed_launcher_and_clean_removes_only_the_dead_run() {
    let dir = TestDir::new("launcher-kill");
    let (dead_out, live_out) = (dir.path("dead"), dir.path("live"));
    let mut doomed = start_realtime(&dead_out, "1");
    let survivor = start_realtime(&live_out, "2");
    let agents = agents_of(&dead_out);
    agents_of(&live_out);
    for out in [&dead_out, &live_out] {
        await_every_agent_at(out, 10, Duration::from_secs(30));
    }
    let pids: Vec<i32> = agents
        .iter()
        .map(|a| a["pid"].as_i64().unwrap() as i32)
        .collect();
    assert!(
        pids.iter().all(|&p| alive(p)),
        "every agent runs before the kill"
    );
    doomed.kill(); // SIGKILL of the launcher
    let killed = Instant::now();
    while pids.iter().any(|&p| alive(p)) && killed.elapsed() < Duration::from_secs(3) {
        std::thread::sleep(Duration::from_millis(10));
    }
    let after = killed.elapsed();
    assert!(
        pids.iter().all(|&p| !alive(p)),
        "agents outlived their launcher"
    );
    assert!(
        after < Duration::from_secs(1),
        "agents took {after:?} to follow their launcher"
    );
    // The dead run left shared memory; `formation clean` removes it.
    let run = json(&dead_out.join("run.json"));
    let prefix = std::path::Path::new(run["shm_prefix"].as_str().unwrap())
        .file_name()
        .unwrap()
        .to_string_lossy()
        .to_string();
    let count = |p: &str| {
        std::fs::read_dir("/dev/shm")
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().starts_with(p))
            .count()
    };
    assert!(
        count(&prefix) > 0,
        "a SIGKILLed run leaves shared memory behind (or this test proves nothing)"
    );
    let r = formation(&["clean"]);
    assert_eq!(code(&r), 0, "{}", stderr(&r));
    assert_eq!(
        count(&prefix),
        0,
        "clean left the dead run's files: {}",
        stdout(&r)
    );
    assert!(!std::path::Path::new(run["iceoryx2_root"].as_str().unwrap()).exists());
    // The live run was not touched and still passes.
    let output = survivor.finish();
    assert_eq!(
        output.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert_eq!(json(&live_out.join("report.json"))["passed"], true);
    assert_nothing_left(&live_out);
}

#[test]
fn shared_memory_is_owner_only() {
    let dir = TestDir::new("modes");
    let out = dir.path("run");
    let run = start_realtime(&out, "4");
    agents_of(&out);
    // Every agent has published: every segment of the run exists.
    await_every_agent_at(&out, 10, Duration::from_secs(30));
    let info = json(&out.join("run.json"));
    let prefix = std::path::Path::new(info["shm_prefix"].as_str().unwrap())
        .file_name()
        .unwrap()
        .to_string_lossy()
        .to_string();
    use std::os::unix::fs::PermissionsExt;
    let modes: Vec<(String, u32)> = std::fs::read_dir("/dev/shm")
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with(&prefix))
        .map(|e| {
            (
                e.file_name().to_string_lossy().to_string(),
                e.metadata().unwrap().permissions().mode() & 0o777,
            )
        })
        .collect();
    assert!(modes.len() > 5, "the run's shared memory: {modes:?}");
    for (name, mode) in &modes {
        assert_eq!(
            mode & 0o077,
            0,
            "{name} is mode {mode:o}: other users could open it"
        );
    }
    let output = run.finish();
    assert_eq!(output.status.code(), Some(0));
    assert_nothing_left(&out);
}
