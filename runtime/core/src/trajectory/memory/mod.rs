//! The memory a run needs, and whether it fits: a run holds every agent's state at
//! every step (the [`Trajectory`](super::Trajectory)), so its memory grows as
//! agents x steps. [`ensure_fits`] refuses, before anything is allocated, a run whose
//! estimate exceeds what this process may use (the tightest of its address-space
//! limit, its cgroup's memory limit and the machine's available memory), and
//! [`try_filled`] allocates the big arrays fallibly, so that an allocation that fails
//! anyway is an error ([`MemoryError::OutOfMemory`]) rather than an abort.

mod huge_pages;
mod limits;

use super::State;
use crate::failure::{Failure, FailureKind};
use crate::scenario::Scenario;
use formation_lie::LieGroup;
use formation_lie::Se2;
pub use limits::{Limit, limits};

/// Bytes per agent and step of an SE(2) trajectory: one [`State`] (pose and twist);
/// a run on another group holds its own `State<G>` instead.
pub const TRAJECTORY_BYTES_PER_AGENT_STEP: u64 = size_of::<State<Se2>>() as u64;
/// Bytes per agent and step the monitor of `launch` holds: the trajectory, a
/// received flag and the vehicle's input record (parent step used, its age).
pub const MONITOR_BYTES_PER_AGENT_STEP: u64 =
    TRAJECTORY_BYTES_PER_AGENT_STEP + size_of::<bool>() as u64 + size_of::<(u64, u64)>() as u64;
/// Bytes per agent and step `formation replay` holds: the trajectory it computes and
/// the run's inputs read back (with their receive times).
pub const REPLAY_BYTES_PER_AGENT_STEP: u64 =
    TRAJECTORY_BYTES_PER_AGENT_STEP + size_of::<super::Input>() as u64 + size_of::<u64>() as u64;
/// Bytes per step the realtime monitor needs at the end for one edge's message ages.
pub const REALTIME_BYTES_PER_STEP: u64 = size_of::<u64>() as u64;
/// Bytes per agent and step the realtime monitor holds beside
/// [`MONITOR_BYTES_PER_AGENT_STEP`]: when it took each state (`inputs.csv`'s
/// `received_ns`).
pub const REALTIME_BYTES_PER_AGENT_STEP: u64 = size_of::<u64>() as u64;
/// What `simulate` needs whatever the run's size: the program, the plots (decimated
/// to a fixed number of points), write buffers. Measured: 14 MiB peak resident and
/// under 20 MB of address space for a small run.
pub const FIXED_BYTES: u64 = 32 * MIB;
/// What the monitor process needs whatever the run's size: the program, its threads'
/// stacks and iceoryx2's mappings. Measured: 80 MB of address space with 5 agents.
pub const MONITOR_FIXED_BYTES: u64 = 96 * MIB;
/// What the monitor needs per agent whatever the steps: its subscription's shared
/// memory mappings. Measured: about 0.5 MB of address space per agent (64 vehicles).
pub const MONITOR_BYTES_PER_AGENT: u64 = MIB;
const MIB: u64 = 1024 * 1024;

/// Which process holds the trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Holder {
    /// `formation simulate`.
    Simulate,
    /// The monitor process of `formation launch`.
    Monitor { realtime: bool },
    /// `formation replay`.
    Replay,
}

/// The estimated peak memory of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Estimate {
    /// The reference and the vehicles.
    pub agents: u64,
    /// Recorded steps (steps_total + 1).
    pub steps: u64,
    pub bytes_per_agent_step: u64,
    /// What does not grow with the steps ([`FIXED_BYTES`], or the monitor's).
    pub fixed_bytes: u64,
    /// The total.
    pub bytes: u64,
}

impl Estimate {
    pub fn of<G: LieGroup>(scenario: &Scenario<G>, holder: Holder) -> Estimate {
        let agents = scenario.vehicles.len() as u64 + 1;
        let steps = scenario.steps_total.saturating_add(1);
        let (per, per_step, fixed) = match holder {
            Holder::Simulate => (TRAJECTORY_BYTES_PER_AGENT_STEP, 0, FIXED_BYTES),
            Holder::Replay => (REPLAY_BYTES_PER_AGENT_STEP, 0, FIXED_BYTES),
            Holder::Monitor { realtime } => (
                MONITOR_BYTES_PER_AGENT_STEP
                    + if realtime {
                        REALTIME_BYTES_PER_AGENT_STEP
                    } else {
                        0
                    },
                if realtime { REALTIME_BYTES_PER_STEP } else { 0 },
                MONITOR_FIXED_BYTES.saturating_add(agents.saturating_mul(MONITOR_BYTES_PER_AGENT)),
            ),
        };
        // The group's state in place of the SE(2) one the constants count.
        let mut per = per - TRAJECTORY_BYTES_PER_AGENT_STEP + size_of::<State<G>>() as u64;
        // Vehicles with bodies: a second record of states (what each measured and
        // applied), in `simulate` and in the monitor.
        if scenario.has_plants() && holder != Holder::Replay {
            per += size_of::<State<G>>() as u64;
        }
        let bytes = agents
            .saturating_mul(steps)
            .saturating_mul(per)
            .saturating_add(steps.saturating_mul(per_step))
            .saturating_add(fixed);
        Estimate {
            agents,
            steps,
            bytes_per_agent_step: per,
            fixed_bytes: fixed,
            bytes,
        }
    }
}

/// Why a run's memory is not there.
#[derive(Debug, thiserror::Error)]
pub enum MemoryError {
    /// The estimate exceeds a limit: refused before the run (bad input, exit code 2).
    #[error(
        "{}: the run needs about {} ({} agents x {} steps x {} bytes, plus {} fixed), more \
         than the {} available under {}; use fewer steps ((t_end - t0) / dt) or vehicles",
        scenario.display(),
        human(estimate.bytes),
        estimate.agents,
        estimate.steps,
        estimate.bytes_per_agent_step,
        human(estimate.fixed_bytes),
        human(limit.bytes),
        limit.what
    )]
    TooLarge {
        scenario: std::path::PathBuf,
        estimate: Estimate,
        limit: Limit,
    },
    /// An allocation failed although the estimate fitted (a runtime failure).
    #[error("out of memory: cannot allocate {} for {what}", human(*bytes))]
    OutOfMemory { what: &'static str, bytes: u64 },
}

impl MemoryError {
    /// Whether the run was refused up front (exit code 2) rather than failed (3).
    pub fn is_bad_input(&self) -> bool {
        self.kind() == FailureKind::BadInput
    }
}

impl Failure for MemoryError {
    fn kind(&self) -> FailureKind {
        match self {
            MemoryError::TooLarge { .. } => FailureKind::BadInput,
            MemoryError::OutOfMemory { .. } => FailureKind::Runtime,
        }
    }
}
crate::register_failure!(MemoryError);

/// The estimate of `scenario` run by `holder`, if it fits under every limit of
/// [`limits`]; else [`MemoryError::TooLarge`] naming the tightest.
pub fn ensure_fits<G: LieGroup>(
    scenario: &Scenario<G>,
    holder: Holder,
) -> Result<Estimate, MemoryError> {
    check(scenario, Estimate::of(scenario, holder), &limits())
}

fn check<G: LieGroup>(
    scenario: &Scenario<G>,
    estimate: Estimate,
    limits: &[Limit],
) -> Result<Estimate, MemoryError> {
    match limits.iter().min_by_key(|l| l.bytes) {
        Some(limit) if estimate.bytes > limit.bytes => Err(MemoryError::TooLarge {
            scenario: scenario.source.clone(),
            estimate,
            limit: limit.clone(),
        }),
        _ => Ok(estimate),
    }
}

/// An empty vector with room for `len` elements, or [`MemoryError::OutOfMemory`]
/// naming `what` (never an abort).
pub fn try_with_capacity<T>(len: usize, what: &'static str) -> Result<Vec<T>, MemoryError> {
    let mut v = Vec::new();
    v.try_reserve_exact(len)
        .map_err(|_| MemoryError::OutOfMemory {
            what,
            bytes: (len as u64).saturating_mul(size_of::<T>() as u64),
        })?;
    huge_pages::advise(&mut v);
    Ok(v)
}

/// `len` copies of `value`, or [`MemoryError::OutOfMemory`] naming `what` if the
/// memory cannot be had (never an abort).
pub fn try_filled<T: Clone>(
    len: usize,
    value: T,
    what: &'static str,
) -> Result<Vec<T>, MemoryError> {
    let mut v = try_with_capacity(len, what)?;
    v.resize(len, value);
    Ok(v)
}

/// Bytes in binary units, e.g. "2.6 GiB".
pub fn human(bytes: u64) -> String {
    const UNITS: [&str; 5] = ["bytes", "KiB", "MiB", "GiB", "TiB"];
    let mut value = bytes as f64;
    let mut unit = 0;
    while value >= 1024.0 && unit + 1 < UNITS.len() {
        value /= 1024.0;
        unit += 1;
    }
    if unit == 0 {
        format!("{bytes} bytes")
    } else {
        format!("{value:.1} {}", UNITS[unit])
    }
}

#[cfg(test)]
mod tests;
