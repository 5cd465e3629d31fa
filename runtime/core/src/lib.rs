//! `formation-core`: the paper's laws over the groups of `formation-lie`, the scenario
//! file and its formation tree, the single-process simulator, and the recorded run it
//! fills. No transport and no file format but the scenario's TOML, and the one bounded
//! reader that every file read back goes through.
//!
//! Modules, each depending only on those before it:
//! - [`failure`]: whose fault an error is (its exit code).
//! - [`bounded_read`]: the one reader of every file read back (regular files only,
//!   each kind within its bound).
//! - [`control`]: the paper's formation laws, and where each is evaluated per step.
//! - [`plant`]: a vehicle's body between its law and its pose (lag, saturation,
//!   disturbance, noise, delay, dropout).
//! - [`scenario`]: the TOML scenario file, its validation and the formation tree.
//! - [`trajectory`]: every agent's state at every step (and what each was computed
//!   from), and the memory a run needs.
//! - [`sim`]: the single-process simulator (the reference result) and the replay of a
//!   realtime run's recorded inputs.

pub mod bounded_read;
pub mod control;
pub mod failure;
pub mod plant;
pub mod scenario;
pub mod sim;
pub mod trajectory;
