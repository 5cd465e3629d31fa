//! The validated scenario: what every layer above `scenario` works from.
//!
//! The model is generic over the group of the file's `group` key, `Scenario<G>`; every
//! use names its group (`Scenario<Se2>` for the planar model).

use super::placement::Placement;
use super::supervision::{Fault, Supervision};
use crate::control::{Controller, Law, Timing};
use crate::plant::{PlantSpec, Ros2Robot};
use formation_lie::{LieGroup, Se2, Se3};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Holonomic (eq. 5) or unicycle (eq. 6, no lateral velocity once in formation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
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
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(bound(
    serialize = "G: Serialize, G::Tangent: Serialize",
    deserialize = "G: Deserialize<'de>, G::Tangent: Deserialize<'de>"
))]
pub struct Reference<G: LieGroup> {
    pub pose: G,
    pub twist: G::Tangent,
}

/// A vehicle's parent in the directed tree (eq. 25).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Parent {
    Reference,
    /// Index into [`Scenario::vehicles`].
    Vehicle(usize),
}

impl Parent {
    /// The parent's agent index in a run: 0 the reference, `j + 1` vehicle j (the
    /// same on every group).
    pub fn agent(self) -> usize {
        match self {
            Parent::Reference => 0,
            Parent::Vehicle(j) => j + 1,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(bound(
    serialize = "G: Serialize, G::Tangent: Serialize",
    deserialize = "G: Deserialize<'de>, G::Tangent: Deserialize<'de>"
))]
pub struct Vehicle<G: LieGroup> {
    pub id: String,
    pub parent: Parent,
    pub pose: G,
    /// e*: the desired configuration relative to the parent, heading resolved.
    pub desired: G,
    /// Whether the desired heading came from the non-holonomic condition (eq. 30/31;
    /// SE(2) only, always false on SE(3)).
    pub nonholonomic_heading: bool,
    pub model: Model,
    /// Number of edges to the reference (children of the reference have depth 1).
    pub depth: usize,
    /// Its body between law and pose (`[plant]` and its own `plant`; ideal without).
    #[serde(default, skip_serializing_if = "PlantSpec::is_ideal")]
    pub plant: PlantSpec<G>,
    /// A real robot over ROS 2 (its `ros2` key): in a realtime launch its pose is
    /// measured and its commands sent; `simulate` stands `plant` in for it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ros2: Option<Ros2Robot<G>>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(bound(
    serialize = "G: Serialize, G::Tangent: Serialize",
    deserialize = "G: Deserialize<'de>, G::Tangent: Deserialize<'de>"
))]
pub struct Scenario<G: LieGroup> {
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
    pub reference: Reference<G>,
    /// In file order.
    pub vehicles: Vec<Vehicle<G>>,
    /// Vehicle indices with every parent before its children.
    pub order: Vec<usize>,
    pub tolerance: f64,
    /// Faults to inject, sorted by time.
    pub faults: Vec<Fault>,
    pub supervision: Supervision,
    /// Which host each agent runs on ([`Placement::default`] without `host` keys).
    pub placement: Placement,
}

impl<G: LieGroup> Scenario<G> {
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
        self.vehicles
            .iter()
            .enumerate()
            .filter(move |(_, v)| v.parent == parent)
            .map(|(k, _)| k)
    }

    /// Whether any vehicle has a body that is not ideal.
    pub fn has_plants(&self) -> bool {
        self.vehicles.iter().any(|v| !v.plant.is_ideal())
    }

    /// Whether every vehicle measures its true pose exactly (see
    /// [`PlantSpec::has_exact_sensor`](crate::plant::PlantSpec::has_exact_sensor)).
    pub fn has_exact_sensors(&self) -> bool {
        self.vehicles.iter().all(|v| v.plant.has_exact_sensor())
    }

    /// The vehicles that are ROS 2 robots, in file order.
    pub fn robots(&self) -> impl Iterator<Item = (usize, &Vehicle<G>, &Ros2Robot<G>)> + '_ {
        self.vehicles
            .iter()
            .enumerate()
            .filter_map(|(k, v)| v.ros2.as_ref().map(|r| (k, v, r)))
    }

    /// The scenario as a realtime launch runs it: a robot's body is the robot itself
    /// (its `plant` stands in for it in `simulate` and in `formation robot`), so its
    /// in-tree body is ideal there and the pose it reports is its true pose. Its
    /// `max_twist` stays in [`Ros2Robot::max_twist`], which clamps what is sent.
    pub fn with_robots_as_bodies(mut self) -> Self {
        for v in &mut self.vehicles {
            if v.ros2.is_some() {
                v.plant = PlantSpec::default();
            }
        }
        self
    }

    /// The deepest vehicle's depth (0 with no vehicles).
    pub fn depth(&self) -> usize {
        self.vehicles.iter().map(|v| v.depth).max().unwrap_or(0)
    }
}

impl<G: LieGroup> Scenario<G> {
    /// The run's discrete clock.
    pub fn timing(&self) -> Timing {
        Timing {
            t0: self.t0,
            tf: self.tf,
            dt: self.dt,
            steps_to_tf: self.steps_to_tf,
        }
    }

    /// The initial pose of a vehicle's parent.
    pub fn initial_pose(&self, parent: Parent) -> G {
        match parent {
            Parent::Reference => self.reference.pose,
            Parent::Vehicle(j) => self.vehicles[j].pose,
        }
    }

    /// Vehicle `k`'s law, with e(t0) from the initial poses.
    pub fn controller(&self, k: usize) -> Controller<G> {
        let v = &self.vehicles[k];
        let initial = self.initial_pose(v.parent).between(&v.pose);
        Controller::new(self.law, self.timing(), v.desired, initial)
    }
}

/// A validated scenario on the group its file names (`group = "SE2" | "SE3"`).
#[derive(Debug, Clone, PartialEq)]
pub enum AnyScenario {
    Se2(Scenario<Se2>),
    Se3(Scenario<Se3>),
}

/// Evaluates `$body` with `$s` bound to the scenario of whichever group `$any`
/// holds: the one dispatch on a scenario's group (a new group is one more arm here,
/// beside its variant of [`AnyScenario`]). `$body` is compiled once per group, so it
/// may call code generic over any group trait the caller's layer needs.
#[macro_export]
macro_rules! on_group {
    ($any:expr, $s:pat => $body:expr) => {
        match $any {
            $crate::scenario::AnyScenario::Se2($s) => $body,
            $crate::scenario::AnyScenario::Se3($s) => $body,
        }
    };
}
