//! Launching and supervising a multi-process run: spawn the tree's processes, hand
//! them the common start instant, follow the monitor's progress, and clean the
//! run's shared memory whatever happens.

pub mod agents_file;
pub mod children;
pub mod coordinator;
pub mod events;
pub mod faults;
mod injector;
pub mod interrupt;
pub mod live_record;
mod policy;
pub mod progress;
pub mod records;
pub mod run_file;
pub mod spawn;
mod supervisor;

pub use supervisor::{Outcome, supervise};
