//! `formation bench throughput`: deterministic vehicle-steps per second against `simulate`.

use crate::exit::Exit;
use clap::Args;

#[derive(Debug, Args)]
pub struct ThroughputArgs {}

pub fn run(_args: &ThroughputArgs) -> anyhow::Result<Exit> {
    anyhow::bail!("not built yet")
}
