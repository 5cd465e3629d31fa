//! `formation export RUN_DIR --mcap [--scenario FILE]`: writes `RUN_DIR/run.mcap` from
//! a run folder's outputs, on the group the scenario file names (which must be the
//! report's); and the `--mcap` of `simulate` and `launch`, which write the same
//! record at the end of their run.

use super::run_report::is_there;
use crate::exit::{BadInput, Exit};
use crate::launch::plan::LaunchPlan;
use crate::out_dir::ReadLock;
use clap::Args;
use formation_runtime::lie::LieGroup;
use formation_runtime::record::mcap::{self, RunRecord};
use formation_runtime::record::memory::{self, Holder};
use formation_runtime::record::{
    INPUTS_FILE, InputSource, PLANT_FILE, RecordGroup, Report, Rows, read_csv, read_inputs,
    read_plant_csv,
};
use formation_runtime::scenario::{self, Scenario};
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct ExportArgs {
    /// The output folder of a `simulate` or `launch` run (trajectory.csv, report.json).
    pub run_dir: PathBuf,
    /// Write RUN_DIR/run.mcap: poses, states and events for Foxglove, Lichtblick, Rerun.
    #[arg(long)]
    pub mcap: bool,
    /// The run's scenario file (default: RUN_DIR/scenario.toml, which `launch` writes;
    /// a `simulate` run's folder has none).
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
}

pub fn run(args: &ExportArgs) -> anyhow::Result<Exit> {
    if !args.mcap {
        return Err(
            BadInput("nothing to export: give --mcap (the one format so far)".into()).into(),
        );
    }
    let dir = &args.run_dir;
    // Only a run's folder (its marker) is written into; no run may start in it (and
    // clear it) while its outputs are read.
    let _reading = ReadLock::hold_run(dir)?;
    let scenario_path = match &args.scenario {
        Some(path) => path.clone(),
        None => {
            let path = dir.join("scenario.toml");
            if !is_there(&path) {
                return Err(BadInput(format!(
                    "{}: no scenario.toml (a `simulate` run's folder has none): give the run's \
                     scenario with --scenario FILE",
                    dir.display()
                ))
                .into());
            }
            path
        }
    };
    let text = scenario::read_text(&scenario_path)?;
    let any = scenario::parse_any(&text, &scenario_path)?;
    formation_runtime::on_group!(any, s => export(dir, &s, &text, &scenario_path))
}

/// `export` of a run of `s`, whose file `scenario_path` holds `text`.
fn export<G: RecordGroup>(
    dir: &Path,
    s: &Scenario<G>,
    text: &str,
    scenario_path: &Path,
) -> anyhow::Result<Exit> {
    mcap::check_span(s.t0, s.time(s.steps_total))?;
    // The trajectory read back takes no more than simulate's record of it.
    memory::ensure_fits(s, Holder::Simulate)?;
    let path = from_folder(dir, s, text, Some(scenario_path))?;
    println!("{}: written", path.display());
    Ok(Exit::Passed)
}

/// `launch --mcap`: refuses up front what the record could not hold, and the run of
/// every host on this machine (whose folders the host launchers write: export its
/// folder afterwards).
pub fn check_launch<G: LieGroup>(plan: &LaunchPlan, s: &Scenario<G>) -> anyhow::Result<()> {
    if !plan.mcap {
        return Ok(());
    }
    if s.is_multi_host() && plan.net.host.is_none() {
        return Err(BadInput(format!(
            "{}: --mcap is not available when every host runs on this machine: run \
             `formation export DIR --mcap` on the run's folder afterwards",
            plan.scenario.display()
        ))
        .into());
    }
    Ok(mcap::check_span(s.t0, s.time(s.steps_total))?)
}

/// `launch --mcap`: the record of the run whose outputs the monitor wrote into `dir`.
pub fn after_launch<G: RecordGroup>(
    mcap: bool,
    dir: &Path,
    s: &Scenario<G>,
    text: &str,
) -> anyhow::Result<()> {
    if mcap {
        from_folder(dir, s, text, None)?;
    }
    Ok(())
}

/// `simulate --mcap`: the record of the run in memory (the same bytes as its export).
pub fn after_simulate<G: RecordGroup>(
    dir: &Path,
    s: &Scenario<G>,
    text: &str,
    rows: &dyn Rows<G>,
    measured: Option<&dyn Rows<G>>,
    report: &Report,
) -> anyhow::Result<()> {
    let json = report.to_json()?;
    let tables = Tables {
        rows,
        inputs: None,
        measured,
    };
    write(dir, s, text, report, &json, tables)
}

/// Writes `dir/run.mcap` from `dir`'s trajectory.csv and report.json; returns its path.
fn from_folder<G: RecordGroup>(
    dir: &Path,
    s: &Scenario<G>,
    text: &str,
    scenario_path: Option<&Path>,
) -> anyhow::Result<PathBuf> {
    let super::run_report::RunReport {
        path: report_path,
        json,
        report,
    } = super::run_report::read(dir)?;
    if report.scenario != s.name {
        let named = scenario_path.map_or(String::new(), |p| format!(" ({})", p.display()));
        return Err(BadInput(format!(
            "{}: a report of scenario {:?}, not of {:?}{named}",
            report_path.display(),
            report.scenario,
            s.name
        ))
        .into());
    }
    if report.group != G::KIND {
        let named = scenario_path.map_or(String::new(), |p| format!(" ({})", p.display()));
        return Err(BadInput(format!(
            "{}: a report of an {} run; the scenario{named} is on {}",
            report_path.display(),
            report.group.label(),
            G::KIND.label()
        ))
        .into());
    }
    let rows = read_csv(&dir.join("trajectory.csv"), s)?;
    // A realtime run's record of what each state was computed from.
    let inputs_path = dir.join(INPUTS_FILE);
    let inputs = if is_there(&inputs_path) {
        Some(read_inputs(&inputs_path, s).map_err(|e| {
            if e.is_bad_input() {
                anyhow::Error::from(BadInput(e.to_string()))
            } else {
                e.into()
            }
        })?)
    } else {
        None
    };
    let inputs = inputs.as_ref().map(|i| i as &dyn InputSource);
    // A run with bodies: what each vehicle measured.
    let plant_path = dir.join(PLANT_FILE);
    let measured = if is_there(&plant_path) {
        Some(read_plant_csv(&plant_path, s)?)
    } else {
        None
    };
    let measured = measured.as_ref().map(|m| m as &dyn Rows<G>);
    let tables = Tables {
        rows: &rows,
        inputs,
        measured,
    };
    write(dir, s, text, &report, &json, tables)?;
    Ok(dir.join(mcap::FILE_NAME))
}

/// What a record is written from besides the scenario and the report: the
/// trajectory's rows, a realtime run's inputs, a run with bodies' measured poses.
struct Tables<'a, G: RecordGroup> {
    rows: &'a dyn Rows<G>,
    inputs: Option<&'a dyn InputSource>,
    measured: Option<&'a dyn Rows<G>>,
}

fn write<G: RecordGroup>(
    dir: &Path,
    s: &Scenario<G>,
    text: &str,
    report: &Report,
    report_json: &str,
    tables: Tables<'_, G>,
) -> anyhow::Result<()> {
    let events = mcap::events(s, report)?;
    let record = RunRecord {
        scenario: s,
        rows: tables.rows,
        report,
        report_json,
        scenario_text: text,
        events: &events,
        inputs: tables.inputs,
        measured: tables.measured,
    };
    Ok(mcap::write_mcap(&dir.join(mcap::FILE_NAME), &record)?)
}
