//! `launch --rt-priority N`: the reference's and the vehicles' realtime loops run
//! under SCHED_FIFO at priority N (read from the kernel, /proc/<pid>/stat, while the
//! run goes on), a restarted vehicle's too, the monitor stays an ordinary process,
//! and the run meets its tolerance; every agent of it runs from the `formation-agent`
//! executable beside `formation`. A priority out of range, a deterministic run, and a process that may
//! not use SCHED_FIFO are refused with exit 2 before anything is written.
//!
//! The run itself needs root or CAP_SYS_NICE (CI runs as root): without it the first
//! test fails, naming why, unless FORMATION_REQUIRE_RT=0 makes it a note.

mod common;

use common::*;
use std::collections::{BTreeMap, BTreeSet};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// SCHED_OTHER and SCHED_FIFO as proc(5) numbers them.
const SCHED_OTHER: u32 = 0;
const SCHED_FIFO: u32 = 1;

/// One agent process seen under /proc.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Seen {
    pid: u32,
    role: String,
    policy: u32,
    rt_priority: u32,
    /// The executable it was started as (argv[0]).
    exe: String,
}

/// Every agent process whose parent is `launcher`, by id, as the kernel says it is
/// scheduled now.
fn agents_of(launcher: u32) -> BTreeMap<String, Seen> {
    let mut found = BTreeMap::new();
    let Ok(entries) = std::fs::read_dir("/proc") else {
        return found;
    };
    for e in entries.flatten() {
        let Ok(pid) = e.file_name().to_string_lossy().parse::<u32>() else {
            continue;
        };
        let Ok(stat) = std::fs::read_to_string(format!("/proc/{pid}/stat")) else {
            continue;
        };
        // After the command name: field 3 (state) on; 4 is the parent, 40 the realtime
        // priority, 41 the policy (proc(5)).
        let Some((_, after)) = stat.rsplit_once(')') else {
            continue;
        };
        let f: Vec<&str> = after.split_whitespace().collect();
        let field = |n: usize| f.get(n - 3).and_then(|v| v.parse::<u32>().ok());
        if field(4) != Some(launcher) {
            continue;
        }
        let (Some(rt_priority), Some(policy)) = (field(40), field(41)) else {
            continue;
        };
        let Ok(cmdline) = std::fs::read(format!("/proc/{pid}/cmdline")) else {
            continue;
        };
        let args: Vec<String> = cmdline
            .split(|&b| b == 0)
            .map(|a| String::from_utf8_lossy(a).into_owned())
            .collect();
        let value = |flag: &str| {
            let i = args.iter().position(|a| a == flag)?;
            args.get(i + 1).cloned()
        };
        if let (Some(role), Some(id)) = (value("--role"), value("--id")) {
            found.insert(
                id,
                Seen {
                    pid,
                    role,
                    policy,
                    rt_priority,
                    exe: args[0].clone(),
                },
            );
        }
    }
    found
}

#[test]
fn the_control_path_runs_under_sched_fifo_and_the_monitor_does_not() {
    let dir = TestDir::new("rt-priority");
    let out = dir.path("run");
    let file = scenario("paper-example-3.toml");
    let mut launch = Command::new(FORMATION)
        .args(["launch", file.to_str().unwrap(), "--mode", "realtime"])
        .args([
            "--speed",
            "2",
            "--rt-priority",
            "7",
            "--kill",
            "v3@2",
            "--out",
        ])
        .arg(&out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn the launcher");
    // What the kernel said of each agent, every 20 ms until the launcher is done.
    let mut fifo: BTreeMap<String, Seen> = BTreeMap::new();
    let mut fifo_pids: BTreeMap<String, BTreeSet<u32>> = BTreeMap::new();
    let mut ordinary: BTreeMap<String, Seen> = BTreeMap::new();
    let began = Instant::now();
    while launch.try_wait().expect("try_wait").is_none() {
        assert!(
            began.elapsed() < Duration::from_secs(60),
            "the launch did not end"
        );
        for (id, seen) in agents_of(launch.id()) {
            if seen.policy == SCHED_FIFO {
                fifo_pids.entry(id.clone()).or_default().insert(seen.pid);
                fifo.insert(id, seen);
            } else {
                ordinary.insert(id, seen);
            }
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let result = launch.wait_with_output().expect("launch output");
    let err = String::from_utf8_lossy(&result.stderr);
    if err.contains("may not use SCHED_FIFO")
        && std::env::var("FORMATION_REQUIRE_RT").as_deref() == Ok("0")
    {
        eprintln!("note: SCHED_FIFO not permitted here, FORMATION_REQUIRE_RT=0: {err}");
        return;
    }
    assert_eq!(result.status.code(), Some(0), "launch: {err}");
    let report = json(&out.join("report.json"));
    assert_eq!(report["passed"], true, "{report}");
    assert_eq!(json(&out.join("run.json"))["rt_priority"], 7);
    // The reference and the four vehicles were each seen under SCHED_FIFO 7.
    let expected: Vec<String> = ["reference", "v1", "v2", "v3", "v4"]
        .map(String::from)
        .to_vec();
    assert_eq!(
        fifo.keys().cloned().collect::<Vec<_>>(),
        expected,
        "{fifo:?}"
    );
    for (id, seen) in &fifo {
        assert_eq!(seen.rt_priority, 7, "{id}: {seen:?}");
        assert_ne!(seen.role, "monitor");
    }
    // v3, killed at t = 2 and restarted, ran under SCHED_FIFO 7 in both its processes.
    assert_eq!(vehicle(&report, "v3")["restarts"], 1, "{report}");
    assert_eq!(
        fifo_pids["v3"].len(),
        2,
        "v3's processes under FIFO: {fifo_pids:?}"
    );
    // The local roles run from formation-agent, the restarted v3 too.
    let agent_exe = std::path::Path::new(FORMATION).with_file_name("formation-agent");
    for (id, seen) in fifo.iter().chain(&ordinary) {
        assert_eq!(std::path::Path::new(&seen.exe), agent_exe, "{id}: {seen:?}");
    }
    // The monitor was seen, and only ever as an ordinary process.
    let monitor = ordinary.get("monitor").expect("the monitor was seen");
    assert_eq!((monitor.policy, monitor.rt_priority), (SCHED_OTHER, 0));
    // Each agent of the control path says so in its log, read back from the kernel.
    for id in &expected {
        let log =
            std::fs::read_to_string(out.join("logs").join(format!("{id}.log"))).expect("agent log");
        assert!(
            log.contains(&format!("{id} scheduling: SCHED_FIFO priority 7")),
            "{id}: {log}"
        );
    }
    let monitor_log = std::fs::read_to_string(out.join("logs/monitor.log")).expect("log");
    assert!(!monitor_log.contains("SCHED_FIFO"), "{monitor_log}");
    assert_nothing_left(&out);
}

#[test]
fn a_priority_that_cannot_be_had_is_refused_before_anything_is_written() {
    let dir = TestDir::new("rt-priority-refused");
    let file = scenario("paper-example-3.toml");
    let file = file.to_str().unwrap();
    let out = dir.path("never");
    let out_s = out.to_str().unwrap();
    let cases: [(&[&str], &str); 4] = [
        (
            &["--mode", "realtime", "--rt-priority", "0"],
            "0 is not in 1..=99",
        ),
        (
            &["--mode", "realtime", "--rt-priority", "100"],
            "100 is not in 1..=99",
        ),
        (
            &["--mode", "realtime", "--rt-priority", "high"],
            "invalid value 'high'",
        ),
        (&["--rt-priority", "5"], "it needs --mode realtime"),
    ];
    for (flags, says) in cases {
        let mut args = vec!["launch", file, "--out", out_s];
        args.extend_from_slice(flags);
        let result = formation(&args);
        assert_eq!(code(&result), 2, "{flags:?}: {}", stderr(&result));
        assert!(
            stderr(&result).contains(says),
            "{flags:?}: {}",
            stderr(&result)
        );
        assert!(!out.exists(), "{flags:?} wrote {}", out.display());
    }
    // A process without CAP_SYS_NICE and with an RLIMIT_RTPRIO of 0 (as an ordinary
    // user has): refused with the reason, before the run's folder is made.
    let result = Command::new("prlimit")
        .args(["--rtprio=0", "setpriv", "--bounding-set=-sys_nice"])
        .args(["--inh-caps=-sys_nice", FORMATION, "launch", file])
        .args(["--mode", "realtime", "--rt-priority", "5", "--out", out_s])
        .output()
        .expect("run prlimit and setpriv (util-linux)");
    let err = stderr(&result);
    assert_eq!(code(&result), 2, "{err}");
    assert!(
        err.contains("--rt-priority 5: this process may not use SCHED_FIFO at priority 5")
            && err.contains("RLIMIT_RTPRIO of at least 5"),
        "{err}"
    );
    assert!(!out.exists(), "the refused launch wrote {}", out.display());
}
