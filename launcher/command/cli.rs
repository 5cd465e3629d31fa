//! Command-line interface of `formation` (clap).

use clap::{Parser, Subcommand};

/// Finite-time formation tracking on SE(2) and SE(3).
///
/// Exit codes: 0 passed, 1 a terminal error exceeds the tolerance, 2 bad input or
/// usage, 3 runtime failure.
#[derive(Debug, Parser)]
#[command(
    name = "formation",
    version = formation_launcher::launch::spawn::BUILD_VERSION,
    about,
    long_about = None,
    after_help = "Exit codes: 0 passed, 1 a terminal error exceeds the tolerance, 2 bad input or usage, 3 runtime failure."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Validate a scenario file and print what it describes.
    Check(formation_launcher::commands::check::CheckArgs),
    /// Run a scenario in this one process and write report, trajectory and plots.
    Simulate(formation_launcher::commands::simulate::SimulateArgs),
    /// A Monte Carlo study: simulate every combination of seeds, varied keys and laws
    /// on every core; write study.csv, study.svg and a summary table.
    Study(formation_launcher::commands::study::StudyArgs),
    /// Run a scenario with one OS process per vehicle over iceoryx2 shared memory.
    Launch(Box<formation_launcher::commands::launch::LaunchArgs>),
    /// Play every ROS 2 vehicle of a scenario as a simulated robot over rmw_zenoh's
    /// wire format (a demo beside `launch --mode realtime`, with no ROS installed).
    Robot(formation_launcher::commands::robot::RobotArgs),
    /// Write a run folder's record for robotics viewers (run.mcap) from its outputs.
    Export(formation_launcher::commands::export::ExportArgs),
    /// Compute a realtime run again in one process from its record (inputs.csv) and
    /// compare it with the run's trajectory.csv; or replay it with another law.
    Replay(formation_launcher::commands::replay::ReplayArgs),
    /// Make a CA and one certificate per host for mutually authenticated multi-host
    /// runs (`launch --host NAME --tls DIR`).
    Certs(formation_launcher::commands::certs::CertsArgs),
    /// Write a scenario with a generated tree (chain, star, binary or random).
    Generate(formation_launcher::commands::generate::GenerateArgs),
    /// Watch a running launch live: per agent its step, error, twist, input ages, faults.
    Top(formation_launcher::top::TopArgs),
    /// Remove what dead runs left in /dev/shm and iceoryx2's folders (live runs are kept).
    Clean(formation_launcher::commands::clean::CleanArgs),
    /// Internal: read a live launch's states as an observer (tests/observers.rs).
    #[command(hide = true)]
    Observe(formation_launcher::commands::observe::ObserveArgs),
    /// Internal: one process of a launched run.
    #[command(hide = true)]
    Agent(formation_launcher::commands::agent::AgentArgs),
    /// Measure the runtime against its baselines.
    #[command(subcommand)]
    Bench(BenchCommand),
    /// Internal: a peer process of `bench latency`.
    #[command(hide = true)]
    BenchPeer(formation_bench::latency::PeerArgs),
    /// Internal: a process of the CPU floor of `bench tree`.
    #[command(hide = true)]
    BenchFloorAgent(formation_bench::tree::floor::agent::FloorAgentArgs),
}

#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// One-way latency of the state message between two processes, with baselines.
    Latency(formation_bench::latency::LatencyArgs),
    /// Deterministic vehicle-steps per second of a launch, against `simulate`; start-up time.
    Throughput(formation_bench::throughput::ThroughputArgs),
    /// A long run's outputs end to end and in parts, beside their floors.
    Outputs(formation_bench::outputs::OutputsArgs),
    /// The cost of vehicles' bodies per vehicle-step in simulate and launch, against ideal bodies.
    Plant(formation_bench::plant::PlantArgs),
    /// ROS 2 robots in a realtime launch: command latency against zenoh-raw, pose
    /// age, and a SIGKILLed vehicle's robot's stop.
    Robots(formation_bench::robots::RobotsArgs),
    /// Realtime message age by depth and per edge on a generated tree.
    Tree(formation_bench::tree::TreeArgs),
    /// All benchmarks over fleet sizes 1..1024, written as CSV and SVG plots.
    Sweep(formation_bench::sweep::SweepArgs),
}
