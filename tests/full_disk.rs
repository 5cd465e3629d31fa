//! A full filesystem (a 64 KiB tmpfs in a private mount namespace) during `simulate`:
//! exit code 3, a message naming the file and "No space left on device", and no
//! output left at all, in particular no report.json and no temporary file (issue #8).
//!
//! Needs `unshare --mount` (root, or user namespaces); skipped with a printed reason
//! when that is not permitted, unless FORMATION_REQUIRE_NETNS=1 makes it a failure.

mod common;

use common::*;
use std::process::Command;

/// Whether this machine lets the test make a private mount namespace.
fn private_mounts_permitted() -> Result<(), String> {
    let probe = Command::new("unshare")
        .args(["--mount", "--propagation", "private", "--", "true"])
        .output()
        .map_err(|e| format!("cannot run unshare: {e}"))?;
    if probe.status.success() {
        Ok(())
    } else {
        Err(format!(
            "unshare --mount failed: {}",
            String::from_utf8_lossy(&probe.stderr).trim()
        ))
    }
}

#[test]
fn a_full_filesystem_leaves_no_report_and_no_partial_file() {
    if let Err(why) = private_mounts_permitted() {
        assert!(
            std::env::var("FORMATION_REQUIRE_NETNS").as_deref() != Ok("1"),
            "FORMATION_REQUIRE_NETNS=1 but {why}"
        );
        println!("skipped: {why}");
        return;
    }
    let dir = tempfile::tempdir().expect("temp dir");
    let mnt = dir.path().join("tiny");
    std::fs::create_dir(&mnt).expect("mount point");
    // Example 1 writes a trajectory of about 600 KB: far more than 64 KiB.
    let script = r#"
        mount -t tmpfs -o size=64k,mode=0700 tmpfs "$1" || exit 97
        "$2" simulate "$3" --out "$1/out"
        code=$?
        echo "listing:"
        ls -A "$1/out"
        exit $code
    "#;
    let out = Command::new("unshare")
        .args([
            "--mount",
            "--propagation",
            "private",
            "--",
            "sh",
            "-c",
            script,
            "sh",
        ])
        .arg(&mnt)
        .arg(FORMATION)
        .arg(scenario("paper-example-1.toml"))
        .output()
        .expect("running unshare");
    let (err, listing) = (stderr(&out), stdout(&out));
    assert_ne!(code(&out), 97, "mounting the tmpfs failed: {err}");
    assert_eq!(code(&out), 3, "{err}");
    assert!(err.contains("trajectory.csv"), "names the file: {err}");
    assert!(err.contains("No space left on device"), "the cause: {err}");
    let left: Vec<&str> = listing
        .split_once("listing:")
        .map(|(_, l)| l.split_whitespace().collect())
        .unwrap_or_default();
    assert_eq!(left, [".formation-run"], "what the run left: {listing}");
}
