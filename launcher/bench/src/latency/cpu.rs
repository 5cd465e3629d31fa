//! CPU time and wake-ups per round trip of the processes of a row (the rows that cross
//! hosts): getrusage(RUSAGE_SELF), all of a process's threads, over its loop only.
//! The peer leaves its reading in the namespace's root folder for the pinging end.

use std::path::PathBuf;

use anyhow::Context;
use formation_agents::cpu::Usage;
use formation_runtime::transport::RunNamespace;
use serde::{Deserialize, Serialize};

/// One process's loop.
#[derive(Debug, Clone, Serialize)]
pub struct ProcessCpu {
    /// Which process: `ping`, `pong`, `gateway-h0`, ...
    pub process: String,
    /// Round trips over which the usage was taken.
    pub round_trips: u64,
    /// User + system time, ns.
    pub cpu_ns: u64,
    pub voluntary_switches: u64,
    pub cpu_per_round_trip_ns: f64,
    /// Voluntary context switches (the process, or one of its threads, went to
    /// sleep) per round trip.
    pub wakeups_per_round_trip: f64,
}

impl ProcessCpu {
    pub fn new(process: &str, usage: Usage, round_trips: u64) -> ProcessCpu {
        let per = |x: u64| x as f64 / round_trips.max(1) as f64;
        ProcessCpu {
            process: process.to_string(),
            round_trips,
            cpu_ns: usage.cpu_ns(),
            voluntary_switches: usage.voluntary_switches,
            cpu_per_round_trip_ns: per(usage.cpu_ns()),
            wakeups_per_round_trip: per(usage.voluntary_switches),
        }
    }
}

/// What the peer wrote.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
struct PeerReading {
    usage: Usage,
    round_trips: u64,
}

fn peer_file(ns: &RunNamespace, process: &str) -> PathBuf {
    ns.root().join(format!("{process}-cpu.json"))
}

/// The peer's side: its loop's usage and how many messages it echoed (or relayed), left
/// under the name `process` (several peers may share a namespace).
pub fn write_peer(
    ns: &RunNamespace,
    process: &str,
    usage: Usage,
    round_trips: u64,
) -> anyhow::Result<()> {
    let path = peer_file(ns, process);
    let text = serde_json::to_string(&PeerReading { usage, round_trips })?;
    std::fs::write(&path, text).with_context(|| format!("writing {}", path.display()))
}

/// The pinging side, once the peer has exited.
pub fn read_peer(ns: &RunNamespace, process: &str) -> anyhow::Result<ProcessCpu> {
    let path = peer_file(ns, process);
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let r: PeerReading = serde_json::from_str(&text)
        .with_context(|| format!("{} is not a reading", path.display()))?;
    Ok(ProcessCpu::new(process, r.usage, r.round_trips))
}
