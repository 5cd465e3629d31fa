//! What each recorded state was computed from ([`Input`]): what `inputs.csv` holds
//! for every agent and step, so that a realtime run can be computed again in one
//! process (`sim::replay`).

/// `StateMsg::input_step` of a vehicle that had no parent sample yet.
pub const NO_PARENT_SAMPLE: u64 = u64::MAX;
/// `StateMsg::input_step` of a step a restarted vehicle coasted through while down.
pub const COASTED_WHILE_DOWN: u64 = u64::MAX - 1;

/// What one recorded state of one agent was computed from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Input {
    /// The reference: its own trajectory, a function of time.
    Clock,
    /// A vehicle: its law evaluated against its parent's state of step `step`,
    /// extrapolated with that state's twist over `(this step - step) dt`; the sample
    /// was `age_ns` old on arrival (receive minus send time; it does not enter the state).
    Parent { step: u64, age_ns: u64 },
    /// A vehicle that had no parent sample yet: its parent's initial state moved on
    /// with its initial twist.
    Initial,
    /// A step the vehicle was down for, published by its restarted process: the last
    /// twist held.
    CoastedWhileDown,
    /// No state of this step reached the record (neither its stream nor its journal):
    /// the monitor held the previous state's twist.
    Missing,
}

impl Input {
    /// The input a vehicle's state message states (`input_step`, `input_age_ns`).
    pub fn of_vehicle_message(input_step: u64, input_age_ns: u64) -> Input {
        match input_step {
            NO_PARENT_SAMPLE => Input::Initial,
            COASTED_WHILE_DOWN => Input::CoastedWhileDown,
            step => Input::Parent {
                step,
                age_ns: input_age_ns,
            },
        }
    }

    /// Its name in the file's `input` column.
    pub fn name(self) -> &'static str {
        match self {
            Input::Clock => "clock",
            Input::Parent { .. } => "parent",
            Input::Initial => "initial",
            Input::CoastedWhileDown => "coasted",
            Input::Missing => "missing",
        }
    }
}

/// Anything that knows each agent's input at each step (the monitor's record, or a
/// file read back).
pub trait InputSource {
    /// Agent `agent` (0 the reference, `k + 1` vehicle k) at step `step`.
    fn input(&self, agent: usize, step: usize) -> Input;
    /// When the monitor took that state from the agent's stream, on the scenario's
    /// timeline in nanoseconds (`t0 + (taken - start) * speed`); `None` for a state it
    /// read from the agent's journal or never had.
    fn received_ns(&self, agent: usize, step: usize) -> Option<u64>;
}
