//! `inputs.csv` of a realtime run: for every agent and step, what its recorded state
//! was computed from (which parent step, or that the vehicle coasted while down, or
//! that no state reached the record), so that `formation replay` can compute the run
//! again in one process. Rows are in `trajectory.csv`'s order, one per agent per step.

use super::memory::{MemoryError, try_filled};
use super::step_rows::{StepRows, run_csv};
use formation_core::bounded_read::Bound;
use formation_core::scenario::Scenario;
use formation_core::trajectory::scenario_steps;
pub use formation_core::trajectory::{COASTED_WHILE_DOWN, Input, InputSource, NO_PARENT_SAMPLE};
use formation_lie::LieGroup;
use std::io::{self, Write};
use std::path::Path;

/// The file's name in a run folder.
pub const INPUTS_FILE: &str = "inputs.csv";

pub const INPUTS_HEADER: &str = "step,id,input,input_step,input_age_ns,received_ns";

/// The header of a run with ROS 2 robots, once its launcher added each robot
/// vehicle's pose ages ([`add_pose_ages`]).
pub const INPUTS_HEADER_ROBOTS: &str =
    "step,id,input,input_step,input_age_ns,received_ns,pose_age_ns";

mod pose_ages;
pub use pose_ages::{PoseAges, add_pose_ages};

/// Writes `inputs.csv` for agents `ids` (trajectory order) over `steps` steps.
pub fn write_inputs(
    ids: &[String],
    steps: usize,
    source: &dyn InputSource,
    out: &mut impl Write,
) -> io::Result<()> {
    writeln!(out, "{INPUTS_HEADER}")?;
    for step in 0..steps {
        for (agent, id) in ids.iter().enumerate() {
            let input = source.input(agent, step);
            let name = input.name();
            match input {
                Input::Parent { step: j, age_ns } => {
                    write!(out, "{step},{id},{name},{j},{age_ns},")?
                }
                _ => write!(out, "{step},{id},{name},,,")?,
            }
            match source.received_ns(agent, step) {
                Some(t) => writeln!(out, "{t}")?,
                None => writeln!(out)?,
            }
        }
    }
    Ok(())
}

/// The bound of the `inputs.csv` of a run of `scenario` (see
/// [`run_csv`](super::step_rows::run_csv)).
pub fn inputs_bound<G: LieGroup>(scenario: &Scenario<G>) -> Bound {
    run_csv("the run's inputs", scenario)
}

/// Why an `inputs.csv` cannot be used.
pub type InputsError = super::file_error::RunFileError;

/// A run's inputs read back: `per_agent[agent][step]`, and `received[agent][step]`
/// the `received_ns` ([`NOT_RECEIVED`] where the file has none).
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    pub per_agent: Vec<Vec<Input>>,
    pub received: Vec<Vec<u64>>,
}

/// [`Inputs::received`] of a state the monitor did not take from a stream.
pub const NOT_RECEIVED: u64 = u64::MAX;

impl InputSource for Inputs {
    fn input(&self, agent: usize, step: usize) -> Input {
        self.per_agent[agent][step]
    }

    fn received_ns(&self, agent: usize, step: usize) -> Option<u64> {
        let t = self.received[agent][step];
        (t != NOT_RECEIVED).then_some(t)
    }
}

/// Reads the `inputs.csv` at `path` of a realtime run of `scenario`: the header, every
/// agent in trajectory order at every step, inputs that the agent's role can have
/// (the reference: `clock` or `missing`), parent steps within the run, no coasting at
/// step 0.
pub fn read_inputs<G: LieGroup>(
    path: &Path,
    scenario: &Scenario<G>,
) -> Result<Inputs, InputsError> {
    // A run with robots has their pose ages, unless its launcher could not add them.
    let headers: &[&str] = match scenario.robots().next() {
        Some(_) => &[INPUTS_HEADER_ROBOTS, INPUTS_HEADER],
        None => &[INPUTS_HEADER],
    };
    let (rows, header) = StepRows::open_any(path, inputs_bound(scenario), headers)?;
    let with_ages = headers[header] == INPUTS_HEADER_ROBOTS;
    let robot: Vec<bool> = std::iter::once(false)
        .chain(scenario.vehicles.iter().map(|v| v.ros2.is_some()))
        .collect();
    let ids: Vec<&str> = std::iter::once(formation_core::scenario::REFERENCE)
        .chain(scenario.vehicles.iter().map(|v| v.id.as_str()))
        .collect();
    let steps = scenario_steps(scenario).ok_or(MemoryError::OutOfMemory {
        what: "the run's inputs",
        bytes: u64::MAX,
    })?;
    let mut per_agent = try_filled(ids.len(), Vec::new(), "the run's inputs")?;
    for agent in &mut per_agent {
        *agent = try_filled(steps, Input::Missing, "the run's inputs")?;
    }
    let mut received = try_filled(ids.len(), Vec::new(), "the run's inputs")?;
    for agent in &mut received {
        *agent = try_filled(steps, NOT_RECEIVED, "the run's inputs")?;
    }
    rows.read(steps, ids.len(), |step, agent, text| {
        let text = match with_ages {
            true => without_pose_age(text, robot[agent])?,
            false => text,
        };
        let (input, at) = parse_row(text, step, ids[agent], agent == 0, scenario)?;
        per_agent[agent][step] = input;
        received[agent][step] = at.unwrap_or(NOT_RECEIVED);
        Ok(())
    })?;
    Ok(Inputs {
        per_agent,
        received,
    })
}

/// A row of a file with pose ages without its last column, which must be empty or,
/// on a robot vehicle's row, a whole number.
fn without_pose_age(text: &str, robot: bool) -> Result<&str, String> {
    let Some((row, age)) = text.rsplit_once(',') else {
        return Err("expected 7 fields, found 1".to_string());
    };
    match age {
        "" => Ok(row),
        _ if !robot => Err(format!(
            "pose_age_ns = {age:?} on the row of an agent that is no robot"
        )),
        _ => match age.parse::<u64>() {
            Ok(_) => Ok(row),
            Err(_) => Err(format!("pose_age_ns = {age:?} is not a whole number")),
        },
    }
}

/// One row, which must be agent `id` at `step`: its input and its `received_ns`.
fn parse_row<G: LieGroup>(
    text: &str,
    step: usize,
    id: &str,
    reference: bool,
    scenario: &Scenario<G>,
) -> Result<(Input, Option<u64>), String> {
    let fields: Vec<&str> = text.split(',').collect();
    let [s, got_id, kind, input_step, age, received] = fields[..] else {
        return Err(format!("expected 6 fields, found {}", fields.len()));
    };
    let at = match received {
        "" => None,
        v => match v.parse::<u64>() {
            Ok(t) if t != NOT_RECEIVED => Some(t),
            _ => return Err(format!("received_ns = {v:?} is not a whole number")),
        },
    };
    if at.is_some() && kind == "missing" {
        return Err("a missing state has no received_ns".to_string());
    }
    let input = parse_input(
        [s, got_id, kind, input_step, age],
        step,
        id,
        reference,
        scenario,
    )?;
    Ok((input, at))
}

/// The input columns of a row (see [`parse_row`]).
fn parse_input<G: LieGroup>(
    [s, got_id, kind, input_step, age]: [&str; 5],
    step: usize,
    id: &str,
    reference: bool,
    scenario: &Scenario<G>,
) -> Result<Input, String> {
    if s != step.to_string() || got_id != id {
        return Err(format!(
            "expected step {step} of {id:?}, found step {s:?} of {got_id:?}"
        ));
    }
    let input = match kind {
        "clock" => Input::Clock,
        "parent" => {
            let number = |name: &str, v: &str| {
                v.parse::<u64>()
                    .map_err(|_| format!("{name} = {v:?} is not a whole number"))
            };
            let j = number("input_step", input_step)?;
            if j > scenario.steps_total {
                return Err(format!(
                    "input_step = {j} is beyond the run's last step {}",
                    scenario.steps_total
                ));
            }
            let age_ns = number("input_age_ns", age)?;
            return if reference {
                Err("the reference has no parent: its input is clock or missing".to_string())
            } else {
                Ok(Input::Parent { step: j, age_ns })
            };
        }
        "initial" => Input::Initial,
        "coasted" => Input::CoastedWhileDown,
        "missing" => Input::Missing,
        other => {
            return Err(format!(
                "input = {other:?} is none of clock, parent, initial, coasted, missing"
            ));
        }
    };
    if !input_step.is_empty() || !age.is_empty() {
        return Err(format!(
            "input_step and input_age_ns are only for input = parent, found {input_step:?} \
             and {age:?} with {kind}"
        ));
    }
    match input {
        Input::Clock if !reference => Err(format!(
            "{id} is a vehicle: its input is parent, initial, coasted or missing"
        )),
        Input::Initial | Input::CoastedWhileDown if reference => Err(format!(
            "the reference has no parent: its input is clock or missing, not {kind}"
        )),
        Input::CoastedWhileDown if step == 0 => {
            Err("a vehicle cannot coast at step 0 (it has held no twist yet)".to_string())
        }
        _ => Ok(input),
    }
}

#[cfg(test)]
mod tests;
