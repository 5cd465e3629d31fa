//! `formation-runtime`: the library behind the `formation` command.
//!
//! Layers, each depending only on those before it:
//! - [`lie`]: SE(2) and SE(3) poses and twists (exp, log, Ad), and the `LieGroup` trait.
//! - [`control`]: the paper's formation laws, and where each is evaluated per step.
//! - [`scenario`]: the TOML scenario file, its validation and the formation tree.
//! - [`sim`]: the single-process simulator (the reference result).
//! - [`record`]: trajectories, reports and plots.
//! - [`transport`]: the iceoryx2 shared-memory messages and services (no maths).
//! - [`rng`]: the seedable generator of generated scenarios and drawn faults.

#![warn(clippy::undocumented_unsafe_blocks)]

pub mod control;
pub mod lie;
pub mod record;
pub mod rng;
pub mod scenario;
pub mod sim;
pub mod transport;
