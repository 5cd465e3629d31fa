//! `formation launch SCENARIO`: one process per vehicle, plus the reference and the
//! monitor, over iceoryx2 shared memory.

use super::agent::ModeArg;
use crate::exit::{BadInput, Exit};
use crate::launch::progress::Progress;
use crate::launch::spawn::{AgentSpec, RunSpec};
use crate::launch::{interrupt, supervise};
use crate::{out_dir, summary};
use anyhow::Context;
use clap::Args;
use formation_runtime::record::Report;
use formation_runtime::scenario::{self, Scenario};
use formation_runtime::transport::RunNamespace;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct LaunchArgs {
    /// The scenario file (TOML).
    pub scenario: PathBuf,
    /// Output folder (default: a fresh folder under runs/).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// deterministic: a dataflow pipeline, bit-identical to `simulate`;
    /// realtime: every process paced by CLOCK_MONOTONIC.
    #[arg(long, value_enum, default_value = "deterministic")]
    pub mode: ModeArg,
    /// Realtime: scenario seconds per wall-clock second.
    #[arg(long, default_value_t = 1.0)]
    pub speed: f64,
}

pub fn run(args: &LaunchArgs) -> anyhow::Result<Exit> {
    if !(args.speed.is_finite() && args.speed > 0.0) {
        return Err(BadInput(format!("--speed must be a positive number, got {}", args.speed)).into());
    }
    let s = scenario::load(&args.scenario)?;
    let dir = out_dir::resolve(args.out.as_deref(), &s.name);
    let logs = dir.join("logs");
    std::fs::create_dir_all(&logs).with_context(|| format!("cannot create {}", logs.display()))?;
    let copy = dir.join("scenario.toml");
    std::fs::copy(&args.scenario, &copy).with_context(|| format!("cannot write {}", copy.display()))?;
    let ns = RunNamespace::fresh();
    write_run_file(&dir, &ns)?;
    let run = RunSpec {
        run_id: ns.id().to_string(),
        scenario: copy,
        mode: args.mode,
        speed: args.speed,
        out: dir.clone(),
        logs,
    };
    interrupt::install();
    let mut progress = Progress::new();
    let agents = agent_specs(&s);
    let outcome = supervise(&run, &agents, &mut progress);
    let cleaned = cleanup(&ns);
    let outcome = outcome?;
    cleaned?;
    let report_path = dir.join("report.json");
    let text = std::fs::read_to_string(&report_path)
        .with_context(|| format!("the monitor left no {}", report_path.display()))?;
    let report: Report = serde_json::from_str(&text).with_context(|| format!("{} is not a report", report_path.display()))?;
    write_timing_file(&dir, &outcome, agents.len())?;
    println!(
        "{} processes ({} vehicles, reference, monitor) ready in {:.2} s, ran in {:.2} s ({})",
        agents.len(),
        s.vehicles.len(),
        outcome.startup.as_secs_f64(),
        outcome.run.as_secs_f64(),
        report.mode
    );
    println!("{}", summary::render(&report, &dir));
    Ok(Exit::from_passed(report.passed))
}

/// The reference, every vehicle in file order, and the monitor.
fn agent_specs(s: &Scenario) -> Vec<AgentSpec> {
    let mut agents = vec![AgentSpec { id: "reference".into(), role: "reference", parent: None }];
    agents.extend(s.vehicles.iter().map(|v| AgentSpec {
        id: v.id.clone(),
        role: "vehicle",
        parent: Some(s.parent_id(v.parent).to_string()),
    }));
    agents.push(AgentSpec { id: "monitor".into(), role: "monitor", parent: None });
    agents
}

/// `run.json`: the run's iceoryx2 namespace, so that tools and tests can check that
/// nothing of it remains.
fn write_run_file(dir: &std::path::Path, ns: &RunNamespace) -> anyhow::Result<()> {
    let info = serde_json::json!({
        "run_id": ns.id(),
        "shm_prefix": std::path::Path::new(formation_runtime::transport::SHM_DIR).join(ns.prefix()),
        "iceoryx2_root": ns.root(),
        "launcher_pid": std::process::id(),
    });
    let path = dir.join("run.json");
    std::fs::write(&path, serde_json::to_string_pretty(&info)?).with_context(|| format!("cannot write {}", path.display()))
}

/// `launch.json`: the launcher's own timings (start-up: first spawn to every agent
/// connected; run: start broadcast to the last exit).
fn write_timing_file(dir: &std::path::Path, outcome: &crate::launch::Outcome, processes: usize) -> anyhow::Result<()> {
    let info = serde_json::json!({
        "processes": processes,
        "startup_s": outcome.startup.as_secs_f64(),
        "run_s": outcome.run.as_secs_f64(),
    });
    let path = dir.join("launch.json");
    std::fs::write(&path, serde_json::to_string_pretty(&info)?).with_context(|| format!("cannot write {}", path.display()))
}

/// Removes what dead agents left in the run's namespace, then every file of the run.
fn cleanup(ns: &RunNamespace) -> anyhow::Result<()> {
    ns.remove_dead_nodes().context("cleaning dead agents' resources")?;
    ns.wipe().context("removing the run's shared memory")?;
    let left = ns.leftovers();
    anyhow::ensure!(left.is_empty(), "files of run {} remain: {left:?}", ns.id());
    Ok(())
}
