//! The faults of a launch: from the scenario's `[[faults]]`, from `--kill` and
//! `--stop`, and from `--chaos N --seed S` (reproducible random kills).

use crate::exit::BadInput;
use formation_runtime::RunGroup;
use formation_runtime::rng::SplitMix64;
use formation_runtime::scenario::{Fault, FaultAction, GATEWAY_PREFIX, MONITOR, Scenario};

/// `v3@2.0` (kill at t = 2.0).
pub fn parse_kill<G: RunGroup>(spec: &str, s: &Scenario<G>) -> Result<Fault, BadInput> {
    let (target, at) = split_at_sign(spec, "--kill", "AGENT@TIME")?;
    let at = number(at, spec, "--kill")?;
    checked(
        Fault {
            at,
            target: target.to_string(),
            action: FaultAction::Kill,
        },
        s,
        spec,
    )
}

/// `v2@1.0+0.5` (stop at t = 1.0 for 0.5 s).
pub fn parse_stop<G: RunGroup>(spec: &str, s: &Scenario<G>) -> Result<Fault, BadInput> {
    let (target, rest) = split_at_sign(spec, "--stop", "AGENT@TIME+DURATION")?;
    let (at, duration) = rest
        .split_once('+')
        .ok_or_else(|| BadInput(format!("--stop {spec}: expected AGENT@TIME+DURATION")))?;
    let (at, duration) = (
        number(at, spec, "--stop")?,
        number(duration, spec, "--stop")?,
    );
    if duration <= 0.0 {
        return Err(BadInput(format!(
            "--stop {spec}: the duration must be positive"
        )));
    }
    checked(
        Fault {
            at,
            target: target.to_string(),
            action: FaultAction::Stop { duration },
        },
        s,
        spec,
    )
}

fn split_at_sign<'a>(
    spec: &'a str,
    flag: &str,
    form: &str,
) -> Result<(&'a str, &'a str), BadInput> {
    spec.split_once('@')
        .ok_or_else(|| BadInput(format!("{flag} {spec}: expected {form}")))
}

fn number(text: &str, spec: &str, flag: &str) -> Result<f64, BadInput> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(BadInput(format!("{flag} {spec}: {text:?} is not a number"))),
    }
}

fn checked<G: RunGroup>(f: Fault, s: &Scenario<G>, spec: &str) -> Result<Fault, BadInput> {
    let gateway = f
        .target
        .strip_prefix(GATEWAY_PREFIX)
        .is_some_and(|h| s.is_multi_host() && s.placement.hosts().iter().any(|x| x == h));
    let known = f.target == "reference"
        || f.target == MONITOR
        || gateway
        || s.vehicles.iter().any(|v| v.id == f.target);
    if !known {
        let gateways = if s.is_multi_host() {
            ", a gateway (gateway-<host>)"
        } else {
            ""
        };
        return Err(BadInput(format!(
            "{spec}: {:?} is not \"reference\", \"monitor\"{gateways} or a vehicle of {}",
            f.target, s.name
        )));
    }
    if f.at < s.t0 || f.at > s.t_end {
        return Err(BadInput(format!(
            "{spec}: time {} is outside [t0, t_end] = [{}, {}]",
            f.at, s.t0, s.t_end
        )));
    }
    Ok(f)
}

/// `n` kills of agents drawn at random (reference, vehicles and monitor alike) at
/// random steps strictly inside the run, reproducible from `seed`.
pub fn chaos<G: RunGroup>(n: usize, seed: u64, s: &Scenario<G>) -> Vec<Fault> {
    let mut rng = SplitMix64::new(seed);
    let mut agents = vec!["reference".to_string()];
    agents.extend(s.vehicles.iter().map(|v| v.id.clone()));
    agents.push(MONITOR.to_string());
    let steps = s.steps_total.max(2);
    (0..n)
        .map(|_| {
            let target = agents[(rng.next_u64() % agents.len() as u64) as usize].clone();
            let step = 1 + rng.next_u64() % (steps - 1);
            let at = (s.time(step) * 1e9).round() / 1e9;
            Fault {
                at,
                target,
                action: FaultAction::Kill,
            }
        })
        .collect()
}

/// Every fault of the launch, sorted by time.
pub fn plan<G: RunGroup>(s: &Scenario<G>, cli: Vec<Fault>) -> Vec<Fault> {
    let mut all: Vec<Fault> = s.faults.iter().cloned().chain(cli).collect();
    all.sort_by(|a, b| a.at.total_cmp(&b.at));
    all
}

/// The faults given on one launcher's command line, as given: a multi-host run hands
/// them to every host (JSON over the control plane), and each host parses them alike.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CliFaults {
    pub kill: Vec<String>,
    pub stop: Vec<String>,
    /// `--chaos N --seed S`.
    pub chaos: Option<(usize, u64)>,
}

impl CliFaults {
    /// The faults, checked against the scenario (`--kill`s, then `--stop`s, then chaos).
    pub fn parse<G: RunGroup>(&self, s: &Scenario<G>) -> Result<Vec<Fault>, BadInput> {
        let mut all = Vec::new();
        for spec in &self.kill {
            all.push(parse_kill(spec, s)?);
        }
        for spec in &self.stop {
            all.push(parse_stop(spec, s)?);
        }
        if let Some((n, seed)) = self.chaos {
            all.extend(chaos(n, seed, s));
        }
        Ok(all)
    }
}
