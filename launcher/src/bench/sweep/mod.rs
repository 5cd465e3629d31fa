//! `formation bench sweep`: every benchmark over fleet sizes, as CSV and SVG.

use crate::exit::Exit;
use clap::Args;

#[derive(Debug, Args)]
pub struct SweepArgs {}

pub fn run(_args: &SweepArgs) -> anyhow::Result<Exit> {
    anyhow::bail!("not built yet")
}
