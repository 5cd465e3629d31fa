//! `trajectory.csv`: one row per agent per step, floats in Rust's shortest
//! round-trip form so that two runs can be compared byte for byte. The columns after
//! `step,t,id` are the group's ([`RecordGroup`]).

use super::Trajectory;
use super::group::RecordGroup;
use formation_lie::Se2;
use std::io::{self, Write};

/// The header of an SE(2) trajectory file.
pub const HEADER: &str = <Se2 as RecordGroup>::CSV_HEADER;

/// Writes the trajectory: header, then for every step the reference and each
/// vehicle in file order.
pub fn write_csv<G: RecordGroup>(
    trajectory: &Trajectory<G>,
    out: &mut impl Write,
) -> io::Result<()> {
    writeln!(out, "{}", G::CSV_HEADER)?;
    for step in 0..trajectory.len() {
        let t = trajectory.time(step);
        for (id, states) in trajectory.ids.iter().zip(trajectory.agents()) {
            let s = &states[step];
            write!(out, "{step},{t},{id}")?;
            G::write_fields(out, &s.pose, s.twist)?;
        }
    }
    Ok(())
}
