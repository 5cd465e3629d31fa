//! `formation replay RUN_DIR [--out DIR] [--law LAW]`: a realtime run computed again in
//! this one process from its record (`inputs.csv`), compared with the run's
//! `trajectory.csv` byte for byte; or, with another law, what that law would have done
//! with the same delays.

use crate::exit::{BadInput, Exit};
use crate::out_dir::{OutDir, ReadLock};
use crate::summary;
use anyhow::Context;
use clap::Args;
use formation_runtime::lie::LieGroup;
use formation_runtime::record::bounded_read::BoundedLines;
use formation_runtime::record::memory::{self, Holder};
use formation_runtime::record::{
    INPUTS_FILE, RecordGroup, Report, first_difference, read_inputs, trajectory_bound,
    write_outputs,
};
use formation_runtime::scenario::{self, AnyScenario, LawKind, Scenario};
use formation_runtime::sim;
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct ReplayArgs {
    /// The output folder of a realtime `launch` (scenario.toml, inputs.csv,
    /// trajectory.csv, report.json).
    pub run_dir: PathBuf,
    /// Where the replay's outputs go (default: RUN_DIR/replay).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Another law (switching, open-loop, smooth, geodesic) on the same delays: the
    /// outputs are written, not compared.
    #[arg(long, value_name = "LAW")]
    pub law: Option<String>,
}

pub fn run(args: &ReplayArgs) -> anyhow::Result<Exit> {
    let dir = &args.run_dir;
    // No run may start in the folder (and clear it) while its record is read.
    let _reading = ReadLock::hold(dir)?;
    let any = load_run(dir)?;
    formation_runtime::on_group!(any, s => replay_on(args, s))
}

/// The replay of the run in `args.run_dir`, whose scenario is `s`, on its group.
fn replay_on<G: RecordGroup>(args: &ReplayArgs, mut s: Scenario<G>) -> anyhow::Result<Exit> {
    let dir = &args.run_dir;
    if let Some(name) = &args.law {
        s.law.kind = other_law(name, &s, &dir.join("scenario.toml"))?;
    }
    memory::ensure_fits(&s, Holder::Replay)?;
    let inputs = read_inputs(&dir.join(INPUTS_FILE), &s)?;
    let recorded = dir.join("trajectory.csv");
    if args.law.is_none() {
        // The run's trajectory is compared at the end: a file that cannot be read
        // (not a regular file, over its bounds) is refused before anything is written.
        BoundedLines::open(&recorded, trajectory_bound(&s)).and_then(BoundedLines::scan)?;
    }
    let out = OutDir::claim(&args.out.clone().unwrap_or_else(|| dir.join("replay")))?;
    let trajectory = sim::replay(&s, &inputs)?;
    let report = Report::evaluate(&s, &trajectory, "replay");
    write_outputs(out.path(), &s, &trajectory, None, &report)?;
    if args.law.is_some() {
        println!("{}", summary::render(&report, out.path()));
        return Ok(Exit::from_passed(report.passed));
    }
    let replayed = out.path().join("trajectory.csv");
    let difference = first_difference(&recorded, &replayed, trajectory_bound(&s))
        .with_context(|| format!("comparing {} with the replay", recorded.display()))?;
    match difference {
        None => {
            println!(
                "{}: replayed from {}: identical to the run's trajectory.csv ({} steps of {} agents); outputs in {}",
                dir.display(),
                INPUTS_FILE,
                trajectory.len(),
                trajectory.ids.len(),
                out.path().display()
            );
            Ok(Exit::Passed)
        }
        Some(d) => {
            eprintln!(
                "formation: {}: the replay differs from the run's trajectory.csv at {} \
                 (the run's vs the replay's; {}): the record is incomplete",
                dir.display(),
                d,
                replayed.display()
            );
            Ok(Exit::ToleranceNotMet)
        }
    }
}

/// The run's scenario (its `scenario.toml`), checked against its report: a realtime
/// run, none of whose vehicles was reparented (the record does not say at which step
/// a child took its new parent).
fn load_run(dir: &Path) -> anyhow::Result<AnyScenario> {
    let super::run_report::RunReport {
        path: report_path,
        report,
        ..
    } = super::run_report::read(dir)?;
    if report.mode != "realtime" {
        return Err(BadInput(format!(
            "{}: a {} run, not a realtime one: only a realtime run has a record to replay \
             (a deterministic launch is bit-identical to `formation simulate`)",
            report_path.display(),
            report.mode
        ))
        .into());
    }
    let scenario_path = dir.join("scenario.toml");
    if !super::run_report::is_there(&scenario_path) {
        return Err(BadInput(format!(
            "{}: no scenario.toml: not the folder of a launch",
            dir.display()
        ))
        .into());
    }
    let any = scenario::load_any(&scenario_path)?;
    formation_runtime::on_group!(&any, s => {
        if s.has_plants() {
            return Err(BadInput(format!(
                "{}: its vehicles have bodies ([plant]): replay does not compute bodies again \
                 (it recomputes the laws from inputs.csv, not the bodies' noise, delays and \
                 actuators); the run's trajectory.csv and plant.csv are its record",
                scenario_path.display()
            ))
            .into());
        }
        check_run(s, &report, &report_path, &scenario_path)?
    });
    Ok(any)
}

/// The report is of this scenario, on its group, and no vehicle was reparented.
fn check_run<G: RecordGroup>(
    s: &Scenario<G>,
    report: &Report,
    report_path: &Path,
    scenario_path: &Path,
) -> anyhow::Result<()> {
    if report.group != G::KIND {
        return Err(BadInput(format!(
            "{}: a report of an {} run; the scenario ({}) is on {}",
            report_path.display(),
            report.group.label(),
            scenario_path.display(),
            G::KIND.label()
        ))
        .into());
    }
    if report.scenario != s.name {
        return Err(BadInput(format!(
            "{}: a report of scenario {:?}, not of {:?} ({})",
            report_path.display(),
            report.scenario,
            s.name,
            scenario_path.display()
        ))
        .into());
    }
    for (v, judged) in s.vehicles.iter().zip(&report.vehicles) {
        let parent = s.parent_id(v.parent);
        if judged.id == v.id && judged.parent != parent {
            return Err(BadInput(format!(
                "{}: {} was reparented (to {}, from {parent}): a reparented run cannot be \
                 replayed, its record does not say at which step the new parent was taken",
                report_path.display(),
                v.id,
                judged.parent
            ))
            .into());
        }
    }
    Ok(())
}

/// The law `--law` names, usable with the scenario's parameters.
fn other_law<G: LieGroup>(
    name: &str,
    s: &Scenario<G>,
    scenario_path: &Path,
) -> anyhow::Result<LawKind> {
    let Some(kind) = LawKind::from_name(name) else {
        let names: Vec<&str> = LawKind::ALL.iter().map(|k| k.name()).collect();
        return Err(BadInput(format!(
            "--law {name:?}: not a law; the laws are {}",
            names.join(", ")
        ))
        .into());
    };
    let horizon = s.tf - s.t0;
    let tau = s.law.tau;
    if kind == LawKind::Smooth && !(tau > 0.0 && tau < horizon) {
        return Err(BadInput(format!(
            "--law smooth needs law.tau in (0, tf - t0 = {horizon}), which {} does not set",
            scenario_path.display()
        ))
        .into());
    }
    Ok(kind)
}
