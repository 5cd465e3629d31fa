//! What a run leaves: the trajectory, the report, the plots, a realtime run's inputs
//! and (on request) an MCAP record for robotics viewers.

pub mod atomic;
mod csv;
mod csv_compare;
mod csv_read;
mod file_error;
mod group;
mod inputs;
pub mod mcap;
pub mod memory;
mod outputs;
mod percentile;
pub mod plot;
mod report;
mod rows;
mod runtime_stats;
mod step_rows;
mod trajectory;

pub use atomic::{OutputWriteError, write_atomic};
pub use csv::{HEADER, write_csv};
pub use csv_compare::{Difference, first_difference};
pub use csv_read::{CsvError, read_csv};
pub use file_error::RunFileError;
pub use group::{Group, RecordGroup, written_quaternion};
pub use inputs::{
    COASTED_WHILE_DOWN, INPUTS_FILE, INPUTS_HEADER, Input, InputSource, Inputs, InputsError,
    NO_PARENT_SAMPLE, NOT_RECEIVED, read_inputs, write_inputs,
};
pub use outputs::{OUTPUT_FILES, write_outputs, write_realtime_outputs};
pub use percentile::{nearest_rank, percentile};
pub use report::{Desired, Desired3, DesiredPose, Report, VehicleReport};
pub use rows::{PoseRow, Row, Row3, Rows, Table};
pub use runtime_stats::{EdgeLatency, RuntimeStats};
pub use trajectory::{State, Trajectory};
