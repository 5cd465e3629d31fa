//! Launching and supervising the processes of one host's run: the plan
//! ([`plan::LaunchPlan`]), spawning the tree's processes ([`spawn`]), handing them the
//! common start instant and following the monitor's progress ([`supervise`]),
//! injecting faults and recording what happened. `crate::hosts` builds multi-host
//! runs on these, and `crate::engine` runs a whole launch over both. Nothing here
//! knows the command line or the other hosts.

pub mod agents_file;
pub mod children;
pub mod coordinator;
pub mod dead_runs;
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
pub mod spawn;
mod supervisor;

pub use supervisor::{Around, Outcome, supervise};
