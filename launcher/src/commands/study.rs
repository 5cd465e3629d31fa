//! `formation study SCENARIO [--seeds A..B] [--vary KEY=V1,V2,...]... [--law L1,L2,...]
//! [--out DIR]`: a Monte Carlo study (see [`crate::study`]).

use crate::exit::{BadInput, Exit};
use crate::out_dir::{self, OutDir};
use crate::study::laws::Laws;
use crate::study::{
    LawChoice, STUDY_CSV, STUDY_SVG, Study, Vary, parse_seeds, run_all, summary_table, write_csv,
};
use clap::Args;
use formation_runtime::record::memory::{self, Holder};
use formation_runtime::record::write_atomic;
use formation_runtime::scenario;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Debug, Args)]
pub struct StudyArgs {
    /// The scenario file (TOML).
    pub scenario: PathBuf,
    /// The noise seeds: A..B (B excluded) or A..=B; every vehicle's plant.seed is set
    /// to each in turn.
    #[arg(long, default_value = "0..10", value_parser = parse_seeds)]
    pub seeds: std::ops::Range<u64>,
    /// A scenario key and its values, e.g. plant.pose_noise.x=0,0.01,0.02 or
    /// vehicles.v1.plant.delay_steps=0,2,4 (repeatable: every combination runs).
    #[arg(long = "vary", value_parser = Vary::parse)]
    pub varies: Vec<Vary>,
    /// The laws to compare: switching, open-loop, geodesic, smooth:TAU (default: the
    /// scenario's own).
    #[arg(long, value_parser = LawChoice::parse_list)]
    pub law: Option<Laws>,
    /// Output folder (default: a fresh folder under runs/).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Worker threads (default: every core).
    #[arg(long)]
    pub jobs: Option<usize>,
}

/// Exit 0 when every run passed, 1 when any missed its tolerance.
pub fn run(args: &StudyArgs) -> anyhow::Result<Exit> {
    let text = scenario::read_text(&args.scenario)?;
    let study = Study::plan(
        &text,
        &args.scenario,
        args.varies.clone(),
        args.law.clone().map(|l| l.0).unwrap_or_default(),
        args.seeds.clone(),
    )?;
    if args.jobs == Some(0) {
        return Err(BadInput("--jobs 0: a study needs at least one worker".into()).into());
    }
    let name = scenario::parse_any(&text, &args.scenario)?;
    let name = formation_runtime::on_group!(&name, s => format!("{}-study", s.name));
    let cores = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let workers = workers_that_fit(&study, cores)?;
    let out = OutDir::claim(&out_dir::resolve(args.out.as_deref(), &name))?;
    eprintln!(
        "study: {} runs ({} combinations x {} seeds) on {workers} threads",
        study.runs(),
        study.combinations.len(),
        study.seeds.end - study.seeds.start
    );
    let began = Instant::now();
    let results = run_all(&study, workers, true)?;
    let elapsed = began.elapsed().as_secs_f64();
    write_atomic(&out.path().join(STUDY_CSV), |w| {
        write_csv(&study, &results, w)
    })?;
    let figure = study.figure(&results);
    if let Some(svg) = &figure {
        write_atomic(&out.path().join(STUDY_SVG), |w| {
            std::io::Write::write_all(w, svg.as_bytes())
        })?;
    }
    println!("{}", summary_table(&study, &results));
    println!(
        "{} runs in {elapsed:.2} s ({:.0} runs/s); study.csv{} in {}",
        results.len(),
        results.len() as f64 / elapsed.max(1e-9),
        if figure.is_some() {
            ", study.svg"
        } else {
            " (no study.svg: it plots against a numeric --vary)"
        },
        out.path().display()
    );
    Ok(Exit::from_passed(results.iter().all(|r| r.passed)))
}

/// `cores` workers, or as many as the memory holds runs of the study's largest
/// combination at once (each worker holds one run); one run that does not fit is a
/// bad input (exit 2), as for `simulate`.
fn workers_that_fit(study: &Study, cores: usize) -> anyhow::Result<usize> {
    let mut largest = 0u64;
    for c in &study.combinations {
        let estimate = formation_runtime::on_group!(&c.scenario, s => memory::ensure_fits(s, Holder::Simulate)?);
        largest = largest.max(estimate.bytes);
    }
    let room = memory::limits()
        .iter()
        .map(|l| l.bytes)
        .min()
        .unwrap_or(u64::MAX);
    let fit = usize::try_from(room / largest.max(1)).unwrap_or(usize::MAX);
    Ok(cores.min(fit).max(1))
}
