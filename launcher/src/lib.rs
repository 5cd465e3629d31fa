//! The `formation` command: checks and simulates scenarios, launches and supervises
//! the multi-process runtime, and runs the benchmarks.

#![warn(clippy::undocumented_unsafe_blocks)]

pub mod attach;
pub mod bench;
pub mod cli;
pub mod commands;
pub mod engine;
pub mod exit;
pub mod hosts;
pub mod launch;
pub mod out_dir;
pub mod summary;
pub mod top;
