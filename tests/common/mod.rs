//! Helpers shared by the integration tests: a private folder per test, running the
//! real `formation` binary, and checking that a run left nothing behind.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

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

/// The numbers of a report that must agree between two runs of the same scenario.
pub fn report_numbers(report: &serde_json::Value) -> Vec<(String, String)> {
    let mut out = vec![("passed".to_string(), report["passed"].to_string())];
    for v in report["vehicles"].as_array().expect("vehicles") {
        for key in [
            "terminal_error",
            "final_error",
            "cost",
            "max_lateral_after_tf",
            "desired",
        ] {
            out.push((format!("{}.{key}", v["id"]), v[key].to_string()));
        }
    }
    out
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
