//! `formation bench throughput`: deterministic vehicle-steps per second of a launch,
//! against `simulate` on the same generated scenario; start-up time apart.
//!
//! The launch's rate is counted from the start to the last state the monitor
//! recorded (report.json `runtime.wall_s`, see [`START_OFFSET_S`]), so start-up is
//! excluded; it is reported on its own (launch.json `startup_s`). A vehicle-step is
//! one vehicle's state of one step: `agents * (steps + 1)` of them per run (steps
//! 0..=steps).

mod baseline;
pub(crate) mod exe;
pub(crate) mod launch;
pub(crate) mod sizing;
mod table;
pub(crate) mod tempdir;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::{Args, ValueEnum};
use formation_runtime::scenario::{Agent, Shape};
use serde::Serialize;

use crate::tree::cpu::{self, CpuSummary};
use baseline::Budget;
use formation_launcher::exit::{BadInput, Exit};

/// What report.json `runtime.wall_s` misses of a deterministic run, in seconds: nothing.
///
/// In deterministic mode the launcher's start instant is the broadcast itself (the
/// realtime margin applies to realtime runs only), and the monitor counts `wall_s`
/// from it, so `wall_s` is the run from its first step to the last state recorded.
pub const START_OFFSET_S: f64 = 0.0;

/// Steps of a run by default, and with `--quick`.
pub const DEFAULT_STEPS: u64 = 600;
pub const QUICK_STEPS: u64 = 200;

#[derive(Debug, Args)]
pub struct ThroughputArgs {
    /// Vehicles of the generated tree (one process each, plus reference and monitor).
    #[arg(long)]
    pub agents: usize,
    /// Steps of the run: t_end = t0 + steps * dt [default: 600, 200 with --quick].
    #[arg(long)]
    pub steps: Option<u64>,
    /// Shape of the generated formation tree.
    #[arg(long, value_enum, default_value = "binary")]
    pub shape: ShapeArg,
    /// Also write the result as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Seed of the generated scenario.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Short run: 200 steps unless --steps is given, fewer simulate repetitions.
    #[arg(long)]
    pub quick: bool,
    /// Also run the deterministic pipeline's floor on the same tree in the same
    /// invocation: the same processes passing batches on (no law, no journal, no
    /// checks) and a monitor that only counts them (single host only); then the same
    /// floor with each batch journaled before it is published, as a launch's agents
    /// must.
    #[arg(long)]
    pub floor: bool,
    /// Also launch the tree split over this many hosts on this machine (`generate
    /// --hosts`: one launcher per host, joined over loopback Zenoh) and compare it with
    /// the single-host launch of the same tree in the same invocation.
    #[arg(long, default_value_t = 1)]
    pub hosts: usize,
    /// With --hosts: launch the single-host and the split tree this many times each,
    /// alternately, and report the median ratio.
    #[arg(long, default_value_t = 1)]
    pub repeat: usize,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ShapeArg {
    Chain,
    Star,
    Binary,
    Random,
}

impl ShapeArg {
    pub fn shape(self) -> Shape {
        match self {
            ShapeArg::Chain => Shape::Chain,
            ShapeArg::Star => Shape::Star,
            ShapeArg::Binary => Shape::Binary,
            ShapeArg::Random => Shape::Random,
        }
    }
}

/// What one throughput measurement gives (also its JSON form).
#[derive(Debug, Clone, Serialize)]
pub struct Throughput {
    pub agents: usize,
    pub steps: u64,
    pub shape: &'static str,
    pub seed: u64,
    /// Vehicle-steps per second of the launch, start-up excluded.
    pub vehicle_steps_per_s: f64,
    /// The same for `simulate`, best repetition.
    pub simulate_vehicle_steps_per_s: f64,
    /// The same for `simulate`, median repetition.
    pub simulate_median_vehicle_steps_per_s: f64,
    pub simulate_repetitions: usize,
    /// vehicle_steps_per_s / simulate_vehicle_steps_per_s (against the best).
    pub ratio_to_simulate: f64,
    /// launch.json: first spawn to every agent connected.
    pub startup_s: f64,
    /// First step to the last state recorded: report.json runtime.wall_s (see
    /// [`START_OFFSET_S`]).
    pub wall_s: f64,
    /// report.json runtime.wall_s as the monitor wrote it.
    pub report_wall_s: f64,
    /// The monitor reported wall_s = 0 (a run shorter than the clock's resolution):
    /// the rates of the launch are then lower bounds.
    pub wall_s_is_bound: bool,
    /// launch.json: start broadcast to the last agent's exit.
    pub run_s: f64,
    /// Whether every vehicle met the tolerance (as `launch` judged it).
    pub passed: bool,
    /// With --hosts: the split tree against this single-host launch.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub across_hosts: Option<AcrossHosts>,
    /// With --floor: the pipeline's floor on the same tree.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub floor: Option<PipelineFloor>,
    /// With --floor: the same floor, every batch journaled before it is published.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub floor_with_journal: Option<PipelineFloor>,
    /// The launch's CPU per role and process-tick (the loops', cpu/<id>.json).
    pub cpu: CpuSummary,
    /// The launch's start-up CPU per role and process (cpu/<id>.json `start`).
    pub startup_cpu: BTreeMap<String, cpu::RoleStartup>,
}

/// The deterministic pipeline's floor (`--floor`): the same tree of processes passing
/// batches on, timed the same way (start broadcast to the last state counted).
#[derive(Debug, Clone, Serialize)]
pub struct PipelineFloor {
    pub vehicle_steps_per_s: f64,
    pub wall_s: f64,
    /// vehicle_steps_per_s / simulate's best.
    pub ratio_to_simulate: f64,
    /// The launch's rate over the floor's: the share of the floor the launch reaches.
    pub launch_ratio_to_floor: f64,
    /// The most of `simulate` a launch can reach here: it takes at least the floor's
    /// wall time, and its CPU (at least the floor's plus the maths', which is
    /// simulate's best time) must fit on the machine's `cores`: simulate's time over
    /// max(floor wall, (floor CPU + simulate) / cores).
    pub bound_ratio_to_simulate: f64,
    /// The cores that bound counts.
    pub cores: usize,
    /// The floor processes' CPU per role and process-tick.
    pub cpu: CpuSummary,
}

/// The same tree split over hosts against its single-host launch, pair by pair
/// (each pair: the single-host launch, then the split one).
#[derive(Debug, Clone, Serialize)]
pub struct AcrossHosts {
    pub hosts: usize,
    /// Vehicles on each host, in the scenario's order of hosts (h0 first).
    pub vehicles_per_host: Vec<usize>,
    /// Edges whose ends are on different hosts: tree edges and edges to the monitor.
    pub cross_host_edges: usize,
    /// Of those, the tree's (parent to child).
    pub cross_host_tree_edges: usize,
    /// Median over the pairs.
    pub vehicle_steps_per_s: f64,
    /// The single-host launches' median.
    pub single_host_vehicle_steps_per_s: f64,
    /// Median over the pairs of split / single host.
    pub ratio_to_single_host: f64,
    /// Median over the split launches; per host, first spawn to every agent connected,
    /// the slowest host.
    pub startup_s: f64,
    /// Whether every split launch met the tolerance.
    pub passed: bool,
    pub pairs: Vec<Pair>,
}

/// One single-host launch and the split launch after it.
#[derive(Debug, Clone, Serialize)]
pub struct Pair {
    /// First step to the last state recorded (report.json runtime.wall_s).
    pub single_host_wall_s: f64,
    pub wall_s: f64,
    /// single_host_wall_s / wall_s: the split tree's rate over the single host's.
    pub ratio: f64,
    pub single_host_startup_s: f64,
    pub startup_s: f64,
    /// Start broadcast to the last exit (the slowest host's).
    pub single_host_run_s: f64,
    pub run_s: f64,
}

/// One measurement: the launch, then the simulate baseline on the same scenario,
/// then (with `floor`) the pipeline's floor on it.
pub fn measure(
    exe: &Path,
    shape: Shape,
    agents: usize,
    steps: u64,
    seed: u64,
    quick: bool,
    floor: bool,
) -> anyhow::Result<Throughput> {
    let sized = sizing::sized(shape, agents, seed, steps)?;
    let label = format!("throughput-{shape}-{agents}");
    let run = launch::launch(exe, &label, &sized.text, launch::Mode::Deterministic)?;
    let budget = if quick { Budget::QUICK } else { Budget::FULL };
    let sim = baseline::time_simulate(&sized.scenario, budget);
    let vehicle_steps = (agents as u64 * (steps + 1)) as f64;
    let rate = |seconds: f64| vehicle_steps / seconds.max(1e-9);
    let report_wall_s = run.runtime.wall_s;
    let wall_s = wall_of(&run);
    let launch_rate = rate(wall_s);
    let processes = agents + 2;
    let cpu = cpu::summarise(&run.cpu, processes, steps + 1)?;
    let floor_of = |journal: bool| -> anyhow::Result<PipelineFloor> {
        launch::check_interrupt()?;
        eprintln!(
            "bench throughput: the pipeline's floor on the same tree{} ...",
            if journal { ", journaled" } else { "" }
        );
        let (records, end, journaled) = crate::tree::floor::measure_pipeline(
            exe,
            &label,
            &sized.scenario,
            &sized.text,
            journal,
        )?;
        let expected = processes as u64 - 1;
        if end.states != expected * (steps + 1) {
            anyhow::bail!(
                "the pipeline's floor counted {} states, expected {}",
                end.states,
                expected * (steps + 1)
            );
        }
        // Every state but the monitor place's count, in the journals of the reference and
        // the vehicles, with `journal`.
        let written = if journal { end.states } else { 0 };
        if journaled != written {
            anyhow::bail!("the pipeline's floor journaled {journaled} states, expected {written}");
        }
        let wall_s = end.last_state_ns.saturating_sub(end.start_ns) as f64 * 1e-9;
        let cpu = cpu::summarise(&records, processes, steps + 1)?;
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let least_s = wall_s.max((cpu.total_s() + sim.best_s) / cores as f64);
        Ok(PipelineFloor {
            vehicle_steps_per_s: rate(wall_s),
            wall_s,
            ratio_to_simulate: rate(wall_s) / rate(sim.best_s),
            launch_ratio_to_floor: launch_rate / rate(wall_s),
            bound_ratio_to_simulate: sim.best_s / least_s.max(1e-9),
            cores,
            cpu,
        })
    };
    let (floor, floor_with_journal) = match floor {
        true => (Some(floor_of(false)?), Some(floor_of(true)?)),
        false => (None, None),
    };
    Ok(Throughput {
        agents,
        steps,
        shape: shape.name(),
        seed,
        vehicle_steps_per_s: launch_rate,
        simulate_vehicle_steps_per_s: rate(sim.best_s),
        simulate_median_vehicle_steps_per_s: rate(sim.median_s),
        simulate_repetitions: sim.repetitions,
        ratio_to_simulate: launch_rate / rate(sim.best_s),
        startup_s: run.startup_s,
        wall_s,
        report_wall_s,
        wall_s_is_bound: report_wall_s <= 0.0,
        run_s: run.run_s,
        passed: run.report.passed,
        across_hosts: None,
        floor,
        floor_with_journal,
        startup_cpu: cpu::startup(&run.cpu),
        cpu,
    })
}

/// First step to the last state recorded (see [`START_OFFSET_S`]).
fn wall_of(run: &launch::Launched) -> f64 {
    run.runtime.wall_s.max(0.0) + START_OFFSET_S
}

/// [`measure`], then `repeat` pairs of launches: the tree split over `hosts` hosts
/// right after a single-host launch of it (the first pair's single-host launch is
/// [`measure`]'s own).
#[allow(clippy::too_many_arguments)]
pub fn measure_across_hosts(
    exe: &Path,
    shape: Shape,
    agents: usize,
    steps: u64,
    seed: u64,
    quick: bool,
    hosts: usize,
    repeat: usize,
) -> anyhow::Result<Throughput> {
    let single = sizing::sized(shape, agents, seed, steps)?;
    let split = sizing::sized_on_hosts(shape, agents, seed, steps, hosts)?;
    let mut result = measure(exe, shape, agents, steps, seed, quick, false)?;
    let label = format!("throughput-{shape}-{agents}-hosts-{hosts}");
    let single_label = format!("throughput-{shape}-{agents}");
    let vehicle_steps = (agents as u64 * (steps + 1)) as f64;
    let mut pairs = Vec::with_capacity(repeat);
    let mut passed = true;
    let mut first = Some((result.wall_s, result.startup_s, result.run_s));
    for i in 0..repeat {
        launch::check_interrupt()?;
        let (single_wall_s, single_startup_s, single_run_s) = match first.take() {
            Some(f) => f,
            None => {
                let r = launch::launch(
                    exe,
                    &single_label,
                    &single.text,
                    launch::Mode::Deterministic,
                )?;
                (wall_of(&r), r.startup_s, r.run_s)
            }
        };
        eprintln!(
            "bench throughput: pair {}/{repeat}: launching the tree on {hosts} hosts ...",
            i + 1
        );
        let run = launch::launch(exe, &label, &split.text, launch::Mode::Deterministic)?;
        passed &= run.report.passed;
        let wall_s = wall_of(&run);
        pairs.push(Pair {
            single_host_wall_s: single_wall_s,
            wall_s,
            ratio: single_wall_s.max(1e-9) / wall_s.max(1e-9),
            single_host_startup_s: single_startup_s,
            startup_s: run.startup_s,
            single_host_run_s: single_run_s,
            run_s: run.run_s,
        });
    }
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        let n = v.len();
        if n % 2 == 1 {
            v[n / 2]
        } else {
            (v[n / 2 - 1] + v[n / 2]) / 2.0
        }
    };
    let s = &split.scenario;
    let edges = s.cross_host_edges();
    let vehicles_per_host = (0..s.placement.hosts().len())
        .map(|h| {
            (0..s.vehicles.len())
                .filter(|&k| s.placement.host_index(Agent::Vehicle(k)) == h)
                .count()
        })
        .collect();
    result.across_hosts = Some(AcrossHosts {
        hosts,
        vehicles_per_host,
        cross_host_edges: edges.len(),
        cross_host_tree_edges: edges.iter().filter(|e| e.to != Agent::Monitor).count(),
        vehicle_steps_per_s: median(
            pairs
                .iter()
                .map(|p| vehicle_steps / p.wall_s.max(1e-9))
                .collect(),
        ),
        single_host_vehicle_steps_per_s: median(
            pairs
                .iter()
                .map(|p| vehicle_steps / p.single_host_wall_s.max(1e-9))
                .collect(),
        ),
        ratio_to_single_host: median(pairs.iter().map(|p| p.ratio).collect()),
        startup_s: median(pairs.iter().map(|p| p.startup_s).collect()),
        passed,
        pairs,
    });
    Ok(result)
}

pub fn run(args: &ThroughputArgs) -> anyhow::Result<Exit> {
    let steps = args.steps.unwrap_or(if args.quick {
        QUICK_STEPS
    } else {
        DEFAULT_STEPS
    });
    let shape = args.shape.shape();
    // Bad arguments fail before anything is launched.
    sizing::sized_on_hosts(shape, args.agents, args.seed, steps, args.hosts)?;
    if args.floor && args.hosts > 1 {
        return Err(BadInput(format!(
            "--floor is the single host's pipeline floor: it cannot go with --hosts {}",
            args.hosts
        ))
        .into());
    }
    if args.repeat == 0 || (args.repeat > 1 && args.hosts < 2) {
        return Err(BadInput(format!(
            "--repeat must be at least 1, and more than 1 only with --hosts 2 or more (got --repeat {} --hosts {})",
            args.repeat, args.hosts
        ))
        .into());
    }
    eprintln!(
        "bench throughput: launching a {shape} tree of {} vehicles for {steps} steps (deterministic) ...",
        args.agents
    );
    let exe = exe::Exe::pinned()?;
    let result = if args.hosts > 1 {
        measure_across_hosts(
            exe.path(),
            shape,
            args.agents,
            steps,
            args.seed,
            args.quick,
            args.hosts,
            args.repeat,
        )?
    } else {
        measure(
            exe.path(),
            shape,
            args.agents,
            steps,
            args.seed,
            args.quick,
            args.floor,
        )?
    };
    print!("{}", table::render(&result));
    if let Some(path) = &args.json {
        write_json(path, &result)?;
    }
    Ok(Exit::Passed)
}

/// Writes `value` as pretty JSON, with a final newline.
pub(crate) fn write_json(path: &Path, value: &impl Serialize) -> anyhow::Result<()> {
    let text = serde_json::to_string_pretty(value)?;
    std::fs::write(path, text + "\n").with_context(|| format!("cannot write {}", path.display()))
}
