//! `trajectory.csv`: one row per agent per step, floats in Rust's shortest
//! round-trip form so that two runs can be compared byte for byte. The columns after
//! `step,t,id` are the group's ([`RecordGroup`]).

use super::decimal::{push_f64, push_u64};
use super::group::RecordGroup;
use super::rows::Rows;
use super::{State, Trajectory};
use formation_core::trajectory::Bodies;
use formation_lie::{LieGroup, Se2};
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
    write_rows(trajectory, 0, |agent, step| trajectory[agent][step], out)
}

/// About how many rows a chunk holds (a few hundred KiB of text).
const CHUNK_ROWS: usize = 2048;

/// The rows `step,t,id,<fields>` of `cell(agent, step)` for every agent of the run of
/// `trajectory` (its ids and timeline) after the first `skip`, step by step. Chunks of
/// steps are formatted by several threads and written in order
/// ([`parallel`](super::parallel)), so that the formatting runs beside the kernel's
/// copy into the file.
fn write_rows<G: RecordGroup>(
    trajectory: &Trajectory<G>,
    skip: usize,
    cell: impl Fn(usize, usize) -> State<G> + Sync,
    out: &mut impl Write,
) -> io::Result<()> {
    let agents = trajectory.ids.len().saturating_sub(skip).max(1);
    let steps = (CHUNK_ROWS / agents).max(1);
    let chunks = trajectory.len().div_ceil(steps);
    super::parallel::write_chunks(chunks, out, |chunk| {
        let first = chunk * steps;
        let mut text = Vec::with_capacity(steps * agents * 128);
        for step in first..(first + steps).min(trajectory.len()) {
            push_rows(trajectory, skip, &cell, step, &mut text);
        }
        text
    })
}

/// The rows of step `step` (every agent after the first `skip`).
fn push_rows<G: RecordGroup>(
    trajectory: &Trajectory<G>,
    skip: usize,
    cell: &impl Fn(usize, usize) -> State<G>,
    step: usize,
    text: &mut Vec<u8>,
) {
    let t = trajectory.time(step);
    for (agent, id) in trajectory.ids.iter().enumerate().skip(skip) {
        let s = cell(agent, step);
        push_u64(text, step as u64);
        text.push(b',');
        push_f64(text, t);
        text.push(b',');
        text.extend_from_slice(id.as_bytes());
        G::push_fields(text, &s.pose, s.twist);
    }
}

/// The file of the bodies' record, written when any vehicle's body is not ideal.
pub const PLANT_FILE: &str = "plant.csv";

/// The header of `plant.csv` on group `G`: `step,t,id`, the pose columns of
/// `trajectory.csv` prefixed `m` (the measured pose), then the applied twist: `ux`,
/// `uy` (`uz`) for the linear velocity, `uomega` (`uwx`, `uwy`, `uwz`) for the angular.
pub fn plant_header<G: RecordGroup>() -> String {
    let pose_columns = G::COLUMNS.len() - G::DIM;
    let columns: Vec<String> = G::COLUMNS
        .iter()
        .enumerate()
        .map(|(i, c)| match c.strip_prefix('v') {
            // A linear velocity `vx` is the applied `ux`; `omega`, `wx` keep their names.
            Some(axis) if i >= pose_columns => format!("u{axis}"),
            _ if i >= pose_columns => format!("u{c}"),
            _ => format!("m{c}"),
        })
        .collect();
    format!("step,t,id,{}", columns.join(","))
}

/// Writes `plant.csv` of the run `trajectory` whose bodies did `bodies`: for every
/// step, each vehicle in file order (the reference has no body and no row), its
/// measured pose and applied twist, in `trajectory.csv`'s number format.
pub fn write_plant_csv<G: RecordGroup>(
    trajectory: &Trajectory<G>,
    bodies: &Bodies<G>,
    out: &mut impl Write,
) -> io::Result<()> {
    writeln!(out, "{}", plant_header::<G>())?;
    write_rows(
        trajectory,
        1,
        |agent, step| bodies.state(trajectory, agent, step),
        out,
    )
}

/// A run's bodies' record as `plant.csv` holds it, row by row (an MCAP record's
/// measured poses are read from it): per agent per step the measured pose and the
/// applied twist.
#[derive(Debug, Clone, Copy)]
pub struct PlantRows<'a, G: LieGroup> {
    /// The run's true record (its ids, its timeline, and the measured poses when
    /// every sensor is exact).
    pub trajectory: &'a Trajectory<G>,
    pub bodies: &'a Bodies<G>,
}

impl<G: RecordGroup> Rows<G> for PlantRows<'_, G> {
    fn ids(&self) -> &[String] {
        &self.trajectory.ids
    }

    fn len(&self) -> usize {
        self.trajectory.len()
    }

    fn time(&self, step: usize) -> f64 {
        self.trajectory.time(step)
    }

    fn row(&self, agent: usize, step: usize) -> G::Row {
        G::file_row(&self.bodies.state(self.trajectory, agent, step))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use formation_lie::{Se2, Se3};

    #[test]
    fn the_plant_header_names_the_measured_pose_then_the_applied_twist() {
        assert_eq!(plant_header::<Se2>(), "step,t,id,mx,my,mtheta,ux,uy,uomega");
        assert_eq!(
            plant_header::<Se3>(),
            "step,t,id,mx,my,mz,mqw,mqx,mqy,mqz,ux,uy,uz,uwx,uwy,uwz"
        );
    }
}
