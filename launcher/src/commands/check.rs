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
            bodies(&s)?;
            robots(&s);
            placement(&s);
            return Ok(Exit::Passed);
        }
    };
    summary(&args.scenario, "", &s);
    memory(&s);
    bodies(&s)?;
    robots(&s);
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

/// Steps of a scenario (agents times steps to tf) up to which `check` simulates it to
/// see whether its laws ask for more than the bodies' `max_twist` before tf: about
/// 224 MB of records (two of 56 bytes per agent-step) at most.
const QUICK_SIMULATE_CELLS: u64 = 2_000_000;

/// Each ROS 2 robot in one line: its topics and types, its domain and limits.
fn robots<G: LieGroup>(s: &Scenario<G>) {
    for (_, v, r) in s.robots() {
        println!(
            "  {}: ROS 2 robot {}: {:?} on {}, {:?} from {}, domain {}, stale after {} s, \
             start within {} of its pose{} (realtime launches only; simulate stands its body in)",
            v.id,
            r.namespace,
            r.cmd_type,
            r.cmd_topic(),
            r.pose_type,
            r.pose_topic(),
            r.domain,
            r.stale_after,
            r.start_tolerance,
            if r.max_twist.is_some() {
                ", commands clamped to max_twist"
            } else {
                ""
            }
        );
    }
}

/// Each vehicle's body in one line, and a warning for each vehicle whose law asks,
/// before tf, for more than its `max_twist` allows (then the formation cannot be
/// reached at tf).
fn bodies<G: LieGroup>(s: &Scenario<G>) -> anyhow::Result<()> {
    if !s.has_plants() {
        return Ok(());
    }
    for v in &s.vehicles {
        println!("  {}: body: {}", v.id, v.plant.describe());
    }
    if !s.vehicles.iter().any(|v| v.plant.is_limited()) {
        return Ok(());
    }
    let cells = (s.steps_to_tf + 1).saturating_mul(s.vehicles.len() as u64 + 1);
    if cells > QUICK_SIMULATE_CELLS {
        println!(
            "  (max_twist not compared with the laws: {cells} agent-steps to tf is more than check simulates; `formation simulate` reports each vehicle's peak_twist and saturated_s)"
        );
        return Ok(());
    }
    // Up to tf only (what comes after cannot change what came before).
    let mut to_tf = s.clone();
    to_tf.t_end = s.tf;
    to_tf.steps_total = s.steps_to_tf;
    let trajectory = formation_runtime::sim::try_simulate(&to_tf)?;
    let tf = s.steps_to_tf as usize;
    for (k, v) in s.vehicles.iter().enumerate() {
        let names = G::KIND.twist_keys();
        for (c, name) in names.iter().enumerate() {
            let max = G::tangent_coord(v.plant.max_twist, c);
            let asked = trajectory[k + 1][..tf]
                .iter()
                .map(|st| G::tangent_coord(st.twist, c).abs())
                .fold(0.0, f64::max);
            if asked > max {
                println!(
                    "  warning: {}: the law asks |{name}| up to {asked:.4} but max_twist.{name} = {max}: the formation cannot be reached at tf",
                    v.id
                );
            }
        }
    }
    Ok(())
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
