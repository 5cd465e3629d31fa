//! Readers of a live launch from outside it (`formation observe`, `formation top`):
//! its `run.json` read and checked ([`LiveRun`]), this user's newest live run
//! ([`newest_live_run`]), and one observer port per agent that survives the agents'
//! restarts ([`ObserverPorts`]).

mod newest;
mod ports;
mod run_file;

pub use newest::newest_live_run;
pub use ports::{ObserverPorts, PortState};
pub use run_file::LiveRun;
