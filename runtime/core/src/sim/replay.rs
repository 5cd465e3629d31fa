//! A realtime run computed again in one process from its record (`inputs.csv`):
//! every vehicle's law evaluated on the parent state of the step it used,
//! extrapolated as the vehicle did ([`parent_input`]), with the same [`Stepper`]; the
//! steps a restarted vehicle coasted through held its last twist; the steps that
//! never reached the record filled as the monitor filled them ([`State::coasted`]).
//! With the run's law this reproduces the run's trajectory bit for bit.

use super::parent_input::parent_input;
use super::stepper::Stepper;
use crate::control::kinematics::propagate;
use crate::scenario::Scenario;
use crate::trajectory::memory::MemoryError;
use crate::trajectory::{Input, InputSource, State, Trajectory};
use formation_lie::LieGroup;

/// Why a record cannot be replayed.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    #[error("{id} at step {step}: a {role} cannot have the input {input:?}")]
    Impossible {
        id: String,
        step: usize,
        role: &'static str,
        input: Input,
    },
    #[error(transparent)]
    Memory(#[from] MemoryError),
}

impl crate::failure::Failure for ReplayError {
    fn kind(&self) -> crate::failure::FailureKind {
        match self {
            ReplayError::Impossible { .. } => crate::failure::FailureKind::BadInput,
            ReplayError::Memory(e) => e.kind(),
        }
    }
}
crate::register_failure!(ReplayError);

/// The trajectory of `scenario` (whose law may differ from the run's) driven by
/// `inputs`, the record of a realtime run of it.
pub fn replay<G: LieGroup>(
    scenario: &Scenario<G>,
    inputs: &dyn InputSource,
) -> Result<Trajectory<G>, ReplayError> {
    let mut trajectory = Trajectory::try_new(scenario)?;
    replay_reference(scenario, inputs, &mut trajectory)?;
    for &k in &scenario.order {
        replay_vehicle(scenario, k, inputs, &mut trajectory)?;
    }
    Ok(trajectory)
}

/// The reference moves with its constant twist from its initial pose, whatever
/// happened to its process (a restarted reference resumes after its journal).
fn replay_reference<G: LieGroup>(
    scenario: &Scenario<G>,
    inputs: &dyn InputSource,
    trajectory: &mut Trajectory<G>,
) -> Result<(), ReplayError> {
    let twist = scenario.reference.twist;
    let mut pose = scenario.reference.pose;
    for i in 0..trajectory.len() {
        let state = match inputs.input(0, i) {
            Input::Clock => State { pose, twist },
            Input::Missing => filled(&trajectory[0], i, trajectory.dt),
            input => return Err(impossible(trajectory, 0, i, "reference", input)),
        };
        trajectory[0][i] = state;
        pose = propagate(&pose, twist, scenario.dt);
    }
    Ok(())
}

fn replay_vehicle<G: LieGroup>(
    scenario: &Scenario<G>,
    k: usize,
    inputs: &dyn InputSource,
    trajectory: &mut Trajectory<G>,
) -> Result<(), ReplayError> {
    let a = k + 1;
    let parent = scenario.vehicles[k].parent;
    let p = parent.agent();
    let mut stepper = Stepper::new(scenario, k);
    for i in 0..trajectory.len() {
        let step = i as u64;
        let state = match inputs.input(a, i) {
            Input::Parent { step: heard, .. } => {
                let used = trajectory[p][heard as usize];
                let s = parent_input(scenario, parent, step, Some((heard, &used)));
                stepper.step(&s.pose, s.twist).state
            }
            Input::Initial => {
                let s = parent_input(scenario, parent, step, None);
                stepper.step(&s.pose, s.twist).state
            }
            Input::CoastedWhileDown => {
                let last = i
                    .checked_sub(1)
                    .map_or(G::Tangent::default(), |h| trajectory[a][h].twist);
                stepper.hold(last).state
            }
            Input::Missing => {
                let s = filled(&trajectory[a], i, trajectory.dt);
                stepper.resume_after(step, &s);
                s
            }
            input @ Input::Clock => return Err(impossible(trajectory, a, i, "vehicle", input)),
        };
        trajectory[a][i] = state;
    }
    Ok(())
}

/// A step missing from the record, as the monitor fills it: the previous step's
/// state coasted (step 0: the record's empty state).
fn filled<G: LieGroup>(states: &[State<G>], i: usize, dt: f64) -> State<G> {
    i.checked_sub(1)
        .map_or(State::empty(), |h| states[h].coasted(dt))
}

fn impossible<G: LieGroup>(
    trajectory: &Trajectory<G>,
    agent: usize,
    step: usize,
    role: &'static str,
    input: Input,
) -> ReplayError {
    ReplayError::Impossible {
        id: trajectory.ids[agent].clone(),
        step,
        role,
        input,
    }
}
