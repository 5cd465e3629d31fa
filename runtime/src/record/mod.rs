//! What a run leaves: the trajectory, the report and the plots.

mod csv;
mod outputs;
pub mod plot;
mod report;
mod runtime_stats;
mod trajectory;

pub use csv::{write_csv, HEADER};
pub use outputs::{write_outputs, OutputWriteError};
pub use report::{Desired, Report, VehicleReport};
pub use runtime_stats::{percentile, EdgeLatency, RuntimeStats};
pub use trajectory::{State, Trajectory};
