//! What a run leaves: the trajectory, the report and the plots.

mod trajectory;
pub mod plot;

pub use trajectory::{State, Trajectory};
