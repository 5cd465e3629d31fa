//! What a run leaves: the trajectory, the report and the plots.

mod csv;
mod outputs;
mod percentile;
pub mod plot;
mod report;
mod runtime_stats;
mod trajectory;

pub use csv::{HEADER, write_csv};
pub use outputs::{OutputWriteError, write_outputs};
pub use percentile::{nearest_rank, percentile};
pub use report::{Desired, Report, VehicleReport};
pub use runtime_stats::{EdgeLatency, RuntimeStats};
pub use trajectory::{State, Trajectory};
