//! A generated scenario cut to a given number of steps: `t_end = t0 + steps * dt`,
//! and `tf` moved in when the run is shorter than the finite-time phase.

use formation_runtime::lie::Se2;
use std::path::Path;

use anyhow::{Context, bail};
use formation_runtime::scenario::{self, MAX_STEPS, Scenario, Shape};

use formation_launcher::exit::BadInput;

/// The text of the scenario and the scenario it validates to.
pub struct Sized {
    pub text: String,
    pub scenario: Scenario<Se2>,
}

/// `generate(shape, vehicles, seed)` with `steps` steps from t0 to t_end.
///
/// If `steps * dt` is shorter than `tf - t0`, tf becomes `t0 + k dt` with k the
/// generated scenario's share of steps before tf (500 of 600), at least one step.
pub fn sized(shape: Shape, vehicles: usize, seed: u64, steps: u64) -> anyhow::Result<Sized> {
    sized_on_hosts(shape, vehicles, seed, steps, 1)
}

/// [`sized`], the tree split over `hosts` hosts (`generate --hosts`): the same
/// vehicles and steps, with `host` keys when `hosts > 1`.
pub fn sized_on_hosts(
    shape: Shape,
    vehicles: usize,
    seed: u64,
    steps: u64,
    hosts: usize,
) -> anyhow::Result<Sized> {
    if vehicles == 0 {
        return Err(BadInput("--agents must be at least 1".into()).into());
    }
    if hosts == 0 || hosts > vehicles {
        return Err(BadInput(format!(
            "--hosts must be in 1..={vehicles} (at most one host per vehicle), got {hosts}"
        ))
        .into());
    }
    if steps == 0 || steps > MAX_STEPS {
        return Err(BadInput(format!(
            "the number of steps must be in 1..={MAX_STEPS}, got {steps}"
        ))
        .into());
    }
    let source = Path::new("generated.toml");
    let text = scenario::generate::generate_on_hosts(shape, vehicles, seed, hosts);
    let base =
        scenario::parse(&text, source).context("the generated scenario does not validate")?;
    let mut text = set_top_level(&text, "t_end", base.t0 + steps as f64 * base.dt)?;
    if steps < base.steps_to_tf {
        let k = (steps * base.steps_to_tf / base.steps_total).max(1);
        text = set_top_level(&text, "tf", base.t0 + k as f64 * base.dt)?;
    }
    let scenario =
        scenario::parse(&text, source).context("the resized scenario does not validate")?;
    if scenario.steps_total != steps {
        bail!(
            "the resized scenario has {} steps instead of {steps}",
            scenario.steps_total
        );
    }
    Ok(Sized { text, scenario })
}

/// The number of steps of `seconds` of scenario time at the generated scenarios' dt.
pub fn steps_for_seconds(seconds: f64) -> anyhow::Result<u64> {
    let base = scenario::parse(
        &scenario::generate(Shape::Chain, 1, 0),
        Path::new("generated.toml"),
    )
    .context("the generated scenario does not validate")?;
    let steps = seconds / base.dt;
    let whole = steps.round();
    if !(seconds.is_finite() && whole >= 1.0 && (steps - whole).abs() <= 1e-6 * whole) {
        return Err(BadInput(format!(
            "--seconds must be a positive whole number of steps of dt = {} s, got {seconds}",
            base.dt
        ))
        .into());
    }
    Ok(whole as u64)
}

/// Replaces the value of top-level key `key` (a line `key = ...` before the first
/// table header); exactly one such line must exist.
fn set_top_level(text: &str, key: &str, value: f64) -> anyhow::Result<String> {
    let mut out = String::with_capacity(text.len() + 16);
    let mut found = 0;
    let mut in_tables = false;
    for line in text.split_inclusive('\n') {
        let trimmed = line.trim_start();
        in_tables |= trimmed.starts_with('[');
        let is_key = !in_tables
            && trimmed
                .strip_prefix(key)
                .is_some_and(|rest| rest.trim_start().starts_with('='));
        if is_key {
            found += 1;
            out.push_str(&format!("{key} = {value:?}\n"));
        } else {
            out.push_str(line);
        }
    }
    if found != 1 {
        bail!("expected one top-level `{key} = ...` line in the generated scenario, found {found}");
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_and_tf_follow_the_request() {
        let long = sized(Shape::Binary, 3, 1, 1000).unwrap().scenario;
        assert_eq!((long.steps_total, long.steps_to_tf), (1000, 500));
        let short = sized(Shape::Chain, 2, 1, 200).unwrap().scenario;
        assert_eq!((short.steps_total, short.steps_to_tf), (200, 166));
        let one = sized(Shape::Star, 1, 1, 1).unwrap().scenario;
        assert_eq!((one.steps_total, one.steps_to_tf), (1, 1));
    }

    #[test]
    fn seconds_become_steps() {
        assert_eq!(steps_for_seconds(3.0).unwrap(), 300);
        assert_eq!(steps_for_seconds(0.01).unwrap(), 1);
        for bad in [0.0, -1.0, 0.015, f64::NAN, f64::INFINITY] {
            assert!(
                steps_for_seconds(bad).unwrap_err().is::<BadInput>(),
                "{bad}"
            );
        }
    }

    #[test]
    fn a_split_tree_keeps_its_steps_and_names_its_hosts() {
        let one = sized(Shape::Binary, 64, 1, 600).unwrap().scenario;
        let two = sized_on_hosts(Shape::Binary, 64, 1, 600, 2)
            .unwrap()
            .scenario;
        assert_eq!(two.steps_total, one.steps_total);
        assert_eq!(two.steps_to_tf, one.steps_to_tf);
        assert_eq!(two.placement.hosts(), ["h0", "h1"]);
        assert!(!one.is_multi_host());
        for bad in [0, 65] {
            let e = sized_on_hosts(Shape::Binary, 64, 1, 600, bad)
                .err()
                .unwrap();
            assert!(e.is::<BadInput>(), "{e:#}");
        }
    }

    #[test]
    fn zero_is_bad_input() {
        for (n, m) in [(0, 10), (3, 0)] {
            let e = sized(Shape::Chain, n, 1, m).err().unwrap();
            assert!(e.is::<BadInput>(), "{e:#}");
        }
    }

    #[test]
    fn only_top_level_keys_are_replaced() {
        let text = "tf = 5.0\n[law]\ntf = 1\n";
        assert_eq!(
            set_top_level(text, "tf", 2.0).unwrap(),
            "tf = 2.0\n[law]\ntf = 1\n"
        );
        assert!(set_top_level(text, "t_end", 2.0).is_err());
        assert!(set_top_level("tfx = 1\n", "tf", 2.0).is_err());
    }
}
