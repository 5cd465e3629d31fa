//! `formation generate`: a scenario file with a generated tree (for trying sizes and
//! shapes; the benchmarks and tests use the same generator).

use crate::exit::{BadInput, Exit};
use clap::Args;
use formation_runtime::lie::GroupKind;
use formation_runtime::scenario::Shape;
use formation_runtime::scenario::generate::generate_in;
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
    /// Split the tree over this many hosts, `h0`, `h1`, ...: whole subtrees per host,
    /// the reference and the monitor on h0 (1: no `host` keys).
    #[arg(long, default_value_t = 1)]
    pub hosts: usize,
    /// SE2 or SE3: the group the poses are written in (SE3: the reference on a
    /// climbing helix, vehicles with heights, roll and pitch).
    #[arg(long, default_value = "SE2")]
    pub group: GroupKind,
    /// Write here instead of standard output.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn run(args: &GenerateArgs) -> anyhow::Result<Exit> {
    if args.vehicles == 0 {
        return Err(BadInput("--vehicles must be at least 1".into()).into());
    }
    if args.hosts == 0 || args.hosts > args.vehicles {
        return Err(BadInput(format!(
            "--hosts must be in 1..={} (at most one host per vehicle), got {}",
            args.vehicles, args.hosts
        ))
        .into());
    }
    let text = generate_in(args.group, args.shape, args.vehicles, args.seed, args.hosts);
    match &args.out {
        Some(path) => std::fs::write(path, text)
            .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))?,
        None => print!("{text}"),
    }
    Ok(Exit::Passed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hosts_beyond_the_vehicles_are_bad_input() {
        for hosts in [0, 3] {
            let args = GenerateArgs {
                shape: Shape::Binary,
                vehicles: 2,
                seed: 1,
                hosts,
                group: GroupKind::Se2,
                out: None,
            };
            assert!(run(&args).unwrap_err().is::<BadInput>(), "--hosts {hosts}");
        }
    }
}
