//! A run as `trajectory.csv` holds it: per agent per step the position, the heading
//! `theta` and the twist, as numbers. A [`Trajectory`] in memory holds the rotation
//! as `(cos, sin)`, and the file its angle `theta()`; reading the file back gives the
//! angle, from which `(cos, sin)` cannot be had bit for bit. Whatever is derived from
//! a run's file (an MCAP record) is derived from these [`Rows`], so that it is the
//! same whether it was made from the run in memory or from its files.

use super::Trajectory;
use super::memory::{MemoryError, try_filled};
use crate::lie::{Se2, Twist};
use crate::scenario::Scenario;

/// One row of `trajectory.csv` without its step, time and id.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Row {
    pub x: f64,
    pub y: f64,
    /// The heading exactly as written (radians, in `(-pi, pi]`).
    pub theta: f64,
    pub twist: Twist,
}

impl Row {
    /// The pose `Se2::new(x, y, theta)`: the rotation recomputed from the heading.
    pub fn pose(&self) -> Se2 {
        Se2::new(self.x, self.y, self.theta)
    }
}

/// A run, agent by agent and step by step, as its trajectory file holds it.
pub trait Rows {
    /// Ids in agent order: "reference", then the vehicles in file order.
    fn ids(&self) -> &[String];
    /// Number of recorded steps (steps_total + 1).
    fn len(&self) -> usize;
    /// Time of step `i`, as in the file's `t` column.
    fn time(&self, step: usize) -> f64;
    /// Agent `agent` at step `step`.
    fn row(&self, agent: usize, step: usize) -> Row;

    fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

impl Rows for Trajectory {
    fn ids(&self) -> &[String] {
        &self.ids
    }

    fn len(&self) -> usize {
        Trajectory::len(self)
    }

    fn time(&self, step: usize) -> f64 {
        Trajectory::time(self, step)
    }

    /// What [`write_csv`](super::write_csv) writes: `theta()` of the pose.
    fn row(&self, agent: usize, step: usize) -> Row {
        let s = &self.states[agent][step];
        Row {
            x: s.pose.x,
            y: s.pose.y,
            theta: s.pose.theta(),
            twist: s.twist,
        }
    }
}

/// Rows read back from a trajectory file ([`read_csv`](super::read_csv)).
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    pub ids: Vec<String>,
    /// `rows[agent][step]`, steps 0 ..= steps_total.
    pub rows: Vec<Vec<Row>>,
    pub t0: f64,
    pub dt: f64,
}

impl Table {
    /// A table sized for the scenario, every row zero, or
    /// [`MemoryError::OutOfMemory`] if the memory cannot be had.
    pub fn try_new(scenario: &Scenario) -> Result<Self, MemoryError> {
        let steps = usize::try_from(scenario.steps_total)
            .ok()
            .and_then(|s| s.checked_add(1))
            .ok_or(MemoryError::OutOfMemory {
                what: "the trajectory",
                bytes: u64::MAX,
            })?;
        let mut ids = vec!["reference".to_string()];
        ids.extend(scenario.vehicles.iter().map(|v| v.id.clone()));
        let mut rows = try_filled(ids.len(), Vec::new(), "the trajectory")?;
        for agent in &mut rows {
            *agent = try_filled(steps, Row::default(), "the trajectory")?;
        }
        Ok(Table {
            ids,
            rows,
            t0: scenario.t0,
            dt: scenario.dt,
        })
    }
}

impl Rows for Table {
    fn ids(&self) -> &[String] {
        &self.ids
    }

    fn len(&self) -> usize {
        self.rows.first().map_or(0, Vec::len)
    }

    /// `t0 + i dt`, computed as the simulator does.
    fn time(&self, step: usize) -> f64 {
        self.t0 + step as f64 * self.dt
    }

    fn row(&self, agent: usize, step: usize) -> Row {
        self.rows[agent][step]
    }
}
