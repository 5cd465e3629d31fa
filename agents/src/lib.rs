//! The processes of a formation run, one OS process each: the reference, every
//! vehicle and the monitor. The launcher starts them (as `formation agent ...`),
//! they meet in the run's iceoryx2 namespace and exchange states along the tree.
//!
//! - [`reference`]: publishes the root trajectory.
//! - [`vehicle`]: subscribes to its parent, evaluates its law, publishes.
//! - [`monitor`]: subscribes to everyone, records, judges, writes the outputs.
//! - [`gateway`]: one per host of a multi-host run, carries the edges between hosts (Zenoh).
//! - [`admission`]: which states from the network are of the run (steps, times, clock).
//! - [`agent_plan`]: what one agent needs of the tree, resolved once at its start.
//! - [`ports`]: where a process opens its ports and waits for its subscribers.
//! - [`launcher_link`] and [`protocol`]: the one-line protocol on stdin/stdout with the launcher.
//! - [`scheduling`]: `SCHED_FIFO` for the realtime loops of the control path.
//! - [`cpu`]: the CPU time and wake-ups each process writes at its exit (`<out>/cpu/<id>.json`).

#![warn(clippy::undocumented_unsafe_blocks)]

pub mod admission;
pub mod agent_plan;
pub mod config;
pub mod cpu;
mod error;
pub mod gateway;
pub mod inbox;
pub mod launcher_link;
pub mod lifecycle;
pub mod monitor;
pub mod outlet;
pub mod pacing;
pub mod ports;
pub mod prefault;
pub mod protocol;
pub mod reference;
pub mod ros2;
pub mod scheduling;
pub mod topology;
pub mod vehicle;

pub use agent_plan::{AgentPlan, Feed};
pub use config::{AgentConfig, BadSample, Misbehave, Mode, NetConfig, Role};
pub use error::AgentError;

use formation_runtime::RunGroup;
use formation_runtime::scenario::{self, Scenario};

/// The state sample of group `G` (SE(2): `StateMsg`, SE(3): `StateMsg3`).
pub type Msg<G> = <G as formation_runtime::transport::WireGroup>::Msg;

/// A vehicle's step as its state message (not yet stamped).
pub fn stepped_msg<G: RunGroup>(s: formation_runtime::sim::Stepped<G>) -> Msg<G> {
    use formation_runtime::transport::StateSample as _;
    Msg::<G>::new(s.step, s.t, s.state.pose, s.state.twist)
}

/// How long an agent that has published its last state waits for the launcher's
/// `finish` (sent once the monitor has everything) before it exits anyway.
pub const LINGER: std::time::Duration = std::time::Duration::from_secs(30);

/// Runs one agent process of any role to completion (`formation agent`).
pub fn run(config: &AgentConfig) -> Result<(), AgentError> {
    let scenario = start(config)?;
    formation_runtime::on_group!(scenario, s => run_on(config, &s, gateway::run))
}

/// Runs one agent process of a local role (reference, vehicle, monitor) to completion:
/// the `formation-agent` executable, which leaves the gateway (and Zenoh) out, so that
/// each of a run's many processes loads a fifth of the code (BENCHMARKS "Start-up").
/// A gateway's configuration is refused ([`AgentError::NotLocal`]).
pub fn run_local(config: &AgentConfig) -> Result<(), AgentError> {
    let scenario = start(config)?;
    formation_runtime::on_group!(scenario, s => run_on(config, &s, refuse_gateway))
}

/// What every agent does first: tie its life to the launcher's, wait the start-up
/// delay of a fault injection, and load the run's scenario.
fn start(config: &AgentConfig) -> Result<scenario::AnyScenario, AgentError> {
    cpu::mark_phase(cpu::StartupPhase::Exec);
    lifecycle::die_with_launcher(config.launcher_pid)?;
    std::thread::sleep(config.startup_delay);
    let scenario = match &config.plan {
        Some(plan) => scenario::load_plan_any(plan)?,
        None => scenario::load_any(&config.scenario)?,
    };
    cpu::mark_phase(cpu::StartupPhase::Plan);
    Ok(scenario)
}

/// How a process runs the gateway role (or refuses it).
type GatewayRun<G> = fn(&AgentConfig, &Scenario<G>) -> Result<(), AgentError>;

fn refuse_gateway<G: RunGroup>(config: &AgentConfig, _: &Scenario<G>) -> Result<(), AgentError> {
    Err(AgentError::NotLocal(config.role))
}

/// One agent of a run on the group `G`: every process of the run is written once,
/// generic over the group, and chosen here.
fn run_on<G: RunGroup>(
    config: &AgentConfig,
    scenario: &Scenario<G>,
    gateway: GatewayRun<G>,
) -> Result<(), AgentError> {
    // A realtime run's robots are their own bodies (see `with_robots_as_bodies`).
    let launched;
    let scenario = if config.mode == Mode::Realtime && scenario.robots().next().is_some() {
        launched = scenario.clone().with_robots_as_bodies();
        &launched
    } else {
        scenario
    };
    match config.role {
        Role::Reference => reference::run(config, scenario, &AgentPlan::resolve(config, scenario)?),
        Role::Vehicle => vehicle::run(config, scenario, AgentPlan::resolve(config, scenario)?),
        Role::Monitor => monitor::run(config, scenario),
        Role::Gateway => gateway(config, scenario),
    }?;
    cpu::write_record(&config.out, &config.id, config.role.name())
}
