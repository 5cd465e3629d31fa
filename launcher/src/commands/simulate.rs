//! `formation simulate SCENARIO [--out DIR] [--mcap]`: run every vehicle in this one
//! process, on the group the file names.

use crate::exit::Exit;
use crate::out_dir::{self, OutDir};
use crate::summary;
use clap::Args;
use formation_runtime::record::mcap;
use formation_runtime::record::memory::{self, Holder};
use formation_runtime::record::{
    Bodies, PlantRows, RecordGroup, Report, Rows, Trajectory, write_outputs,
};
use formation_runtime::scenario::Scenario;
use formation_runtime::{scenario, sim};
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// The scenario file (TOML).
    pub scenario: PathBuf,
    /// Output folder (default: a fresh folder under runs/).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also write run.mcap (poses, states, events for Foxglove, Lichtblick, Rerun),
    /// with the scenario file embedded.
    #[arg(long)]
    pub mcap: bool,
}

pub fn run(args: &SimulateArgs) -> anyhow::Result<Exit> {
    // The text is kept for the record's attachment.
    let text = scenario::read_text(&args.scenario)?;
    let any = scenario::parse_any(&text, &args.scenario)?;
    formation_runtime::on_group!(any, s => run_on(args, &s, &text))
}

/// Simulates `s` on its group and writes its outputs (and its record with `--mcap`).
fn run_on<G: RecordGroup>(
    args: &SimulateArgs,
    s: &Scenario<G>,
    text: &str,
) -> anyhow::Result<Exit> {
    if args.mcap {
        mcap::check_span(s.t0, s.time(s.steps_total))?;
    }
    let (out, trajectory, bodies, report) = simulate(args, s)?;
    if args.mcap {
        let plant = bodies.as_ref().map(|bodies| PlantRows {
            trajectory: &trajectory,
            bodies,
        });
        let measured = plant.as_ref().map(|p| p as &dyn Rows<G>);
        super::export::after_simulate(out.path(), s, text, &trajectory, measured, &report)?;
    }
    finish(&report, out.path())
}

/// The claimed folder (still locked), the trajectory, its bodies' record and its report.
type Run<G> = (OutDir, Trajectory<G>, Option<Bodies<G>>, Report);

/// Runs `s` and writes its outputs into the folder of `args` (claimed and held,
/// locked, until the outputs are written).
fn simulate<G: RecordGroup>(args: &SimulateArgs, s: &Scenario<G>) -> anyhow::Result<Run<G>> {
    memory::ensure_fits(s, Holder::Simulate)?;
    let out = OutDir::claim(&out_dir::resolve(args.out.as_deref(), &s.name))?;
    let (trajectory, bodies) = sim::try_simulate_bodies(s)?;
    let mut report = Report::evaluate(s, &trajectory, "simulate");
    if let Some(bodies) = &bodies {
        report.add_bodies(s, &trajectory, bodies);
    }
    write_outputs(out.path(), s, &trajectory, bodies.as_ref(), &report)?;
    Ok((out, trajectory, bodies, report))
}

fn finish(report: &Report, out: &Path) -> anyhow::Result<Exit> {
    println!("{}", summary::render(report, out));
    Ok(Exit::from_passed(report.passed))
}
