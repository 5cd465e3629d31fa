//! `formation bench tree`: realtime message age by depth and per edge on a generated
//! tree, against the control period.
//!
//! The launch runs in realtime mode (every process paced by CLOCK_MONOTONIC at dt /
//! speed). The ages are those the monitor puts in report.json `runtime.edges`: per
//! step, the receive time minus the send time of the parent sample the child used.
//! A deadline miss is a step at which that sample was more than 2 steps old (or none
//! had arrived).
//!
//! It also measures where the CPU goes: every process's CPU time and wake-ups over
//! its loop ([`cpu`]), against a floor of the same processes doing one wake-up and
//! one publish per tick ([`floor`]), run right after the launch.
//!
//! With `--hosts N` the tree is split over N hosts on this machine ([`hosts`]): the
//! single-host launch of the same tree runs first as the baseline, then the split
//! one, whose cross-host edges are reported apart from its local ones (no floor: it
//! has no gateways).

pub(crate) mod cpu;
mod depth;
pub mod floor;
mod hosts;
mod table;

use formation_runtime::lie::Se2;
use std::collections::BTreeMap;

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use formation_runtime::scenario::Shape;
use serde::Serialize;

use super::throughput::exe::Exe;
use super::throughput::launch::{self, Mode};
use super::throughput::{sizing, write_json};
pub use cpu::{CpuSummary, RoleCpu};
pub use depth::{Edge, Level};
use formation_launcher::exit::{BadInput, Exit};
pub use hosts::{EdgeGroup, HostClock, SingleHost, TreeAcrossHosts};

#[derive(Debug, Args)]
pub struct TreeArgs {
    /// Shape of the generated tree: depth grows with N in a chain, fan-out in a star.
    #[arg(long, value_enum)]
    pub shape: TreeShape,
    /// Vehicles of the tree (one process each, plus reference and monitor).
    #[arg(long)]
    pub agents: usize,
    /// Also write the result as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Scenario seconds per wall-clock second (1: 100 Hz with the generated dt of 0.01 s).
    #[arg(long, default_value_t = 1.0)]
    pub speed: f64,
    /// Scenario time to run, in seconds (a whole number of steps of dt).
    #[arg(long, default_value_t = 3.0)]
    pub seconds: f64,
    /// Seed of the generated scenario.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Split the tree over this many hosts on this machine (`generate --hosts`), after
    /// the single-host launch of the same tree as the baseline.
    #[arg(long, default_value_t = 1)]
    pub hosts: usize,
    /// Run the launch's reference and vehicles (`launch --rt-priority`) and the floor's
    /// processes but its monitor under SCHED_FIFO at this priority.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u8).range(1..=99))]
    pub rt_priority: Option<u8>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TreeShape {
    Chain,
    Star,
    Binary,
}

impl TreeShape {
    pub fn shape(self) -> Shape {
        match self {
            TreeShape::Chain => Shape::Chain,
            TreeShape::Star => Shape::Star,
            TreeShape::Binary => Shape::Binary,
        }
    }
}

/// One realtime tree measurement (also its JSON form).
#[derive(Debug, Clone, Serialize)]
pub struct Tree {
    pub shape: &'static str,
    pub agents: usize,
    pub seed: u64,
    pub seconds: f64,
    pub speed: f64,
    /// Steps 0..=steps are evaluated.
    pub steps: u64,
    pub depth: usize,
    /// The control period on the wall clock, dt / speed.
    pub period_ns: f64,
    /// `launch --rt-priority` of the run (and the floor's processes but its monitor).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rt_priority: Option<u8>,
    pub startup_s: f64,
    pub wall_s: f64,
    /// States the monitor never received.
    pub missing_states: u64,
    pub rejected_states: u64,
    pub deadline_misses: u64,
    /// Steps evaluated over all edges: agents * (steps + 1).
    pub edge_steps: u64,
    pub deadline_miss_rate: f64,
    /// Median over all edges of their p50.
    pub median_edge_p50_ns: u64,
    pub worst_edge_p99_ns: u64,
    pub worst_edge_max_ns: u64,
    /// The deepest level's path p99 (sum of edge p99s from the reference).
    pub deepest_path_p99_ns: u64,
    /// CPU (user + system) of every process of the run, the launcher included, over
    /// its loop, per agent process per step.
    pub cpu_per_process_tick_ns: f64,
    /// The same for the floor: the same processes, one wake-up and one publish per
    /// tick (not run across hosts).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub floor_cpu_per_process_tick_ns: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cpu_ratio_to_floor: Option<f64>,
    /// Voluntary context switches per agent process per step.
    pub wakeups_per_process_tick: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub floor_wakeups_per_process_tick: Option<f64>,
    /// The floor's worst tree edge p99 age (a vehicle's parent sample: receive minus
    /// send time), from the same run: what one wake-up and one publish per process
    /// and tick cost the ages on this tree.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub floor_worst_edge_p99_ns: Option<u64>,
    /// The same floor with every process woken by its parent's futex word on the
    /// run's wake board instead of iceoryx2's events (one wake-up for all children).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub board_floor: Option<BoardFloor>,
    /// Role (reference, vehicle, monitor, launcher) -> CPU ns per process-tick of that role.
    pub cpu_by_role: BTreeMap<String, f64>,
    /// Role -> wake-ups per process-tick of that role.
    pub wakeups_by_role: BTreeMap<String, f64>,
    /// The details of both runs.
    pub cpu: CpuSummary,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub floor_cpu: Option<CpuSummary>,
    pub passed: bool,
    pub levels: Vec<Level>,
    pub edges: Vec<Edge>,
    /// With --hosts: the placement, cross-host edges apart, and the single-host baseline.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub across_hosts: Option<TreeAcrossHosts>,
}

/// The floor of the same tree woken through the wake board, run after the events' floor.
#[derive(Debug, Clone, Serialize)]
pub struct BoardFloor {
    /// Worst tree edge p99 age, as `floor_worst_edge_p99_ns`.
    pub worst_edge_p99_ns: Option<u64>,
    pub cpu_per_process_tick_ns: f64,
    pub wakeups_per_process_tick: f64,
    pub cpu: CpuSummary,
}

/// The worst p99 age over the floor's vehicles (the tree's edges).
fn worst_vehicle_p99(ages: &[floor::agent::FloorAges]) -> Option<u64> {
    ages.iter()
        .filter(|a| a.role == "vehicle")
        .map(|a| a.p99_ns)
        .max()
}

/// The scenario of a tree measurement (split over `hosts` hosts when more than one);
/// fails on bad arguments.
fn scenario(
    shape: Shape,
    agents: usize,
    seconds: f64,
    speed: f64,
    seed: u64,
    hosts: usize,
) -> anyhow::Result<sizing::Sized> {
    if !(speed.is_finite() && speed > 0.0) {
        return Err(BadInput(format!("--speed must be a positive number, got {speed}")).into());
    }
    let steps = sizing::steps_for_seconds(seconds)?;
    sizing::sized_on_hosts(shape, agents, seed, steps, hosts)
}

/// One realtime tree to measure.
#[derive(Debug, Clone, Copy)]
pub struct TreeRun {
    pub shape: Shape,
    pub agents: usize,
    /// Scenario time to run, in seconds.
    pub seconds: f64,
    pub speed: f64,
    pub seed: u64,
    /// `launch --rt-priority`, and the floor's processes but its monitor likewise.
    pub rt_priority: Option<u8>,
}

impl TreeRun {
    /// The generated scenario of this tree, split over `hosts` hosts (1: one host).
    fn sized(&self, hosts: usize) -> anyhow::Result<sizing::Sized> {
        let TreeRun {
            shape,
            agents,
            seconds,
            speed,
            seed,
            ..
        } = *self;
        scenario(shape, agents, seconds, speed, seed, hosts)
    }

    /// Launches `text`, a scenario of this tree, in realtime as this tree says.
    fn launch(&self, exe: &Path, label: &str, text: &str) -> anyhow::Result<launch::Launched> {
        let mode = Mode::Realtime {
            speed: self.speed,
            rt_priority: self.rt_priority,
        };
        launch::launch(exe, label, text, mode)
    }

    fn label(&self) -> String {
        format!("tree-{}-{}", self.shape, self.agents)
    }
}

pub fn measure(exe: &Path, plan: &TreeRun) -> anyhow::Result<Tree> {
    let sized = plan.sized(1)?;
    let s = &sized.scenario;
    let label = plan.label();
    let run = plan.launch(exe, &label, &sized.text)?;
    let processes = plan.agents + 2;
    let mut tree = of_run(plan, s, &run, processes)?;
    launch::check_interrupt()?;
    let floor_of = |wake| {
        floor::measure(
            exe,
            &label,
            s,
            &sized.text,
            tree.period_ns,
            plan.rt_priority,
            wake,
        )
    };
    let (floor_records, floor_ages) = floor_of(floor::agent::Wake::Events)?;
    tree.floor_worst_edge_p99_ns = worst_vehicle_p99(&floor_ages);
    let floor_cpu = cpu::summarise(&floor_records, processes, tree.steps + 1)?;
    tree.floor_cpu_per_process_tick_ns = Some(floor_cpu.per_process_tick_ns);
    tree.cpu_ratio_to_floor = Some(tree.cpu.per_process_tick_ns / floor_cpu.per_process_tick_ns);
    tree.floor_wakeups_per_process_tick = Some(floor_cpu.wakeups_per_process_tick);
    tree.floor_cpu = Some(floor_cpu);
    launch::check_interrupt()?;
    let (board_records, board_ages) = floor_of(floor::agent::Wake::Board)?;
    let board_cpu = cpu::summarise(&board_records, processes, tree.steps + 1)?;
    tree.board_floor = Some(BoardFloor {
        worst_edge_p99_ns: worst_vehicle_p99(&board_ages),
        cpu_per_process_tick_ns: board_cpu.per_process_tick_ns,
        wakeups_per_process_tick: board_cpu.wakeups_per_process_tick,
        cpu: board_cpu,
    });
    Ok(tree)
}

/// The single-host launch of the tree, then the tree split over `hosts` hosts; the
/// result is the split launch's, with the baseline in `across_hosts`.
pub fn measure_across_hosts(exe: &Path, plan: &TreeRun, hosts: usize) -> anyhow::Result<Tree> {
    let single = plan.sized(1)?;
    let split = plan.sized(hosts)?;
    let run = plan.launch(exe, &plan.label(), &single.text)?;
    let baseline = of_run(plan, &single.scenario, &run, plan.agents + 2)?;
    launch::check_interrupt()?;
    eprintln!("bench tree: launching the same tree on {hosts} hosts ...");
    let label = format!("{}-hosts-{hosts}", plan.label());
    let run = plan.launch(exe, &label, &split.text)?;
    let s = &split.scenario;
    // Every host runs a gateway: agent processes too.
    let mut tree = of_run(plan, s, &run, plan.agents + 2 + hosts)?;
    hosts::mark_edges(s, &run, &mut tree.edges);
    tree.across_hosts = Some(hosts::summarise(s, &run, &tree, &baseline));
    Ok(tree)
}

/// A tree measurement from a finished launch of `s` (`processes` agent processes,
/// gateways included), without the floor.
fn of_run(
    plan: &TreeRun,
    s: &formation_runtime::scenario::Scenario<Se2>,
    run: &launch::Launched,
    processes: usize,
) -> anyhow::Result<Tree> {
    let steps = s.steps_total;
    let agents = s.vehicles.len();
    let cpu = cpu::summarise(&run.cpu, processes, steps + 1)?;
    let period_ns = s.dt / plan.speed * 1e9;
    let edges = depth::edges(s, &run.runtime.edges)?;
    let levels = depth::levels(s, &edges);
    let edge_steps = agents as u64 * (steps + 1);
    let deadline_misses = edges.iter().map(|e| e.deadline_misses).sum();
    let mut p50s: Vec<u64> = edges.iter().map(|e| e.p50_ns).collect();
    p50s.sort_unstable();
    Ok(Tree {
        shape: plan.shape.name(),
        agents,
        seed: plan.seed,
        seconds: plan.seconds,
        speed: plan.speed,
        steps,
        depth: s.depth(),
        period_ns,
        rt_priority: plan.rt_priority,
        startup_s: run.startup_s,
        wall_s: run.runtime.wall_s,
        missing_states: run.runtime.missing_states,
        rejected_states: run.runtime.rejected_states,
        deadline_misses,
        edge_steps,
        deadline_miss_rate: deadline_misses as f64 / edge_steps as f64,
        median_edge_p50_ns: p50s[p50s.len() / 2],
        worst_edge_p99_ns: edges.iter().map(|e| e.p99_ns).max().unwrap_or(0),
        worst_edge_max_ns: edges.iter().map(|e| e.max_ns).max().unwrap_or(0),
        deepest_path_p99_ns: levels.last().map_or(0, |l| l.path_p99_ns),
        cpu_per_process_tick_ns: cpu.per_process_tick_ns,
        floor_cpu_per_process_tick_ns: None,
        cpu_ratio_to_floor: None,
        wakeups_per_process_tick: cpu.wakeups_per_process_tick,
        floor_wakeups_per_process_tick: None,
        floor_worst_edge_p99_ns: None,
        board_floor: None,
        cpu_by_role: role_map(&cpu, |r| r.cpu_per_process_tick_ns),
        wakeups_by_role: role_map(&cpu, |r| r.wakeups_per_process_tick),
        cpu,
        floor_cpu: None,
        passed: run.report.passed,
        levels,
        edges,
        across_hosts: None,
    })
}

fn role_map(cpu: &CpuSummary, f: impl Fn(&RoleCpu) -> f64) -> BTreeMap<String, f64> {
    cpu.by_role.iter().map(|(k, r)| (k.clone(), f(r))).collect()
}

pub fn run(args: &TreeArgs) -> anyhow::Result<Exit> {
    let shape = args.shape.shape();
    scenario(
        shape,
        args.agents,
        args.seconds,
        args.speed,
        args.seed,
        args.hosts,
    )?;
    eprintln!(
        "bench tree: launching a {shape} tree of {} vehicles for {} s of scenario time at speed {} (realtime) ...",
        args.agents, args.seconds, args.speed
    );
    let exe = Exe::pinned()?;
    let plan = TreeRun {
        shape,
        agents: args.agents,
        seconds: args.seconds,
        speed: args.speed,
        seed: args.seed,
        rt_priority: args.rt_priority,
    };
    let result = if args.hosts > 1 {
        measure_across_hosts(exe.path(), &plan, args.hosts)?
    } else {
        measure(exe.path(), &plan)?
    };
    print!("{}", table::render(&result));
    if let Some(path) = &args.json {
        write_json(path, &result)?;
    }
    Ok(Exit::Passed)
}
