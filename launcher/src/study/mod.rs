//! `formation study`: a Monte Carlo study of a scenario. Every combination of seeds,
//! varied keys and laws is simulated (in this one process, on every core), and the
//! results written as `study.csv` (one row per run per vehicle), a summary table and
//! `study.svg` (terminal error against the first varied key, one line per law).
//!
//! Every combination's scenario is built and validated before anything runs: a bad
//! key or value is a bad input naming the `--vary` or `--law` it came from.

mod figure;
pub mod laws;
mod results;
mod runner;
pub mod vary;

pub use laws::LawChoice;
pub use results::{RunResult, VehicleResult, summary_table, write_csv};
pub use runner::run_all;
pub use vary::Vary;

use crate::exit::BadInput;
use formation_runtime::scenario::{self, AnyScenario};
use std::path::Path;

/// The study's table of runs.
pub const STUDY_CSV: &str = "study.csv";
/// The study's figure.
pub const STUDY_SVG: &str = "study.svg";

/// One combination of varied values and law: its scenario, validated.
#[derive(Debug, Clone)]
pub struct Combination {
    /// Each varied key's value as written, in `--vary` order.
    pub values: Vec<String>,
    pub law: LawChoice,
    pub scenario: AnyScenario,
}

/// The study: its combinations and seeds.
#[derive(Debug, Clone)]
pub struct Study {
    pub varies: Vec<Vary>,
    pub laws: Vec<LawChoice>,
    pub seeds: std::ops::Range<u64>,
    pub combinations: Vec<Combination>,
}

impl Study {
    /// Every combination of `varies` and `laws` applied to the scenario `text` (read
    /// from `source`), each validated. The first invalid one is a bad input naming its
    /// keys and values and the scenario's own message.
    pub fn plan(
        text: &str,
        source: &Path,
        varies: Vec<Vary>,
        laws: Vec<LawChoice>,
        seeds: std::ops::Range<u64>,
    ) -> anyhow::Result<Study> {
        // The file as written must be valid before any key is changed.
        scenario::parse_any(text, source)?;
        let doc: toml::Table = text
            .parse()
            .map_err(|e| BadInput(format!("{}: {e}", source.display())))?;
        let laws = if laws.is_empty() {
            vec![LawChoice::AsWritten]
        } else {
            laws
        };
        let mut combinations = Vec::new();
        for values in product(&varies) {
            for &law in &laws {
                let mut doc = doc.clone();
                let mut what = Vec::new();
                for (vary, i) in varies.iter().zip(&values) {
                    let (written, value) = &vary.values[*i];
                    what.push(format!("{}={written}", vary.key));
                    vary::set(&mut doc, &vary.key, value.clone())
                        .map_err(|e| BadInput(format!("--vary {}={written}: {e}", vary.key)))?;
                }
                law.apply(&mut doc)
                    .map_err(|e| BadInput(format!("--law {}: {e}", law.label())))?;
                let changed = toml::to_string(&doc)
                    .map_err(|e| BadInput(format!("{}: {e}", source.display())))?;
                let scenario = scenario::parse_any(&changed, source).map_err(|e| {
                    let messages: Vec<String> =
                        e.diagnostics().iter().map(|d| d.message.clone()).collect();
                    BadInput(format!(
                        "{} with {} (law {}): {}",
                        source.display(),
                        if what.is_empty() {
                            "its own keys".to_string()
                        } else {
                            what.join(", ")
                        },
                        law.label(),
                        messages.join("; ")
                    ))
                })?;
                combinations.push(Combination {
                    values: varies
                        .iter()
                        .zip(&values)
                        .map(|(v, i)| v.values[*i].0.clone())
                        .collect(),
                    law,
                    scenario,
                });
            }
        }
        Ok(Study {
            varies,
            laws,
            seeds,
            combinations,
        })
    }

    /// How many simulations the study runs.
    pub fn runs(&self) -> usize {
        self.combinations.len() * (self.seeds.end - self.seeds.start) as usize
    }

    /// The study's figure, if its first varied key is a number (`None` otherwise).
    pub fn figure(&self, results: &[RunResult]) -> Option<String> {
        figure::svg(self, results)
    }
}

/// Every combination of one value index per key (one empty combination without keys).
fn product(varies: &[Vary]) -> Vec<Vec<usize>> {
    let mut all = vec![Vec::new()];
    for vary in varies {
        all = all
            .into_iter()
            .flat_map(|prefix| {
                (0..vary.values.len()).map(move |i| {
                    let mut next = prefix.clone();
                    next.push(i);
                    next
                })
            })
            .collect();
    }
    all
}

/// `A..B` (B excluded) or `A..=B`.
pub fn parse_seeds(text: &str) -> Result<std::ops::Range<u64>, String> {
    let bad = || {
        format!("{text:?} is not a range of seeds: write A..B (B excluded) or A..=B, e.g. 0..1000")
    };
    let (a, b, inclusive) = match text.split_once("..=") {
        Some((a, b)) => (a, b, true),
        None => {
            let (a, b) = text.split_once("..").ok_or_else(bad)?;
            (a, b, false)
        }
    };
    let a: u64 = a.trim().parse().map_err(|_| bad())?;
    let b: u64 = b.trim().parse().map_err(|_| bad())?;
    let end = if inclusive {
        b.checked_add(1).ok_or_else(bad)?
    } else {
        b
    };
    if end <= a {
        return Err(format!("{text:?} holds no seed"));
    }
    if end - a > MAX_SEEDS {
        return Err(format!("{text:?} holds more than {MAX_SEEDS} seeds"));
    }
    Ok(a..end)
}

/// The most seeds of one study.
pub const MAX_SEEDS: u64 = 10_000_000;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_are_a_half_open_or_closed_range() {
        assert_eq!(parse_seeds("0..1000"), Ok(0..1000));
        assert_eq!(parse_seeds("5..=7"), Ok(5..8));
        for bad in ["7..7", "9..2", "a..3", "3", "0..=18446744073709551615"] {
            assert!(parse_seeds(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn the_product_covers_every_combination_in_order() {
        let v = |k: &str, n: usize| Vary {
            key: k.into(),
            values: (0..n)
                .map(|i| (i.to_string(), toml::Value::Integer(i as i64)))
                .collect(),
        };
        assert_eq!(product(&[]), vec![Vec::<usize>::new()]);
        assert_eq!(
            product(&[v("a", 2), v("b", 3)]),
            vec![
                vec![0, 0],
                vec![0, 1],
                vec![0, 2],
                vec![1, 0],
                vec![1, 1],
                vec![1, 2]
            ]
        );
    }
}
