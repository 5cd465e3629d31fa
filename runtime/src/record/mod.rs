//! What a run leaves: the trajectory, the report, the plots and (on request) an MCAP
//! record for robotics viewers.

pub mod atomic;
mod csv;
mod csv_read;
pub mod mcap;
pub mod memory;
mod outputs;
mod percentile;
pub mod plot;
mod report;
mod rows;
mod runtime_stats;
mod trajectory;

pub use atomic::{OutputWriteError, write_atomic};
pub use csv::{HEADER, write_csv};
pub use csv_read::{CsvError, read_csv};
pub use outputs::{OUTPUT_FILES, write_outputs};
pub use percentile::{nearest_rank, percentile};
pub use report::{Desired, Report, VehicleReport};
pub use rows::{Row, Rows, Table};
pub use runtime_stats::{EdgeLatency, RuntimeStats};
pub use trajectory::{State, Trajectory};
