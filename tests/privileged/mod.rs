//! Tests that need root: each runs its body inside a private mount namespace with a
//! tmpfs of its own on /dev/shm (so it never touches other runs of the machine),
//! and may run `formation` as other users (`setpriv`). Without the privileges the
//! test says why and passes vacuously, except under `FORMATION_REQUIRE_NETNS=1`
//! (set by `.ci/run`, which runs as root), where a missing capability fails it.

#![allow(dead_code)]

use std::path::Path;
use std::process::{Command, Output, Stdio};

const INSIDE: &str = "FORMATION_TEST_PRIVATE_SHM";

/// Runs the calling test (`name`, its full path as `cargo test` shows it) again in
/// a private mount namespace with its own /dev/shm and asserts it passed there.
/// Returns `true` when called inside (the caller then runs its body).
pub fn isolated(name: &str) -> bool {
    if std::env::var_os(INSIDE).is_some() {
        return true;
    }
    let required = std::env::var("FORMATION_REQUIRE_NETNS").is_ok_and(|v| v == "1");
    let probe = Command::new("unshare")
        .args(["--mount", "--propagation", "private", "true"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status();
    if !probe.is_ok_and(|s| s.success()) {
        assert!(
            !required,
            "{name}: cannot create a mount namespace (unshare --mount) but FORMATION_REQUIRE_NETNS=1"
        );
        eprintln!("{name}: skipped: needs root (unshare --mount) for a private /dev/shm");
        return false;
    }
    let exe = std::env::current_exe().expect("the test binary");
    let out = Command::new("unshare")
        .args(["--mount", "--propagation", "private", "--", "sh", "-c"])
        .arg(r#"mount -t tmpfs -o mode=1777 tmpfs /dev/shm && exec "$@""#)
        .arg("sh")
        .arg(exe)
        .args(["--exact", name, "--nocapture", "--test-threads", "1"])
        .env(INSIDE, "1")
        .output()
        .expect("running the test in a private mount namespace");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.status.success() && text.contains("1 passed"),
        "{name} failed in its private namespace:\n{text}"
    );
    false
}

/// A user id nobody on this machine uses (tests create no account; setpriv takes
/// any number).
pub const USER_A: u32 = 61_001;
pub const USER_B: u32 = 61_002;
pub const USER_C: u32 = 61_003;

/// `program args...` as user `uid` (group `uid`, no supplementary groups).
pub fn as_user(uid: u32, program: &Path) -> Command {
    let mut c = Command::new("setpriv");
    c.arg(format!("--reuid={uid}"))
        .arg(format!("--regid={uid}"))
        .arg("--clear-groups")
        .arg("--")
        .arg(program);
    c
}

/// Runs `cmd` to completion.
pub fn output(mut cmd: impl std::borrow::BorrowMut<Command>) -> Output {
    cmd.borrow_mut().output().expect("running a command")
}

/// A folder that user `uid` owns (mode 0700).
pub fn folder_of(uid: u32, path: &Path) {
    std::fs::create_dir_all(path).expect("creating a folder");
    std::os::unix::fs::chown(path, Some(uid), Some(uid)).expect("chown");
}

/// Names in /dev/shm.
pub fn shm_names() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir("/dev/shm")
        .expect("/dev/shm")
        .filter_map(Result::ok)
        .map(|e| e.file_name().to_string_lossy().to_string())
        .collect();
    names.sort();
    names
}
