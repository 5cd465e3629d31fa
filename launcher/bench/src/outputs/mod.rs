//! `formation bench outputs`: how long a long run's outputs take, end to end and in
//! parts, beside their floors, measured in turn in one sitting.
//!
//! - `simulate` and a deterministic `launch` of a generated binary tree, end to end
//!   (child processes of this one; `--before BIN`: also another `formation`'s
//!   simulate of the same file, for the ratio before/after a change);
//! - in this process: the simulation alone, and the outputs alone (`write_outputs`:
//!   trajectory.csv, the figures, report.json);
//! - the floors: the numbers of trajectory.csv formatted alone (one thread, nothing
//!   written), the file's bytes written alone (already formatted), and `cat` of the
//!   file to /dev/null.
//!
//! A launch cannot end before its last state is recorded, and its monitor then
//! writes the same outputs as simulate: the least launch/simulate ratio is
//! (launch's start to its last state + the outputs) / simulate, printed beside it.

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

use anyhow::{Context, bail};
use clap::Args;
use formation_launcher::exit::{BadInput, Exit};
use formation_runtime::lie::Se2;
use formation_runtime::record::decimal::{push_f64, push_u64};
use formation_runtime::record::{Report, Trajectory, write_outputs};
use formation_runtime::scenario::{Scenario, Shape};
use formation_runtime::sim;
use serde::Serialize;

use crate::throughput::launch::{Mode, launch};
use crate::throughput::{exe, sizing, tempdir};

#[derive(Debug, Args)]
pub struct OutputsArgs {
    /// Vehicles of the generated binary tree.
    #[arg(long, default_value_t = 64)]
    pub agents: usize,
    /// Steps of the run [default: 50000, 2000 with --quick].
    #[arg(long)]
    pub steps: Option<u64>,
    /// Measurements of each, taken in turn; the medians are reported [default: 3,
    /// 1 with --quick].
    #[arg(long)]
    pub repeat: Option<usize>,
    /// Another `formation` binary whose simulate of the same file is timed too.
    #[arg(long)]
    pub before: Option<PathBuf>,
    /// A short run (checks the tool, not the figures).
    #[arg(long)]
    pub quick: bool,
    /// Also write the result as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
}

/// The medians, in seconds.
#[derive(Debug, Clone, Serialize)]
pub struct OutputsCost {
    pub agents: usize,
    pub steps: u64,
    pub repeat: usize,
    pub trajectory_bytes: u64,
    pub simulate_s: f64,
    pub simulate_before_s: Option<f64>,
    pub launch_s: f64,
    /// Launch's first spawn to its last state recorded (launch.json's start-up and
    /// the report's wall time).
    pub launch_to_last_state_s: f64,
    pub simulation_alone_s: f64,
    pub outputs_alone_s: f64,
    pub format_floor_s: f64,
    pub write_floor_s: f64,
    pub cat_floor_s: f64,
}

pub fn run(args: &OutputsArgs) -> anyhow::Result<Exit> {
    let steps = args.steps.unwrap_or(if args.quick { 2000 } else { 50_000 });
    let repeat = args.repeat.unwrap_or(if args.quick { 1 } else { 3 });
    if repeat == 0 {
        return Err(BadInput("--repeat must be at least 1".into()).into());
    }
    if let Some(before) = &args.before {
        if !before.is_file() {
            return Err(BadInput(format!("--before {}: no such file", before.display())).into());
        }
    }
    let sized = sizing::sized(Shape::Binary, args.agents, 1, steps)?;
    let exe = exe::Exe::pinned()?;
    let tmp = tempdir::new("outputs")?;
    let file = tmp.path().join("outputs.toml");
    std::fs::write(&file, &sized.text)
        .with_context(|| format!("cannot write {}", file.display()))?;
    eprintln!(
        "bench outputs: a binary tree of {} vehicles, {steps} steps, each measurement {repeat} times in turn ...",
        args.agents
    );
    let mut m: [Vec<f64>; 9] = Default::default();
    let mut bytes = 0;
    for r in 0..repeat {
        m[0].push(simulate_child(exe.path(), &file, &tmp.path().join("sim"))?);
        if let Some(before) = &args.before {
            m[1].push(simulate_child(before, &file, &tmp.path().join("before"))?);
        }
        let began = Instant::now();
        let launched = launch(exe.path(), "outputs", &sized.text, Mode::Deterministic)?;
        m[2].push(began.elapsed().as_secs_f64());
        m[3].push(launched.startup_s + launched.runtime.wall_s);
        let s = &sized.scenario;
        let began = Instant::now();
        let trajectory = sim::try_simulate(black_box(s))?;
        m[4].push(began.elapsed().as_secs_f64());
        let out = tmp.path().join("in-process");
        m[5].push(outputs_alone(s, &trajectory, &out)?);
        m[6].push(format_floor(&trajectory));
        let csv = out.join("trajectory.csv");
        let text = std::fs::read(&csv).with_context(|| format!("cannot read {}", csv.display()))?;
        bytes = text.len() as u64;
        m[7].push(write_floor(&text, &tmp.path().join("written.csv"))?);
        drop(text);
        m[8].push(cat_floor(&csv)?);
        eprintln!("  {}/{repeat}", r + 1);
    }
    let med = m.map(|mut v| {
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied()
    });
    let get = |i: usize| med[i].unwrap_or(f64::NAN);
    let result = OutputsCost {
        agents: args.agents,
        steps,
        repeat,
        trajectory_bytes: bytes,
        simulate_s: get(0),
        simulate_before_s: med[1],
        launch_s: get(2),
        launch_to_last_state_s: get(3),
        simulation_alone_s: get(4),
        outputs_alone_s: get(5),
        format_floor_s: get(6),
        write_floor_s: get(7),
        cat_floor_s: get(8),
    };
    print(&result);
    if let Some(path) = &args.json {
        let json = serde_json::to_string_pretty(&result)?;
        std::fs::write(path, json).with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(Exit::Passed)
}

fn print(r: &OutputsCost) {
    println!(
        "outputs of a {}-vehicle binary tree over {} steps (trajectory.csv {:.0} MB), median of {}:",
        r.agents,
        r.steps,
        r.trajectory_bytes as f64 / 1e6,
        r.repeat
    );
    println!("  simulate, end to end          {:>7.3} s", r.simulate_s);
    if let Some(before) = r.simulate_before_s {
        println!(
            "  simulate of --before          {before:>7.3} s  (this one: {:.2}x of it)",
            r.simulate_s / before
        );
    }
    println!(
        "  launch, end to end            {:>7.3} s  ({:.2}x simulate)",
        r.launch_s,
        r.launch_s / r.simulate_s
    );
    println!(
        "  launch, start to last state   {:>7.3} s  (floor of launch: + the outputs = {:.2}x simulate)",
        r.launch_to_last_state_s,
        (r.launch_to_last_state_s + r.outputs_alone_s) / r.simulate_s
    );
    println!(
        "  the simulation alone          {:>7.3} s",
        r.simulation_alone_s
    );
    println!(
        "  the outputs alone             {:>7.3} s",
        r.outputs_alone_s
    );
    println!(
        "  floor: formatting alone       {:>7.3} s  (one thread)",
        r.format_floor_s
    );
    println!("  floor: writing the bytes      {:>7.3} s", r.write_floor_s);
    println!("  floor: cat to /dev/null       {:>7.3} s", r.cat_floor_s);
}

/// Wall seconds of `exe simulate file --out dir` (the folder made afresh).
fn simulate_child(exe: &Path, file: &Path, dir: &Path) -> anyhow::Result<f64> {
    let _ = std::fs::remove_dir_all(dir);
    let began = Instant::now();
    let out = Command::new(exe)
        .arg("simulate")
        .arg(file)
        .arg("--out")
        .arg(dir)
        .stdin(Stdio::null())
        .output()
        .with_context(|| format!("cannot run {}", exe.display()))?;
    let s = began.elapsed().as_secs_f64();
    if !matches!(out.status.code(), Some(0 | 1)) {
        bail!(
            "`{} simulate` failed ({}): {}",
            exe.display(),
            out.status,
            String::from_utf8_lossy(&out.stderr)
        );
    }
    Ok(s)
}

/// Seconds of the outputs of `trajectory` written into `dir` (made afresh), as
/// simulate writes them.
fn outputs_alone(
    s: &Scenario<Se2>,
    trajectory: &Trajectory<Se2>,
    dir: &Path,
) -> anyhow::Result<f64> {
    let _ = std::fs::remove_dir_all(dir);
    std::fs::create_dir_all(dir).with_context(|| format!("cannot make {}", dir.display()))?;
    let began = Instant::now();
    let report = Report::evaluate(s, trajectory, "simulate");
    write_outputs(dir, s, trajectory, None, &report)?;
    Ok(began.elapsed().as_secs_f64())
}

/// Seconds to format every number of trajectory.csv's rows (step, time, the pose's
/// x, y, theta and the twist) on one thread into a buffer reused per step.
fn format_floor(trajectory: &Trajectory<Se2>) -> f64 {
    let began = Instant::now();
    let mut text = Vec::with_capacity(1 << 16);
    let mut total = 0;
    for step in 0..trajectory.len() {
        let t = trajectory.time(step);
        for states in trajectory.agents() {
            let s = &states[step];
            push_u64(&mut text, step as u64);
            push_f64(&mut text, t);
            for v in [s.pose.x, s.pose.y, s.pose.theta()] {
                push_f64(&mut text, v);
            }
            for v in [s.twist.vx, s.twist.vy, s.twist.omega] {
                push_f64(&mut text, v);
            }
        }
        total += text.len();
        text.clear();
    }
    black_box(total);
    began.elapsed().as_secs_f64()
}

/// Seconds to write `bytes` into a new file `path` (then removed).
fn write_floor(bytes: &[u8], path: &Path) -> anyhow::Result<f64> {
    let began = Instant::now();
    std::fs::write(path, bytes).with_context(|| format!("cannot write {}", path.display()))?;
    let s = began.elapsed().as_secs_f64();
    std::fs::remove_file(path).with_context(|| format!("cannot remove {}", path.display()))?;
    Ok(s)
}

/// Wall seconds of `cat path > /dev/null`.
fn cat_floor(path: &Path) -> anyhow::Result<f64> {
    let began = Instant::now();
    let status = Command::new("cat")
        .arg(path)
        .stdout(Stdio::null())
        .status()
        .context("cannot run cat")?;
    if !status.success() {
        bail!("cat {} failed ({status})", path.display());
    }
    Ok(began.elapsed().as_secs_f64())
}
