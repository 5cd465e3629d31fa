//! The validated scenario: what every layer above `scenario` works from.

use crate::lie::{Se2, Twist};
use std::path::PathBuf;

/// Which of the paper's laws drives the vehicles before tf (after tf all use eq. 22,
/// except `smooth`, whose gain after tf is 1/tau).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LawKind {
    /// Eq. 21 then eq. 22 (together eq. 23): real-time feedback with gain 1/(tf - t).
    Switching,
    /// Eq. 20 (Theorem 1): the constant twist planned at t0, then eq. 22.
    OpenLoop,
    /// Eq. 24: gain 1/(tf + tau - t) before tf and 1/tau after.
    Smooth,
    /// This project's minimiser of cost (9): straight-line relative position, then eq. 22.
    Geodesic,
}

impl LawKind {
    pub fn name(self) -> &'static str {
        match self {
            LawKind::Switching => "switching",
            LawKind::OpenLoop => "open-loop",
            LawKind::Smooth => "smooth",
            LawKind::Geodesic => "geodesic",
        }
    }
}

/// How the continuous law becomes a per-step twist held over dt.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Discretization {
    /// Sample the continuous law at t_i (zero-order hold).
    Zoh,
    /// Choose the twist whose exact flow lands on the continuous law's next point.
    Exact,
}

impl Discretization {
    pub fn name(self) -> &'static str {
        match self {
            Discretization::Zoh => "zoh",
            Discretization::Exact => "exact",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Law {
    pub kind: LawKind,
    /// Gain of eq. 22 after tf.
    pub alpha: f64,
    /// Eq. 24's tau (only for `smooth`).
    pub tau: f64,
    pub discretization: Discretization,
}

/// Holonomic (eq. 5) or unicycle (eq. 6, no lateral velocity once in formation).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Model {
    Holonomic,
    Unicycle,
}

impl Model {
    pub fn name(self) -> &'static str {
        match self {
            Model::Holonomic => "holonomic",
            Model::Unicycle => "unicycle",
        }
    }
}

/// The root of the tree: a trajectory with a constant body twist (eq. 7).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference {
    pub pose: Se2,
    pub twist: Twist,
}

/// A vehicle's parent in the directed tree (eq. 25).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Parent {
    Reference,
    /// Index into [`Scenario::vehicles`].
    Vehicle(usize),
}

#[derive(Debug, Clone, PartialEq)]
pub struct Vehicle {
    pub id: String,
    pub parent: Parent,
    pub pose: Se2,
    /// e*: the desired configuration relative to the parent, heading resolved.
    pub desired: Se2,
    /// Whether the desired heading came from the non-holonomic condition (eq. 30/31).
    pub nonholonomic_heading: bool,
    pub model: Model,
    /// Number of edges to the reference (children of the reference have depth 1).
    pub depth: usize,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    pub name: String,
    /// The file it was read from (for messages and reports).
    pub source: PathBuf,
    pub t0: f64,
    pub tf: f64,
    pub t_end: f64,
    pub dt: f64,
    /// (tf - t0) / dt, a whole number.
    pub steps_to_tf: u64,
    /// (t_end - t0) / dt, a whole number.
    pub steps_total: u64,
    pub law: Law,
    pub reference: Reference,
    /// In file order.
    pub vehicles: Vec<Vehicle>,
    /// Vehicle indices with every parent before its children.
    pub order: Vec<usize>,
    pub tolerance: f64,
}

impl Scenario {
    /// Time of step `i`: `t0 + i dt` (computed, never accumulated).
    pub fn time(&self, step: u64) -> f64 {
        self.t0 + step as f64 * self.dt
    }

    /// The id of a parent as written in the file.
    pub fn parent_id(&self, parent: Parent) -> &str {
        match parent {
            Parent::Reference => "reference",
            Parent::Vehicle(j) => &self.vehicles[j].id,
        }
    }

    /// Indices of the vehicles whose parent is `parent`.
    pub fn children(&self, parent: Parent) -> impl Iterator<Item = usize> + '_ {
        self.vehicles.iter().enumerate().filter(move |(_, v)| v.parent == parent).map(|(k, _)| k)
    }

    /// The deepest vehicle's depth (0 with no vehicles).
    pub fn depth(&self) -> usize {
        self.vehicles.iter().map(|v| v.depth).max().unwrap_or(0)
    }
}
