//! `FORMATION_BUILD_ID`: a new identity each time any source of the agents, the
//! runtime or the launcher changes (this script reruns then, and the time it ran is
//! the identity). `formation` and `formation-agent` both carry it; the launcher
//! starts its agents from a `formation-agent` only if it carries the launcher's own
//! (`cargo run` rebuilds `formation` alone, and would otherwise start a stale agent).

use std::time::{SystemTime, UNIX_EPOCH};

fn main() {
    for source in [
        "../agents",
        "../runtime",
        "src",
        "command/agent.rs",
        "../Cargo.lock",
    ] {
        println!("cargo:rerun-if-changed={source}");
    }
    let id = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_nanos())
        .unwrap_or(0);
    println!("cargo:rustc-env=FORMATION_BUILD_ID={id}");
}
