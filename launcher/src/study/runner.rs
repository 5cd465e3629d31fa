//! Runs a study's simulations on every core: workers take the next run by number, and
//! the results come back in run order (combination, then seed), whatever finished first.

use super::results::{RunResult, VehicleResult};
use super::{Combination, Study};
use formation_runtime::record::{RecordGroup, Report};
use formation_runtime::scenario::Scenario;
use formation_runtime::sim;
use formation_runtime::trajectory::memory::MemoryError;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;

/// Every run of `study`, in order, on `workers` threads (at least 1); a bar (or, off a
/// terminal, a line every 10 %) shows progress on stderr when `progress`.
pub fn run_all(study: &Study, workers: usize, progress: bool) -> anyhow::Result<Vec<RunResult>> {
    let seeds = study.seeds.end - study.seeds.start;
    let total = study.runs();
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let failed = AtomicBool::new(false);
    let results: Mutex<Vec<Option<RunResult>>> = Mutex::new(vec![None; total]);
    let error: Mutex<Option<MemoryError>> = Mutex::new(None);
    let bar = Bar::new(progress, total);
    std::thread::scope(|scope| {
        for _ in 0..workers.clamp(1, total.max(1)) {
            scope.spawn(|| {
                loop {
                    let n = next.fetch_add(1, Ordering::Relaxed);
                    if n >= total || failed.load(Ordering::Relaxed) {
                        break;
                    }
                    let combination = &study.combinations[n / seeds as usize];
                    let seed = study.seeds.start + (n as u64 % seeds);
                    match run_one(combination, n / seeds as usize, seed) {
                        Ok(r) => {
                            if let Ok(mut all) = results.lock() {
                                all[n] = Some(r);
                            }
                        }
                        Err(e) => {
                            failed.store(true, Ordering::Relaxed);
                            if let Ok(mut first) = error.lock() {
                                first.get_or_insert(e);
                            }
                        }
                    }
                    done.fetch_add(1, Ordering::Relaxed);
                }
            });
        }
        while done.load(Ordering::Relaxed) < total && !failed.load(Ordering::Relaxed) {
            bar.show(done.load(Ordering::Relaxed));
            std::thread::sleep(Duration::from_millis(50));
        }
    });
    bar.finish(done.load(Ordering::Relaxed));
    if let Some(e) = error.into_inner().ok().flatten() {
        return Err(e.into());
    }
    let all = results.into_inner().unwrap_or_default();
    Ok(all.into_iter().flatten().collect())
}

fn run_one(c: &Combination, combination: usize, seed: u64) -> Result<RunResult, MemoryError> {
    formation_runtime::on_group!(&c.scenario, s => run_seeded(s, combination, seed))
}

/// `s` with every vehicle's noise seed `seed`, simulated.
fn run_seeded<G: RecordGroup>(
    s: &Scenario<G>,
    combination: usize,
    seed: u64,
) -> Result<RunResult, MemoryError> {
    let mut s = s.clone();
    for v in &mut s.vehicles {
        v.plant.seed = seed;
    }
    let (trajectory, bodies) = sim::try_simulate_bodies(&s)?;
    let mut report = Report::evaluate(&s, &trajectory, "simulate");
    if let Some(bodies) = &bodies {
        report.add_bodies(&s, &trajectory, bodies);
    }
    let vehicles = report
        .vehicles
        .iter()
        .enumerate()
        .map(|(k, v)| VehicleResult {
            id: v.id.clone(),
            terminal_error: v.terminal_error,
            measured_terminal_error: v.measured_terminal_error.unwrap_or(v.terminal_error),
            peak_twist: v.peak_twist.unwrap_or_else(|| {
                trajectory[k + 1]
                    .iter()
                    .flat_map(|st| (0..G::DIM).map(move |c| G::tangent_coord(st.twist, c).abs()))
                    .fold(0.0, f64::max)
            }),
            saturated_s: v.saturated_s.unwrap_or(0.0),
            passed: v.terminal_error <= s.tolerance,
        })
        .collect();
    Ok(RunResult {
        combination,
        seed,
        passed: report.passed,
        vehicles,
    })
}

/// A progress bar on a terminal, a line every 10 % otherwise, nothing when off.
struct Bar {
    bar: Option<ProgressBar>,
    on: bool,
    total: usize,
    last_tenth: Mutex<usize>,
}

impl Bar {
    fn new(on: bool, total: usize) -> Bar {
        let bar = (on && std::io::stderr().is_terminal()).then(|| {
            let bar = ProgressBar::new(total as u64);
            if let Ok(style) = ProgressStyle::with_template("{bar:40} {pos}/{len} runs [{elapsed}]")
            {
                bar.set_style(style);
            }
            bar
        });
        Bar {
            bar,
            on,
            total,
            last_tenth: Mutex::new(0),
        }
    }

    fn show(&self, done: usize) {
        if let Some(bar) = &self.bar {
            bar.set_position(done as u64);
        } else if self.on {
            let tenth = done * 10 / self.total.max(1);
            if let Ok(mut last) = self.last_tenth.lock() {
                if tenth > *last {
                    *last = tenth;
                    eprintln!("  {done}/{} runs", self.total);
                }
            }
        }
    }

    fn finish(&self, done: usize) {
        match &self.bar {
            Some(bar) => bar.finish_and_clear(),
            None if self.on => eprintln!("  {done}/{} runs", self.total),
            None => {}
        }
    }
}
