//! Launching and supervising a multi-process run, the engine under `formation
//! launch`: from a [`plan::LaunchPlan`], claim the output folder and a namespace
//! ([`engine`]), spawn the tree's processes, hand them the common start instant,
//! follow the monitor's progress, and clean the run's shared memory whatever
//! happens. Nothing here knows the command line.

pub mod agents_file;
pub mod children;
pub mod coordinator;
pub mod dead_runs;
pub mod engine;
pub mod events;
pub mod faults;
mod injector;
pub mod interrupt;
pub mod live_record;
pub mod plan;
mod policy;
pub mod progress;
pub mod records;
pub mod run_claim;
pub mod run_file;
pub mod spawn;
mod supervisor;

pub use supervisor::{Outcome, supervise};
