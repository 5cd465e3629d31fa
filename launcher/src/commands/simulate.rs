//! `formation simulate SCENARIO [--out DIR] [--mcap]`: run every vehicle in this one
//! process.

use crate::exit::Exit;
use crate::out_dir::{self, OutDir};
use crate::summary;
use clap::Args;
use formation_runtime::record::mcap;
use formation_runtime::record::memory::{self, Holder};
use formation_runtime::record::{Report, write_outputs};
use formation_runtime::{scenario, sim};
use std::path::PathBuf;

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
    let s = scenario::parse(&text, &args.scenario)?;
    if args.mcap {
        mcap::check_span(s.t0, s.time(s.steps_total))?;
    }
    memory::ensure_fits(&s, Holder::Simulate)?;
    // Held (locked) until the outputs are written.
    let out = OutDir::claim(&out_dir::resolve(args.out.as_deref(), &s.name))?;
    let trajectory = sim::try_simulate(&s)?;
    let report = Report::evaluate(&s, &trajectory, "simulate");
    write_outputs(out.path(), &s, &trajectory, &report)?;
    if args.mcap {
        super::export::after_simulate(out.path(), &s, &text, &trajectory, &report)?;
    }
    println!("{}", summary::render(&report, out.path()));
    Ok(Exit::from_passed(report.passed))
}
