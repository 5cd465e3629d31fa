//! `formation bench latency`: one-way latency of the state message between two processes.

use clap::Args;

#[derive(Debug, Args)]
pub struct LatencyArgs {}

/// Hidden peer process of the latency benchmark.
#[derive(Debug, Args)]
pub struct PeerArgs {}

pub fn run(_args: &LatencyArgs) -> anyhow::Result<crate::exit::Exit> {
    anyhow::bail!("not built yet")
}

pub fn run_peer(_args: &PeerArgs) -> anyhow::Result<crate::exit::Exit> {
    anyhow::bail!("not built yet")
}
