//! Helpers shared by the integration tests: a private folder per test, running the
//! real `formation` binary, and checking that a run left nothing behind.

#![allow(dead_code)]

pub mod observe;
pub mod procs;
pub mod progress;
pub mod raw_json;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

pub const FORMATION: &str = env!("CARGO_BIN_EXE_formation");

/// The repository's root (where scenarios/ is).
pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn scenario(name: &str) -> PathBuf {
    repo().join("scenarios").join(name)
}

/// A fresh folder for one test (a `tempfile::TempDir` named
/// `formation-test-<name>-<random>` under the system temp dir), removed when dropped.
pub struct TestDir(tempfile::TempDir);

impl TestDir {
    pub fn new(name: &str) -> TestDir {
        let dir = tempfile::Builder::new()
            .prefix(&format!("formation-test-{name}-"))
            .tempdir()
            .expect("creating the test folder");
        TestDir(dir)
    }

    /// `name` inside the folder.
    pub fn path(&self, name: &str) -> PathBuf {
        self.0.path().join(name)
    }

    /// The folder itself.
    pub fn root(&self) -> &Path {
        self.0.path()
    }
}

/// Runs `formation ARGS...` to completion.
pub fn formation(args: &[&str]) -> Output {
    Command::new(FORMATION)
        .args(args)
        .output()
        .expect("running formation")
}

/// Runs `formation ARGS...` and kills it (by its pid) if it is still running after
/// `limit`, failing the test: a safety net so that a regression that hangs (a FIFO
/// waited on, a device read for ever) fails instead of blocking the suite. The
/// assertions are on the exit code and the messages, not on the time taken.
pub fn formation_within(args: &[&str], limit: Duration) -> Output {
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
            panic!("formation {args:?} still running after {limit:?}: killed");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    child.wait_with_output().expect("output")
}

/// A loopback port nobody listens on right now, outside the ephemeral range (see
/// `formation_launcher::hosts::ports`).
pub fn free_port() -> u16 {
    formation_launcher::hosts::ports::free_loopback_ports(1).expect("a free port")[0]
}

pub fn code(out: &Output) -> i32 {
    out.status.code().unwrap_or(-1)
}

pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

pub fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

pub fn json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Asserts that nothing of the launched run in `dir` remains: no process of its
/// agents.json alive, no /dev/shm file with its prefix, no iceoryx2 root folder.
pub fn assert_nothing_left(dir: &Path) {
    let run = json(&dir.join("run.json"));
    let run_id = run["run_id"].as_str().expect("run_id");
    for agent in json(&dir.join("agents.json"))
        .as_array()
        .expect("agents list")
    {
        let pid = agent["pid"].as_u64().expect("pid");
        let cmdline = std::fs::read(format!("/proc/{pid}/cmdline")).unwrap_or_default();
        let cmdline = String::from_utf8_lossy(&cmdline).replace('\0', " ");
        assert!(
            !cmdline.contains(run_id),
            "agent {} (pid {pid}) of run {run_id} is still running",
            agent["id"]
        );
    }
    let prefix = Path::new(run["shm_prefix"].as_str().expect("shm_prefix"));
    let name = prefix
        .file_name()
        .and_then(|n| n.to_str())
        .expect("prefix name")
        .to_string();
    let left: Vec<_> = std::fs::read_dir("/dev/shm")
        .expect("/dev/shm")
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with(&name))
        .map(|e| e.path())
        .collect();
    assert!(left.is_empty(), "run {run_id} left shared memory: {left:?}");
    let root = Path::new(run["iceoryx2_root"].as_str().expect("iceoryx2_root"));
    assert!(!root.exists(), "run {run_id} left {}", root.display());
}

/// The numbers of a report file that must agree between two runs of the same
/// scenario, as written: `(path, literal)` from the raw text (see [`raw_json`]),
/// `passed`, `tolerance` and every vehicle's errors, cost, lateral speed and desired
/// offset.
pub fn report_numbers(path: &Path) -> Vec<(String, String)> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    const KEYS: [&str; 5] = [
        "terminal_error",
        "final_error",
        "cost",
        "max_lateral_after_tf",
        "desired.",
    ];
    raw_json::scalars(&text)
        .into_iter()
        .filter(|(key, _)| {
            key == "passed"
                || key == "tolerance"
                || key.strip_prefix("vehicles[").is_some_and(|rest| {
                    rest.split_once("].").is_some_and(|(_, k)| {
                        KEYS.iter()
                            .any(|want| k == *want || (want.ends_with('.') && k.starts_with(want)))
                    })
                })
        })
        .collect()
}

/// Asserts that two reports hold the same numbers, bit for bit: each literal is
/// parsed by Rust's correctly rounded `f64::from_str` (not by serde_json), and
/// booleans must be the same word.
pub fn assert_same_report_numbers(a: &Path, b: &Path) {
    let (na, nb) = (report_numbers(a), report_numbers(b));
    let keys = |n: &[(String, String)]| n.iter().map(|(k, _)| k.clone()).collect::<Vec<_>>();
    assert_eq!(
        keys(&na),
        keys(&nb),
        "{} and {} report different keys",
        a.display(),
        b.display()
    );
    assert!(na.len() > 3, "{}: too few numbers: {na:?}", a.display());
    let differ: Vec<String> = na
        .iter()
        .zip(&nb)
        .filter(
            |((_, x), (_, y))| match (x.parse::<f64>(), y.parse::<f64>()) {
                (Ok(x), Ok(y)) => x.to_bits() != y.to_bits(),
                _ => x != y,
            },
        )
        .map(|((k, x), (_, y))| format!("{k}: {x} vs {y}"))
        .collect();
    assert!(
        differ.is_empty(),
        "{} of {} numbers differ between {} and {}:\n  {}",
        differ.len(),
        na.len(),
        a.display(),
        b.display(),
        differ.join("\n  ")
    );
}

/// The report entry of vehicle `id`.
pub fn vehicle(report: &serde_json::Value, id: &str) -> serde_json::Value {
    let vehicles = report["vehicles"].as_array().expect("vehicles");
    vehicles
        .iter()
        .find(|v| v["id"] == id)
        .unwrap_or_else(|| panic!("no vehicle {id} in the report"))
        .clone()
}

/// `formation simulate FILE` into `dir/simulated` (the reference result); the folder.
pub fn simulated(file: &Path, dir: &TestDir) -> PathBuf {
    let out = dir.path("simulated");
    let run = formation(&[
        "simulate",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code(&run), 0, "{}", stderr(&run));
    out
}

/// A file's bytes (a test fails naming the file if it cannot be read).
pub fn bytes(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}
