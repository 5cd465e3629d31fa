//! `formation bench sweep`: `bench throughput` and `bench tree` over fleet sizes 1, 4,
//! 16, 64, 256 and 1024, and `bench latency --quick` once; CSV files, SVG plots and
//! the printed tables in one folder.
//!
//! A run that fails is recorded (sweep.json `failures`, and the exit code 3) and the
//! sweep goes on; a failure of `bench latency` is recorded without failing the sweep.

mod csv;
mod latency;
mod plots;
#[cfg(test)]
mod plots_tests;
mod summary;

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use clap::Args;
use formation_runtime::scenario::Shape;
use serde::Serialize;

use super::throughput::exe::Exe;
use super::throughput::launch::check_interrupt;
use super::throughput::{self, Throughput, write_json};
use super::tree::{self, Tree};
use formation_launcher::exit::{BadInput, Exit};
use summary::Machine;

/// Fleet sizes of the sweep (those up to `--max`).
pub const SIZES: [usize; 6] = [1, 4, 16, 64, 256, 1024];
/// Largest fleet by default, and with `--quick`.
pub const DEFAULT_MAX: usize = 1024;
pub const QUICK_MAX: usize = 256;

#[derive(Debug, Args)]
pub struct SweepArgs {
    /// Folder for the CSV files, plots and tables (created if missing).
    #[arg(long, default_value = "benches/results")]
    pub out: PathBuf,
    /// Short runs: 200 throughput steps, 1 s of realtime trees, sizes up to 256
    /// unless --max is given.
    #[arg(long)]
    pub quick: bool,
    /// Largest fleet size [default: 1024, 256 with --quick].
    #[arg(long)]
    pub max: Option<usize>,
}

/// What each run of the sweep uses.
struct Plan {
    sizes: Vec<usize>,
    steps: u64,
    seconds: f64,
    quick: bool,
}

const THROUGHPUT_SHAPE: Shape = Shape::Binary;
const TREE_SHAPES: [Shape; 3] = [Shape::Chain, Shape::Star, Shape::Binary];
const SEED: u64 = 1;

#[derive(Debug, Serialize)]
struct Failure {
    bench: String,
    error: String,
}

#[derive(Debug, Serialize)]
struct Record<'a> {
    machine: &'a Machine,
    quick: bool,
    sizes: &'a [usize],
    throughput_steps: u64,
    tree_seconds: f64,
    seed: u64,
    elapsed_s: f64,
    latency: &'a str,
    failures: &'a [Failure],
}

pub fn run(args: &SweepArgs) -> anyhow::Result<Exit> {
    let max = args
        .max
        .unwrap_or(if args.quick { QUICK_MAX } else { DEFAULT_MAX });
    if max == 0 {
        return Err(BadInput("--max must be at least 1".into()).into());
    }
    let plan = Plan {
        sizes: SIZES.iter().copied().filter(|&n| n <= max).collect(),
        steps: if args.quick {
            throughput::QUICK_STEPS
        } else {
            throughput::DEFAULT_STEPS
        },
        seconds: if args.quick { 1.0 } else { 3.0 },
        quick: args.quick,
    };
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let began = Instant::now();
    let machine = Machine::here();
    let mut failures = Vec::new();
    let exe = Exe::pinned()?;
    let (throughputs, trees) = measure_all(exe.path(), &plan, &mut failures);
    let latency = if check_interrupt().is_ok() {
        run_latency(exe.path(), &args.out)
    } else {
        "skipped (interrupted)".into()
    };
    let table = summary::render(&machine, &throughputs, &trees);
    print!("{table}");
    let record = Record {
        machine: &machine,
        quick: plan.quick,
        sizes: &plan.sizes,
        throughput_steps: plan.steps,
        tree_seconds: plan.seconds,
        seed: SEED,
        elapsed_s: began.elapsed().as_secs_f64(),
        latency: &latency,
        failures: &failures,
    };
    write_outputs(&args.out, &table, &record, &throughputs, &trees)?;
    eprintln!(
        "sweep: wrote {} in {:.0} s",
        args.out.display(),
        began.elapsed().as_secs_f64()
    );
    check_interrupt()?;
    if failures.is_empty() {
        Ok(Exit::Passed)
    } else {
        for f in &failures {
            eprintln!(
                "sweep: {} failed: {}",
                f.bench,
                f.error.lines().next().unwrap_or("")
            );
        }
        Ok(Exit::RuntimeFailure)
    }
}

/// Every throughput and tree run of the plan, in size order; stops at an interrupt.
fn measure_all(
    exe: &Path,
    plan: &Plan,
    failures: &mut Vec<Failure>,
) -> (Vec<Throughput>, Vec<Tree>) {
    let total = plan.sizes.len() * (1 + TREE_SHAPES.len());
    let mut done = 0;
    let mut throughputs = Vec::new();
    let mut trees = Vec::new();
    let mut step = |what: String,
                    failures: &mut Vec<Failure>,
                    f: &mut dyn FnMut() -> anyhow::Result<String>| {
        if check_interrupt().is_err() {
            return false;
        }
        done += 1;
        eprintln!("sweep [{done}/{total}] {what} ...");
        let t = Instant::now();
        match f() {
            Ok(line) => eprintln!(
                "sweep [{done}/{total}] {what}: {line} ({:.1} s)",
                t.elapsed().as_secs_f64()
            ),
            Err(e) => {
                eprintln!("sweep [{done}/{total}] {what}: FAILED: {e:#}");
                failures.push(Failure {
                    bench: what,
                    error: format!("{e:#}"),
                });
            }
        }
        true
    };
    for &n in &plan.sizes {
        let what = format!(
            "throughput {THROUGHPUT_SHAPE} {n} vehicles, {} steps",
            plan.steps
        );
        let go = step(what, failures, &mut || {
            let t = throughput::measure(
                exe,
                THROUGHPUT_SHAPE,
                n,
                plan.steps,
                SEED,
                plan.quick,
                false,
            )?;
            let line = format!(
                "{:.3e} vehicle-steps/s = {:.2}% of simulate, start-up {:.2} s",
                t.vehicle_steps_per_s,
                100.0 * t.ratio_to_simulate,
                t.startup_s
            );
            throughputs.push(t);
            Ok(line)
        });
        if !go {
            break;
        }
        for shape in TREE_SHAPES {
            let what = format!("tree {shape} {n} vehicles, {} s realtime", plan.seconds);
            let go = step(what, failures, &mut || {
                let run = tree::TreeRun {
                    shape,
                    agents: n,
                    seconds: plan.seconds,
                    speed: 1.0,
                    seed: SEED,
                    rt_priority: None,
                };
                let t = tree::measure(exe, &run)?;
                let line = format!(
                    "edge p99 {:.1} us, path p99 {:.1} us, misses {:.3}%, start-up {:.2} s",
                    t.worst_edge_p99_ns as f64 / 1e3,
                    t.deepest_path_p99_ns as f64 / 1e3,
                    100.0 * t.deadline_miss_rate,
                    t.startup_s
                );
                trees.push(t);
                Ok(line)
            });
            if !go {
                return (throughputs, trees);
            }
        }
    }
    (throughputs, trees)
}

/// Runs `bench latency`; says how it went (a failure is recorded, not fatal).
fn run_latency(exe: &Path, dir: &Path) -> String {
    eprintln!("sweep: bench latency --quick --json ...");
    match latency::run(exe, dir) {
        Ok(()) => {
            eprintln!("sweep: bench latency: wrote latency.json and latency.txt");
            "ok".into()
        }
        Err(e) => {
            eprintln!("sweep: bench latency FAILED (recorded, sweep continues): {e:#}");
            format!("failed: {e:#}")
        }
    }
}

fn write_outputs(
    dir: &Path,
    table: &str,
    record: &Record,
    throughputs: &[Throughput],
    trees: &[Tree],
) -> anyhow::Result<()> {
    csv::write(dir, "throughput.csv", &csv::throughput(throughputs))?;
    csv::write(dir, "tree.csv", &csv::tree(trees))?;
    csv::write(dir, "tree_depth.csv", &csv::tree_levels(trees))?;
    csv::write(dir, "throughput_vs_n.svg", &plots::throughput(throughputs))?;
    csv::write(dir, "startup_vs_n.svg", &plots::startup(throughputs, trees))?;
    csv::write(dir, "latency_vs_depth.svg", &plots::latency(trees))?;
    csv::write(dir, "summary.txt", table)?;
    write_json(&dir.join("sweep.json"), record)
}
