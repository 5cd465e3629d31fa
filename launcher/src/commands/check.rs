//! `formation check SCENARIO`: validate only.

use crate::exit::Exit;
use clap::Args;
use formation_runtime::lie::LieGroup;
use formation_runtime::record::memory::{Estimate, Holder, human};
use formation_runtime::scenario::{self, AnyScenario, Scenario};
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct CheckArgs {
    /// The scenario file (TOML).
    pub scenario: PathBuf,
}

pub fn run(args: &CheckArgs) -> anyhow::Result<Exit> {
    let s = match scenario::load_any(&args.scenario)? {
        AnyScenario::Se2(s) => s,
        AnyScenario::Se3(s) => {
            summary(&args.scenario, "SE3, ", &s);
            memory(&s);
            placement(&s);
            return Ok(Exit::Passed);
        }
    };
    summary(&args.scenario, "", &s);
    memory(&s);
    for v in s.vehicles.iter().filter(|v| v.nonholonomic_heading) {
        println!(
            "  {}: non-holonomic heading (eq. 30) resolved to {:.4} rad",
            v.id,
            v.desired.theta()
        );
    }
    placement(&s);
    Ok(Exit::Passed)
}

/// What `simulate` and `launch` will compare with this machine's limits.
fn memory<G: LieGroup>(s: &Scenario<G>) {
    let simulate = Estimate::of(s, Holder::Simulate);
    let monitor = Estimate::of(s, Holder::Monitor { realtime: false });
    println!(
        "  memory: about {} for simulate, {} for the monitor of a deterministic launch",
        human(simulate.bytes),
        human(monitor.bytes)
    );
}

fn placement<G: LieGroup>(s: &Scenario<G>) {
    if s.placement.is_explicit() {
        println!("  {}", s.describe_placement());
    }
}

/// The first line: what the file asks for (`group` is `"SE3, "` or empty for SE(2),
/// whose line is as it always was).
fn summary<G: LieGroup>(path: &Path, group: &str, s: &Scenario<G>) {
    println!(
        "{}: ok: {group}{} vehicles, depth {}, {} law ({}), tf = {} ({} steps), t_end = {} ({} steps)",
        path.display(),
        s.vehicles.len(),
        s.depth(),
        s.law.kind.name(),
        s.law.discretization.name(),
        s.tf,
        s.steps_to_tf,
        s.t_end,
        s.steps_total
    );
}
