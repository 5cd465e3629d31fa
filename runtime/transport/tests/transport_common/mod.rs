//! Helpers of the transport tests: child processes re-executed from the test binary, guards.
#![allow(dead_code)]

use std::io::{BufRead, BufReader};
use std::process::{Child, ChildStdout, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use formation_lie::{Se2, Twist};
use formation_transport::StateMsg;
use rustix::process::{Pid, Signal, kill_process};

/// Env var selecting the child role; the child test function does nothing without it.
pub const ROLE_ENV: &str = "FORMATION_TRANSPORT_TEST_ROLE";

/// A spawned child process, SIGKILLed by pid (and reaped) when dropped while still running.
pub struct ChildGuard {
    child: Child,
    lines: mpsc::Receiver<String>,
}

impl ChildGuard {
    /// Re-executes this test binary running only `entry` with the role and `env` set.
    pub fn spawn(entry: &str, role: &str, env: &[(&str, String)]) -> ChildGuard {
        let exe = std::env::current_exe().expect("current_exe");
        let mut cmd = Command::new(exe);
        cmd.args([entry, "--exact", "--nocapture", "--test-threads=1"])
            .env(ROLE_ENV, role)
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit());
        for (k, v) in env {
            cmd.env(k, v);
        }
        let mut child = cmd.spawn().expect("spawn child");
        let stdout: ChildStdout = child.stdout.take().expect("child stdout");
        let (tx, lines) = mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines() {
                let Ok(line) = line else { break };
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        ChildGuard { child, lines }
    }

    pub fn pid(&self) -> i32 {
        self.child.id() as i32
    }

    /// Waits for a stdout line containing `marker` (the test harness may print before it on the line); returns the line.
    pub fn expect_line(&mut self, marker: &str, timeout: Duration) -> String {
        let end = Instant::now() + timeout;
        loop {
            let left = end.saturating_duration_since(Instant::now());
            match self.lines.recv_timeout(left) {
                Ok(line) if line.contains(marker) => return line,
                Ok(_) => {}
                Err(_) => panic!(
                    "child {} did not print {marker:?} within {timeout:?}",
                    self.pid()
                ),
            }
        }
    }

    /// SIGKILL by pid (the process we spawned), then reap it.
    pub fn kill(&mut self) {
        if let Ok(None) = self.child.try_wait() {
            // Our own child, not yet reaped (try_wait said so): the pid is still its.
            let _ = kill_process(Pid::from_child(&self.child), Signal::KILL);
        }
        let _ = self.child.wait();
    }

    /// Waits for a clean exit within `timeout`; panics (and kills via Drop) otherwise.
    pub fn wait_success(&mut self, timeout: Duration) {
        let end = Instant::now() + timeout;
        loop {
            match self.child.try_wait().expect("try_wait") {
                Some(status) => {
                    assert!(status.success(), "child {} failed: {status}", self.pid());
                    return;
                }
                None if Instant::now() > end => panic!("child {} still running", self.pid()),
                None => std::thread::sleep(Duration::from_millis(5)),
            }
        }
    }
}

impl Drop for ChildGuard {
    fn drop(&mut self) {
        self.kill();
    }
}

/// The role of this (child) process, if any.
pub fn role() -> Option<String> {
    std::env::var(ROLE_ENV).ok()
}

pub fn env(key: &str) -> String {
    std::env::var(key).unwrap_or_else(|_| panic!("child needs {key}"))
}

pub fn env_usize(key: &str) -> usize {
    env(key)
        .parse()
        .unwrap_or_else(|_| panic!("{key} is not a number"))
}

/// The deterministic state of step `i` (awkward bits on purpose: irrational angles, tiny and
/// huge magnitudes, negative zero), with a marker folded into x so streams can be told apart.
pub fn state(i: u64, marker: f64) -> StateMsg {
    let k = i as f64;
    let theta = (k * 0.618_033_988_749_894_9).sin() * 3.0;
    let pose = Se2::new(marker + k * 1e-3 + 1.0 / 3.0, -k * 7.1e5, theta);
    let twist = Twist::new(
        if i % 5 == 0 { -0.0 } else { k.sqrt() },
        1e-300 * k,
        -k / 7.0,
    );
    StateMsg::new(i, k * 0.01, pose, twist)
}

/// Bit-identical comparison ignoring the send stamp.
pub fn same_bits(a: &StateMsg, b: &StateMsg) -> bool {
    StateMsg { sent_ns: 0, ..*a }.bit_eq(&StateMsg { sent_ns: 0, ..*b })
}

/// Files in /dev/shm whose names start with `prefix`.
pub fn shm_with_prefix(prefix: &str) -> Vec<String> {
    std::fs::read_dir("/dev/shm")
        .map(|d| {
            d.filter_map(Result::ok)
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.starts_with(prefix))
                .collect()
        })
        .unwrap_or_default()
}

/// Polls `cond` every millisecond until it holds or `timeout` passes.
pub fn wait_for(timeout: Duration, mut cond: impl FnMut() -> bool) -> bool {
    let end = Instant::now() + timeout;
    while Instant::now() < end {
        if cond() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    cond()
}

/// Wipes the namespace when dropped, also when a test panics (declare it right after the
/// namespace so it drops after every child guard, port and node).
pub struct WipeOnDrop(pub formation_transport::RunNamespace);

impl Drop for WipeOnDrop {
    fn drop(&mut self) {
        let _ = self.0.wipe();
    }
}
