//! A run as `trajectory.csv` holds it: per agent per step the group's columns as
//! numbers (SE(2): position, the heading `theta` and the twist; SE(3): position, the
//! quaternion as written and the twist). A [`Trajectory`](super::Trajectory) in
//! memory holds an SE(2) rotation as `(cos, sin)`, and the file its angle `theta()`;
//! reading the file back gives the angle, from which `(cos, sin)` cannot be had bit
//! for bit. Whatever is derived from a run's file (an MCAP record) is derived from
//! these [`Rows`], so that it is the same whether it was made from the run in memory
//! or from its files (a [`Table`]). Both are an [`AgentSteps`] matrix.

use super::AgentSteps;
use super::State;
use super::group::RecordGroup;
use formation_lie::{LieGroup, Twist, Twist3};
use std::fmt::Debug;

/// One row of an SE(2) `trajectory.csv` without its step, time and id.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Row {
    pub x: f64,
    pub y: f64,
    /// The heading exactly as written (radians, in `(-pi, pi]`).
    pub theta: f64,
    pub twist: Twist,
}

/// One row of an SE(3) `trajectory.csv` without its step, time and id.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Row3 {
    /// `(x, y, z)`.
    pub p: [f64; 3],
    /// `(qw, qx, qy, qz)` exactly as written: a unit quaternion with `qw >= 0`.
    pub q: [f64; 4],
    pub twist: Twist3,
}

/// What a row of any group gives: the pose it describes, its twist, and its pose in
/// space as a position and a unit quaternion.
pub trait PoseRow: Copy + Default + Debug + PartialEq {
    type Group: LieGroup;
    /// The pose of the row's numbers.
    fn pose(&self) -> Self::Group;
    /// The twist held over the step.
    fn twist(&self) -> <Self::Group as LieGroup>::Tangent;
    /// The position in space, `(x, y, z)`.
    fn position(&self) -> [f64; 3];
    /// The rotation as the unit quaternion `(w, x, y, z)` (Hamilton, scalar first).
    fn quaternion(&self) -> [f64; 4];
}

/// A run, agent by agent and step by step, as its trajectory file holds it.
pub trait Rows<G: RecordGroup> {
    /// Ids in agent order: "reference", then the vehicles in file order.
    fn ids(&self) -> &[String];
    /// Number of recorded steps (steps_total + 1).
    fn len(&self) -> usize;
    /// Time of step `i`, as in the file's `t` column.
    fn time(&self, step: usize) -> f64;
    /// Agent `agent` at step `step`.
    fn row(&self, agent: usize, step: usize) -> G::Row;

    fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// What a cell of a run gives its trajectory file: the row [`write_csv`](super::write_csv)
/// writes of a [`State`] ([`RecordGroup::file_row`]), or a row read back as it is.
pub trait FileRow<G: RecordGroup> {
    /// The row of the file for this cell.
    fn file_row(&self) -> G::Row;
}

impl<G: RecordGroup> FileRow<G> for State<G> {
    fn file_row(&self) -> G::Row {
        G::file_row(self)
    }
}

impl<R: PoseRow> FileRow<R::Group> for R
where
    R::Group: RecordGroup<Row = R>,
{
    fn file_row(&self) -> R {
        *self
    }
}

/// A run in memory ([`Trajectory`](super::Trajectory)) or read back ([`Table`]).
impl<G: RecordGroup, T: FileRow<G>> Rows<G> for AgentSteps<T> {
    fn ids(&self) -> &[String] {
        &self.ids
    }

    fn len(&self) -> usize {
        AgentSteps::len(self)
    }

    fn time(&self, step: usize) -> f64 {
        AgentSteps::time(self, step)
    }

    fn row(&self, agent: usize, step: usize) -> G::Row {
        self[agent][step].file_row()
    }
}

/// Rows read back from a trajectory file ([`read_csv`](super::read_csv)):
/// `table[agent][step]`, steps 0 ..= steps_total.
pub type Table<G> = AgentSteps<<G as RecordGroup>::Row>;
