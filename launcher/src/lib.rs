//! The library of the `formation` command: checks and simulates scenarios, launches
//! and supervises the multi-process runtime (the engine: [`engine`] over [`launch`]
//! and [`hosts`]), and watches, replays and exports runs. The command line itself
//! (launcher/command/) parses the arguments and dispatches here, or to
//! `formation_bench` for `formation bench`.

#![warn(clippy::undocumented_unsafe_blocks)]

pub mod attach;
pub mod commands;
pub mod engine;
pub mod exit;
pub mod hosts;
pub mod launch;
pub mod out_dir;
pub mod robot_sim;
pub mod robots;
pub mod study;
pub mod summary;
pub mod tls;
pub mod top;
