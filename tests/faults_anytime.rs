//! Kills at any moment (issue 8): a `kill -9` from outside during start-up is
//! survived for every role and the result stays bit-identical to `simulate`; every
//! fault record has a real outcome; downtime is what the agent was really down,
//! even when the launcher itself was held up meanwhile.

mod common;

use common::procs::{self, pid_of};
use common::progress::await_every_agent_at;
use common::*;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn spawn_launch(file: &Path, out: &Path, extra: &[&str]) -> Child {
    Command::new(FORMATION)
        .arg("launch")
        .arg(file)
        .arg("--out")
        .arg(out)
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starting a launch")
}

/// Waits for the launch to end and requires exit 0; its output.
fn passed(child: Child, what: &str) -> std::process::Output {
    let done = child.wait_with_output().unwrap();
    assert_eq!(
        done.status.code(),
        Some(0),
        "{what}: {}",
        String::from_utf8_lossy(&done.stderr)
    );
    done
}

fn agents_json(out: &Path) -> Vec<serde_json::Value> {
    let began = Instant::now();
    loop {
        if let Ok(text) = std::fs::read_to_string(out.join("agents.json")) {
            if let Ok(v) = serde_json::from_str::<serde_json::Value>(&text) {
                return v.as_array().cloned().unwrap();
            }
        }
        assert!(began.elapsed() < Duration::from_secs(20), "no agents.json");
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Waits until process `pid` is stopped (state `T` in /proc/<pid>/stat).
fn await_stopped(pid: i32) {
    let began = Instant::now();
    while !procs::stopped(pid) {
        assert!(
            began.elapsed() < Duration::from_secs(10),
            "{pid} never stopped: state {:?}",
            procs::state(pid)
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

fn kill(pid: i32, signal: i32) {
    // SAFETY: kill(2) of a pid read from the run's agents.json (an agent of a run this
    // test started, alive: its start-up is held for seconds) or of that launcher.
    unsafe { libc::kill(pid, signal) };
}

fn faults(report: &serde_json::Value) -> Vec<serde_json::Value> {
    report["supervision"]["faults"]
        .as_array()
        .cloned()
        .unwrap_or_default()
}

fn outcomes(report: &serde_json::Value) -> Vec<String> {
    faults(report)
        .iter()
        .map(|f| f["outcome"].as_str().unwrap().to_string())
        .collect()
}

#[test]
fn a_kill_during_start_up_is_survived_for_every_role_bit_identically() {
    let dir = TestDir::new("startup-kills");
    let sim = dir.path("simulate");
    let r = formation(&[
        "simulate",
        scenario("paper-example-3.toml").to_str().unwrap(),
        "--out",
        sim.to_str().unwrap(),
    ]);
    assert_eq!(code(&r), 0, "{}", stderr(&r));
    let expected = std::fs::read(sim.join("trajectory.csv")).unwrap();
    // (agent to kill, agent whose start-up is held): the slow one itself, or
    // another, so that the victim is killed while waiting in its handshake.
    let cases = [
        ("reference", "reference"),
        ("v1", "v1"),
        ("v4", "monitor"),
        ("monitor", "monitor"),
        ("v3", "v4"),
    ];
    std::thread::scope(|scope| {
        for (i, (victim, slow)) in cases.iter().enumerate() {
            let (dir, expected) = (&dir, &expected);
            scope.spawn(move || {
                let out = dir.path(&format!("run{i}-{victim}"));
                let hold = format!("{slow}=slow-start@1500");
                let child = spawn_launch(
                    &scenario("paper-example-3.toml"),
                    &out,
                    &["--misbehave", &hold],
                );
                let agents = agents_json(&out);
                assert!(!out.join("launch.json").exists());
                kill(pid_of(&agents, victim), libc::SIGKILL);
                passed(child, victim);
                let got = std::fs::read(out.join("trajectory.csv")).unwrap();
                assert!(
                    &got == expected,
                    "{victim}: trajectory differs from simulate"
                );
                let report = json(&out.join("report.json"));
                let f = faults(&report);
                assert_eq!(f.len(), 1, "{victim}: {f:?}");
                assert_eq!(f[0]["kind"], "crash");
                assert_eq!(f[0]["agent"], *victim);
                assert_eq!(f[0]["phase"], "start-up", "{victim}: killed before ready");
                assert_eq!(f[0]["outcome"], "restarted");
                let now = json(&out.join("agents.json"));
                assert_ne!(
                    pid_of(now.as_array().unwrap(), victim),
                    pid_of(&agents, victim),
                    "agents.json lists the new {victim}"
                );
                assert_nothing_left(&out);
            });
        }
    });
}

#[test]
fn every_fault_record_has_a_real_outcome() {
    let dir = TestDir::new("outcomes");
    let cases: [(&[&str], &[&str]); 2] = [
        (
            &["--kill", "v1@2", "--kill", "v1@2"],
            &["restarted", "skipped: agent was already killed"],
        ),
        (
            &["--kill", "v1@2", "--stop", "v1@2+0.5"],
            &["restarted", "skipped: agent was already killed"],
        ),
    ];
    for (i, (args, expected)) in cases.iter().enumerate() {
        let out = dir.path(&format!("run{i}"));
        passed(
            spawn_launch(&scenario("paper-example-3.toml"), &out, args),
            &format!("{args:?}"),
        );
        let report = json(&out.join("report.json"));
        let got = outcomes(&report);
        assert_eq!(got, *expected, "{args:?}");
        assert_nothing_left(&out);
    }
    // A stop that lands on a live process is continued, and its kill then restarts.
    let out = dir.path("stop-then-kill");
    passed(
        spawn_launch(
            &scenario("paper-example-3.toml"),
            &out,
            &["--stop", "v2@1+0.2", "--kill", "v2@3"],
        ),
        "stop then kill",
    );
    let report = json(&out.join("report.json"));
    let got = outcomes(&report);
    assert_eq!(got, ["continued", "restarted"]);
}

/// The launcher is SIGSTOPped for 2 s while a vehicle is killed from outside: the
/// vehicle's downtime is its real downtime (about 2 s), not the moment the launcher
/// needed once it ran again.
#[test]
fn downtime_counts_from_the_death_not_from_when_the_launcher_saw_it() {
    let dir = TestDir::new("downtime");
    let out = dir.path("run");
    let child = spawn_launch(
        &scenario("paper-example-3.toml"),
        &out,
        &["--mode", "realtime", "--speed", "1"],
    );
    let agents = agents_json(&out);
    await_every_agent_at(&out, 50, Duration::from_secs(30));
    let launcher = child.id() as i32;
    kill(launcher, libc::SIGSTOP);
    await_stopped(launcher);
    kill(pid_of(&agents, "v2"), libc::SIGKILL);
    // The fault under test: v2 stays dead for 1.8 s while nobody can restart it.
    std::thread::sleep(Duration::from_millis(1800));
    kill(launcher, libc::SIGCONT);
    passed(child, "the launch");
    let report = json(&out.join("report.json"));
    let v2 = vehicle(&report, "v2");
    let down = v2["downtime_s"].as_f64().unwrap();
    assert!(
        (1.5..6.0).contains(&down),
        "v2 was down about 1.8 s (killed while the launcher was stopped), report says {down}"
    );
    let f = faults(&report);
    assert_eq!(f.len(), 1, "{f:?}");
    let recovered = f[0]["recovered_after_ms"].as_f64().unwrap();
    assert!(
        recovered >= 1500.0,
        "recovery counts from the death: {recovered} ms"
    );
    assert_nothing_left(&out);
}

/// Under `on_crash = "reparent"`, a vehicle killed before the run started is
/// restarted (its children could not follow a new parent from their handshake),
/// and the run stays bit-identical to `simulate`.
#[test]
fn a_start_up_kill_under_the_reparent_policy_restarts_the_vehicle() {
    let dir = TestDir::new("startup-reparent");
    let text = std::fs::read_to_string(scenario("paper-example-3.toml")).unwrap();
    let file = dir.path("reparent.toml");
    std::fs::write(
        &file,
        format!("{text}\n[supervision]\non_crash = \"reparent\"\n"),
    )
    .unwrap();
    let sim = dir.path("simulate");
    let r = formation(&[
        "simulate",
        file.to_str().unwrap(),
        "--out",
        sim.to_str().unwrap(),
    ]);
    assert_eq!(code(&r), 0, "{}", stderr(&r));
    let out = dir.path("run");
    let child = spawn_launch(&file, &out, &["--misbehave", "v1=slow-start@1500"]);
    let agents = agents_json(&out);
    kill(pid_of(&agents, "v1"), libc::SIGKILL);
    passed(child, "the launch");
    assert_eq!(
        std::fs::read(out.join("trajectory.csv")).unwrap(),
        std::fs::read(sim.join("trajectory.csv")).unwrap(),
        "bit-identical to simulate"
    );
    let report = json(&out.join("report.json"));
    let f = faults(&report);
    assert_eq!(f.len(), 1, "{f:?}");
    assert_eq!(f[0]["phase"], "start-up");
    assert_eq!(f[0]["outcome"], "restarted");
    assert_eq!(vehicle(&report, "v1")["lost"], false);
    assert_nothing_left(&out);
}
