//! `formation bench latency --quick --json`, run once as a child process; its table
//! is kept as latency.txt and its rows as latency.json.

use std::path::Path;
use std::process::Command;

use anyhow::{Context, bail};

use crate::throughput::launch::{run_captured, tail};

pub fn run(exe: &Path, dir: &Path) -> anyhow::Result<()> {
    let json = dir.join("latency.json");
    let txt = dir.join("latency.txt");
    // No stale result of an earlier sweep may pass for this one's.
    for old in [&json, &txt] {
        if old.exists() {
            std::fs::remove_file(old)
                .with_context(|| format!("cannot remove {}", old.display()))?;
        }
    }
    let mut cmd = Command::new(exe);
    cmd.args(["bench", "latency", "--quick", "--json"])
        .arg(&json);
    let (status, stdout, stderr) = run_captured(cmd)?;
    if !status.success() {
        bail!(
            "`formation bench latency --quick --json` failed ({status})\n--- stderr ---\n{}",
            tail(&stderr)
        );
    }
    std::fs::write(&txt, stdout).with_context(|| format!("cannot write {}", txt.display()))
}
