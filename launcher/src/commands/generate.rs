//! `formation generate`: a scenario file with a generated tree (for trying sizes and
//! shapes; the benchmarks and tests use the same generator).

use crate::exit::{BadInput, Exit};
use clap::Args;
use formation_runtime::scenario::{Shape, generate};
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct GenerateArgs {
    /// chain, star, binary or random.
    #[arg(long, default_value = "random")]
    pub shape: Shape,
    /// Number of vehicles.
    #[arg(long, default_value_t = 16)]
    pub vehicles: usize,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Write here instead of standard output.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn run(args: &GenerateArgs) -> anyhow::Result<Exit> {
    if args.vehicles == 0 {
        return Err(BadInput("--vehicles must be at least 1".into()).into());
    }
    let text = generate(args.shape, args.vehicles, args.seed);
    match &args.out {
        Some(path) => std::fs::write(path, text)
            .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))?,
        None => print!("{text}"),
    }
    Ok(Exit::Passed)
}
