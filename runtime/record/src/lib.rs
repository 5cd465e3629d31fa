//! `formation-record`: what a run leaves, and reads back: the trajectory, the report,
//! the plots (drawn by `formation-plot`), a realtime run's inputs and (on request) an
//! MCAP record for robotics viewers.

pub mod atomic;
mod csv;
mod csv_compare;
mod csv_read;
pub mod decimal;
mod file_error;
mod finite;
mod group;
mod groups;
mod inputs;
pub mod mcap;
mod outputs;
mod parallel;
mod percentile;
mod report;
mod rows;
mod runtime_stats;
mod step_rows;

pub use atomic::{OutputWriteError, write_atomic};
pub use csv::{HEADER, PLANT_FILE, PlantRows, plant_header, write_csv, write_plant_csv};
pub use csv_compare::{Difference, first_difference};
pub use csv_read::{CsvError, read_csv, read_plant_csv, trajectory_bound};
pub use file_error::RunFileError;
pub use finite::{NotFinite, check_finite};
pub use group::{RecordGroup, written_quaternion};
pub use inputs::{
    COASTED_WHILE_DOWN, INPUTS_FILE, INPUTS_HEADER, INPUTS_HEADER_ROBOTS, Input, InputSource,
    Inputs, InputsError, NO_PARENT_SAMPLE, NOT_RECEIVED, PoseAges, add_pose_ages, inputs_bound,
    read_inputs, write_inputs,
};
pub use outputs::{OUTPUT_FILES, write_outputs, write_realtime_outputs};
pub use percentile::{nearest_rank, percentile};
pub use report::{Desired, Desired3, DesiredPose, Report, VehicleReport};
pub use rows::{FileRow, PoseRow, Row, Row3, Rows, Table};
pub use runtime_stats::{EdgeLatency, RuntimeStats};
// The one reader of every file read back is the core's (the scenario file is read
// there); named here too, where a run's files are read back.
pub use formation_core::bounded_read;
// The recorded run and its memory are the core's (the simulator fills them); the
// figures are formation-plot's. Both are named here too, where a record is written.
pub use formation_core::trajectory::{AgentSteps, Bodies, BodyRecord, State, Trajectory, memory};
pub use formation_plot as plot;
