//! `examples/attach.py`, a plain iceoryx2 client in Python (PyPI `iceoryx2` 0.10, no
//! code of this project), attached to a live realtime launch through its run.json:
//! every state it read is trajectory.csv's row of that step and agent, bit for bit.
//!
//! The interpreter is `FORMATION_PYTHON`, else `target/python/bin/python` (where
//! `.ci/run` installs examples/requirements.txt). Without one the test says so and
//! passes, unless `FORMATION_REQUIRE_PYTHON=1` (CI), where it fails.

mod common;

use common::observe::*;
use common::*;
use std::path::PathBuf;
use std::process::Command;
use std::time::Duration;

const LONG: Duration = Duration::from_secs(120);

/// The interpreter with the iceoryx2 0.10 package, if any.
fn python() -> Option<PathBuf> {
    let required = std::env::var_os("FORMATION_REQUIRE_PYTHON").is_some_and(|v| v == "1");
    let candidate = std::env::var_os("FORMATION_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo().join("target/python/bin/python"));
    let version = Command::new(&candidate)
        .args([
            "-c",
            "import importlib.metadata as m; print(m.version('iceoryx2'))",
        ])
        .output();
    let found = match &version {
        Ok(out) if out.status.success() => String::from_utf8_lossy(&out.stdout).trim().to_string(),
        Ok(out) => format!(
            "no iceoryx2 package: {}",
            String::from_utf8_lossy(&out.stderr)
        ),
        Err(e) => format!("{e}"),
    };
    if found.starts_with("0.10.") {
        return Some(candidate);
    }
    let why = format!(
        "{}: {found} (install with: python3 -m venv target/python && \
         target/python/bin/pip install -r examples/requirements.txt)",
        candidate.display()
    );
    assert!(!required, "FORMATION_REQUIRE_PYTHON=1 but {why}");
    eprintln!("skipped: no Python with iceoryx2 0.10: {why}");
    None
}

#[test]
fn attach_py_reads_the_states_of_a_live_realtime_run_bit_for_bit() {
    let Some(python) = python() else { return };
    let dir = TestDir::new("attach-py");
    let example = scenario("paper-example-1.toml");
    let out = dir.path("run");
    let launch = realtime_run(&example, &out, "4", &[], LONG);
    let mut attach = Background::start(
        "attach.py",
        Command::new(&python)
            .arg(repo().join("examples/attach.py"))
            .arg(&out),
    );
    for a in ["reference", "v1", "v2"] {
        attach.await_line(&format!("attached to {a}"), LONG);
    }
    let (status, _, launch_err) = launch.finish(LONG);
    assert_eq!(status.code(), Some(0), "{launch_err}");
    // attach.py ends once the run's iceoryx2 folder is gone.
    let (status, read, err) = attach.finish(LONG);
    assert_eq!(status.code(), Some(0), "{err}");
    assert!(!err.contains("layout"), "{err}");
    let counts = assert_read_states_match(&read, &out.join("trajectory.csv"));
    for a in ["reference", "v1", "v2"] {
        // 1001 steps in 2.5 s; Python attaches within about a second.
        assert!(
            counts.get(a).copied().unwrap_or(0) > 300,
            "{a}: {counts:?}\n{err}"
        );
    }
    assert_nothing_left(&out);
}
