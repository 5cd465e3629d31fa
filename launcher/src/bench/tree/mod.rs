//! `formation bench tree`: realtime message age by depth and per edge.

use crate::exit::Exit;
use clap::Args;

#[derive(Debug, Args)]
pub struct TreeArgs {}

pub fn run(_args: &TreeArgs) -> anyhow::Result<Exit> {
    anyhow::bail!("not built yet")
}
