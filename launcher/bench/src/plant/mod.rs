//! `formation bench plant`: the cost of vehicles' bodies per vehicle-step, in
//! `simulate` (timed in this process) and in a deterministic `launch` (its report's
//! `runtime.wall_s`), against the same tree with ideal bodies, measured alternately in
//! one sitting (every simulate round first, then every launch round) and reported as
//! ratios.
//!
//! Two bodies: `typical` (lag, limits, a disturbance, process and measurement noise)
//! and `full` (the same with a 2-step delay carried forward and 5 % dropout, whose
//! compensation propagates the pose twice more per step).

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use clap::Args;
use formation_launcher::exit::{BadInput, Exit};
use formation_runtime::scenario::{self, Shape};
use formation_runtime::sim;
use serde::Serialize;

use crate::throughput::launch::{Mode, launch};
use crate::throughput::{exe, sizing};

/// The bodies measured, as `[plant]` tables.
pub const BODIES: [(&str, &str); 4] = [
    ("ideal", ""),
    (
        "actuators",
        "lag = 0.05\nmax_twist = { vx = 50.0, vy = 50.0, omega = 20.0 }\n\
         disturbance = { vx = 0.01, vy = 0.0, omega = 0.005 }\n",
    ),
    (
        "typical",
        "lag = 0.05\nmax_twist = { vx = 50.0, vy = 50.0, omega = 20.0 }\n\
         disturbance = { vx = 0.01, vy = 0.0, omega = 0.005 }\n\
         process_noise = { vx = 0.001, vy = 0.001, omega = 0.001 }\n\
         pose_noise = { x = 0.0001, y = 0.0001, theta = 0.0001 }\nseed = 1\n",
    ),
    (
        "full",
        "lag = 0.05\nmax_twist = { vx = 50.0, vy = 50.0, omega = 20.0 }\n\
         disturbance = { vx = 0.01, vy = 0.0, omega = 0.005 }\n\
         process_noise = { vx = 0.001, vy = 0.001, omega = 0.001 }\n\
         pose_noise = { x = 0.0001, y = 0.0001, theta = 0.0001 }\n\
         delay_steps = 2\ncompensate_delay = true\ndropout = 0.05\nseed = 1\n",
    ),
];

#[derive(Debug, Args)]
pub struct PlantArgs {
    /// Vehicles of the generated binary tree.
    #[arg(long, default_value_t = 64)]
    pub agents: usize,
    /// Steps of each run [default: 2000, 300 with --quick].
    #[arg(long)]
    pub steps: Option<u64>,
    /// Measurements of each body, taken in turn [default: 5, 2 with --quick].
    #[arg(long)]
    pub repeat: Option<usize>,
    /// Short runs (checks the tool, not the figures).
    #[arg(long)]
    pub quick: bool,
    /// Time `simulate` and the floors only (no launches: quicker, for profiling the
    /// bodies' step).
    #[arg(long)]
    pub simulate_only: bool,
    /// Also write the result as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
}

/// One body's medians.
#[derive(Debug, Clone, Serialize)]
pub struct BodyCost {
    pub body: &'static str,
    pub simulate_ns_per_vehicle_step: f64,
    pub simulate_ratio_to_ideal: f64,
    /// `None` with `--simulate-only`.
    pub launch_ns_per_vehicle_step: Option<f64>,
    pub launch_ratio_to_ideal: Option<f64>,
    /// The CPU every process of the launch spent in its loop (`cpu/<id>.json`,
    /// summed), per vehicle-step, ns (median).
    pub launch_cpu_ns_per_vehicle_step: Option<f64>,
    /// That CPU spread over every core, against the ideal body's launch: the least
    /// ratio a launch that spends it can have (a launch over it waited besides).
    pub launch_cpu_floor_ratio: Option<f64>,
    /// The ideal launch's CPU plus what the body's spec asks of every vehicle-step
    /// alone (the noise floor for a noisy body, and the compensation floor for one
    /// whose delay is carried forward), spread over every core, against the ideal
    /// launch: the least ratio a launch of this body can have.
    pub launch_floor_ratio: Option<f64>,
}

#[derive(Debug, Clone, Serialize)]
pub struct PlantCost {
    pub agents: usize,
    pub steps: u64,
    pub repeat: usize,
    pub bodies: Vec<BodyCost>,
    /// What the noise of a noisy body alone costs per vehicle-step, ns (median).
    pub noise_floor_ns: f64,
    /// What carrying a 2-step-old measurement forward costs alone per vehicle-step, ns
    /// (median): two more propagations `m exp(xi dt)` and a dropout draw (the full
    /// body's delay line and dropout).
    pub compensation_floor_ns: f64,
    /// (ideal simulate + measured record floor + noise floor + compensation floor) /
    /// ideal simulate: the least ratio the full body can have in simulate.
    pub full_body_floor_ratio: f64,
    /// (ideal simulate + noise floor) / ideal simulate: the least ratio a noisy body
    /// can have.
    pub noisy_floor_ratio: f64,
    /// What the bodies' second record alone costs per vehicle-step, ns (median), for
    /// bodies whose sensors are exact (the actuators body): the applied twists,
    /// allocated and written once per cell, as every such run keeps them (plant.csv
    /// is written from them and the trajectory).
    pub record_floor_ns: f64,
    /// The same for bodies that measure (the noisy bodies): measured poses and
    /// applied twists, a record the size of the trajectory.
    pub measured_record_floor_ns: f64,
    /// (ideal simulate + record floor) / ideal simulate: the least ratio any body
    /// can have in simulate.
    pub body_floor_ratio: f64,
    /// (ideal simulate + measured record floor + noise floor) / ideal simulate: the
    /// least ratio a noisy body can have in simulate (it keeps its record and draws
    /// the noise).
    pub noisy_body_floor_ratio: f64,
}

pub fn run(args: &PlantArgs) -> anyhow::Result<Exit> {
    let steps = args.steps.unwrap_or(if args.quick { 300 } else { 2000 });
    let repeat = args.repeat.unwrap_or(if args.quick { 2 } else { 5 });
    if repeat == 0 {
        return Err(BadInput("--repeat must be at least 1".into()).into());
    }
    let sized = sizing::sized(Shape::Binary, args.agents, 1, steps)?;
    let texts: Vec<(&str, String)> = BODIES
        .iter()
        .map(|(name, plant)| (*name, with_plant(&sized.text, plant)))
        .collect();
    let scenarios = texts
        .iter()
        .map(|(name, text)| {
            scenario::parse(text, std::path::Path::new(&format!("{name}.toml")))
                .with_context(|| format!("the {name} body's scenario"))
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    let cells = (args.agents as f64) * (steps + 1) as f64;
    let mut simulate_s = vec![Vec::new(); BODIES.len()];
    let mut floor_s = Vec::new();
    let mut compensation_s = Vec::new();
    let mut record_s = Vec::new();
    let mut measured_record_s = Vec::new();
    let mut launch_s = vec![Vec::new(); BODIES.len()];
    let mut launch_cpu_s = vec![Vec::new(); BODIES.len()];
    eprintln!(
        "bench plant: a binary tree of {} vehicles, {steps} steps, each body {repeat} times in turn ...",
        args.agents
    );
    // Every simulate first, the launches after: no simulate is timed in the wake of a
    // launch of 66 processes (the machine's caches and free memory as it left them).
    for r in 0..repeat {
        for (b, s) in scenarios.iter().enumerate() {
            let began = Instant::now();
            let t = sim::try_simulate(black_box(s))?;
            simulate_s[b].push(began.elapsed().as_secs_f64());
            drop(black_box(t));
        }
        floor_s.push(noise_floor(cells as u64));
        compensation_s.push(compensation_floor(cells as u64));
        record_s.push(record_floor(&scenarios[1])?);
        measured_record_s.push(record_floor(&scenarios[2])?);
        eprintln!("  {}/{repeat} simulate, every body and the floors", r + 1);
    }
    if !args.simulate_only {
        let exe = exe::Exe::pinned()?;
        for r in 0..repeat {
            for (b, (name, text)) in texts.iter().enumerate() {
                let launched = launch(
                    exe.path(),
                    &format!("plant-{name}"),
                    text,
                    Mode::Deterministic,
                )?;
                launch_s[b].push(launched.runtime.wall_s);
                launch_cpu_s[b].push(loop_cpu_s(&launched.cpu));
                eprintln!("  {}/{repeat} launch {name}", r + 1);
            }
        }
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let sim_med: Vec<f64> = simulate_s.iter_mut().map(median).collect();
    let launch_med: Vec<Option<f64>> = launch_s
        .iter_mut()
        .map(|v| (!v.is_empty()).then(|| median(v)))
        .collect();
    let launch_cpu_med: Vec<Option<f64>> = launch_cpu_s
        .iter_mut()
        .map(|v| (!v.is_empty()).then(|| median(v)))
        .collect();
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get()) as f64;
    let floor = median(&mut floor_s);
    let compensation = median(&mut compensation_s);
    let record = median(&mut record_s);
    let measured_record = median(&mut measured_record_s);
    let result = PlantCost {
        agents: args.agents,
        steps,
        repeat,
        noise_floor_ns: floor / cells * 1e9,
        compensation_floor_ns: compensation / cells * 1e9,
        full_body_floor_ratio: (sim_med[0] + measured_record + floor + compensation) / sim_med[0],
        noisy_floor_ratio: (sim_med[0] + floor) / sim_med[0],
        record_floor_ns: record / cells * 1e9,
        measured_record_floor_ns: measured_record / cells * 1e9,
        body_floor_ratio: (sim_med[0] + record) / sim_med[0],
        noisy_body_floor_ratio: (sim_med[0] + measured_record + floor) / sim_med[0],
        bodies: BODIES
            .iter()
            .enumerate()
            .map(|(b, (name, _))| BodyCost {
                body: name,
                simulate_ns_per_vehicle_step: sim_med[b] / cells * 1e9,
                simulate_ratio_to_ideal: sim_med[b] / sim_med[0],
                launch_ns_per_vehicle_step: launch_med[b].map(|l| l / cells * 1e9),
                launch_ratio_to_ideal: launch_med[b].zip(launch_med[0]).map(|(l, i)| l / i),
                launch_cpu_ns_per_vehicle_step: launch_cpu_med[b].map(|c| c / cells * 1e9),
                launch_cpu_floor_ratio: launch_cpu_med[b]
                    .zip(launch_med[0])
                    .map(|(c, i)| c / cores / i),
                launch_floor_ratio: launch_cpu_med[0]
                    .zip(launch_med[0])
                    .map(|(c, i)| (c + spec_work(name, floor, compensation)) / cores / i),
            })
            .collect(),
    };
    println!(
        "bodies' cost per vehicle-step, {} vehicles x {} steps, median of {repeat} (ratios to the ideal body, same sitting):",
        result.agents, result.steps
    );
    println!("body      simulate ns   ratio   launch ns   ratio");
    let or_dash = |v: Option<f64>, decimals: usize| {
        v.map_or_else(|| "-".to_string(), |v| format!("{v:.decimals$}"))
    };
    for b in &result.bodies {
        println!(
            "{:<8}  {:>11.1}  {:>6.3}  {:>10}  {:>6}",
            b.body,
            b.simulate_ns_per_vehicle_step,
            b.simulate_ratio_to_ideal,
            or_dash(b.launch_ns_per_vehicle_step, 1),
            or_dash(b.launch_ratio_to_ideal, 3)
        );
    }
    println!(
        "noise floor: {:.1} ns per vehicle-step (two twists' normals and the measurement's exp): a noisy body costs at least {:.3}x the ideal in simulate",
        result.noise_floor_ns, result.noisy_floor_ratio
    );
    println!(
        "record floor: {:.1} ns per vehicle-step (the bodies' second record, allocated and written: the applied twists of exact sensors): any body costs at least {:.3}x the ideal in simulate",
        result.record_floor_ns, result.body_floor_ratio
    );
    println!(
        "both: a noisy body costs at least {:.3}x the ideal in simulate (its record, measured poses and applied twists, {:.1} ns, and the noise)",
        result.noisy_body_floor_ratio, result.measured_record_floor_ns
    );
    println!(
        "compensation floor: {:.1} ns per vehicle-step (a 2-step delay carried forward, a dropout draw): the full body costs at least {:.3}x the ideal in simulate",
        result.compensation_floor_ns, result.full_body_floor_ratio
    );
    if !args.simulate_only {
        println!(
            "launch CPU (every process's loop, summed) per vehicle-step; over {cores} cores against the ideal launch, this launch's own and the floor (the ideal launch's CPU and the body's noise and delay line alone):"
        );
        for b in &result.bodies {
            println!(
                "{:<8}  {:>8} ns  its own {}x  floor {}x",
                b.body,
                or_dash(b.launch_cpu_ns_per_vehicle_step, 1),
                or_dash(b.launch_cpu_floor_ratio, 3),
                or_dash(b.launch_floor_ratio, 3)
            );
        }
    }
    if let Some(path) = &args.json {
        let json = serde_json::to_string_pretty(&result)?;
        std::fs::write(path, json).with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(Exit::Passed)
}

/// Seconds of what body `name`'s spec asks of its vehicle-steps alone: the noise of a
/// noisy body, and with it the compensation of the full body's delay line.
fn spec_work(name: &str, noise_s: f64, compensation_s: f64) -> f64 {
    match name {
        "typical" => noise_s,
        "full" => noise_s + compensation_s,
        _ => 0.0,
    }
}

/// Seconds of CPU the processes of a launch spent in their loops, summed (a record
/// without both readings adds nothing).
fn loop_cpu_s(records: &[formation_agents::cpu::CpuRecord]) -> f64 {
    records
        .iter()
        .filter_map(|r| r.run())
        .map(|u| u.cpu_ns() as f64 * 1e-9)
        .sum()
}

/// `text` with the `[plant]` table `plant` before its first vehicle (unchanged when
/// `plant` is empty).
fn with_plant(text: &str, plant: &str) -> String {
    match (plant.is_empty(), text.find("[[vehicles]]")) {
        (false, Some(at)) => format!("{}[plant]\n{plant}\n{}", &text[..at], &text[at..]),
        _ => text.to_string(),
    }
}

/// Seconds to allocate the bodies' record of `scenario` and write every cell once,
/// as a run with bodies does besides its trajectory (the measured poses only when
/// some sensor is not exact, as the run's own record).
fn record_floor(
    scenario: &formation_runtime::scenario::Scenario<formation_runtime::lie::Se2>,
) -> anyhow::Result<f64> {
    use formation_runtime::lie::{Se2, Twist};
    use formation_runtime::trajectory::Bodies;
    let began = Instant::now();
    let mut bodies = Bodies::try_new(scenario)?;
    let agents = scenario.vehicles.len() + 1;
    let mut pose = Se2::IDENTITY;
    for i in 0..=scenario.steps_total as usize {
        for a in 0..agents {
            pose.x = black_box(i as f64);
            bodies.set(a, i, pose, Twist::new(pose.x, 0.0, 0.0));
        }
    }
    black_box(&bodies);
    let s = began.elapsed().as_secs_f64();
    drop(bodies);
    Ok(s)
}

/// Seconds that `cells` vehicle-steps of the full body's delay line take alone: its
/// 2-step-old measurement carried forward by two propagations `m exp(xi dt)`, and a
/// dropout draw (counter-based, as a body draws it).
fn compensation_floor(cells: u64) -> f64 {
    use formation_runtime::control::kinematics::propagate;
    use formation_runtime::lie::rng::CounterPrefix;
    use formation_runtime::lie::{Se2, Twist};
    let began = Instant::now();
    let mut pose = Se2::IDENTITY;
    let prefix = CounterPrefix::new(&[1, 2]);
    let mut lost = 0u64;
    for i in 0..cells {
        let xi = Twist::new(1.0, 0.0, 1e-3 * black_box(i as f64));
        let m = propagate(&pose, xi, 0.01);
        pose = black_box(propagate(&m, xi, 0.01));
        lost += u64::from(prefix.unit(&[3, black_box(i)]) < 0.05);
    }
    black_box((pose, lost));
    began.elapsed().as_secs_f64()
}

/// Seconds that `cells` vehicle-steps of noise take alone: per step two twists of
/// normal samples (pose and process noise, counter-based as a body draws them) and
/// the measurement `g exp(n)`.
fn noise_floor(cells: u64) -> f64 {
    use formation_runtime::control::kinematics::propagate;
    use formation_runtime::lie::rng::{CounterPrefix, counter_normals};
    use formation_runtime::lie::{Se2, Twist};
    let began = Instant::now();
    let mut pose = Se2::IDENTITY;
    let prefix = CounterPrefix::new(&[1, 2]);
    for i in 0..cells {
        let mut n = [0.0; 3];
        let mut w = [0.0; 3];
        counter_normals(prefix.bits(&[1, black_box(i)]), &mut n);
        counter_normals(prefix.bits(&[2, black_box(i)]), &mut w);
        let noise = Twist::new(n[0] * 1e-4, n[1] * 1e-4, n[2] * 1e-4 + w[0] * 1e-9);
        pose = black_box(propagate(&pose, noise, 1.0));
    }
    black_box(pose);
    began.elapsed().as_secs_f64()
}
