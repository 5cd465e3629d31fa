//! [`AgentSteps`]: one value per agent per step of a run, agent 0 the reference and
//! agent `k + 1` the scenario's vehicle k, on the run's timeline. The recorded run in
//! memory ([`Trajectory`](super::Trajectory), of states) and a run read back from its
//! file (`formation-record`'s table, of rows) are both this matrix.

use super::memory::{MemoryError, try_filled};
use crate::scenario::{REFERENCE, Scenario};
use formation_lie::LieGroup;
use std::ops::{Index, IndexMut};

/// Every agent's value at every step, agent by agent, in one allocation.
#[derive(Debug, Clone, PartialEq)]
pub struct AgentSteps<T> {
    /// Ids in agent order: "reference", then the vehicles in file order.
    pub ids: Vec<String>,
    pub t0: f64,
    pub dt: f64,
    /// Recorded steps per agent (steps_total + 1).
    steps: usize,
    /// Agent `a`'s step `i` at `a * steps + i`.
    cells: Vec<T>,
}

impl<T: Clone> AgentSteps<T> {
    /// The scenario's agents over its steps (0 ..= steps_total), every cell `value`,
    /// or [`MemoryError::OutOfMemory`] naming `what` if the memory cannot be had.
    pub fn try_filled<G: LieGroup>(
        scenario: &Scenario<G>,
        value: T,
        what: &'static str,
    ) -> Result<Self, MemoryError> {
        let ids = agent_ids(scenario);
        let too_large = || MemoryError::OutOfMemory {
            what,
            bytes: u64::MAX,
        };
        let steps = scenario_steps(scenario).ok_or_else(too_large)?;
        let len = ids.len().checked_mul(steps).ok_or_else(too_large)?;
        let cells = try_filled(len, value, what)?;
        Ok(AgentSteps::from_cells(scenario, ids, steps, cells))
    }

    /// [`try_filled`](Self::try_filled) for records known to be small (tests,
    /// benchmarks): like any `Vec`, it aborts the process if the memory cannot be had.
    pub fn filled<G: LieGroup>(scenario: &Scenario<G>, value: T) -> Self {
        let ids = agent_ids(scenario);
        let steps = scenario.steps_total as usize + 1;
        let cells = vec![value; ids.len() * steps];
        AgentSteps::from_cells(scenario, ids, steps, cells)
    }
}

impl<T> AgentSteps<T> {
    /// The matrix of each agent's values, step by step (agent `a` is `ids[a]`), on the
    /// timeline `t0`, `dt`; `None` unless there is one agent per id and every agent
    /// has as many steps.
    pub fn from_agents(ids: Vec<String>, t0: f64, dt: f64, agents: Vec<Vec<T>>) -> Option<Self> {
        let steps = agents.first().map_or(0, Vec::len);
        if agents.len() != ids.len() || agents.iter().any(|a| a.len() != steps) {
            return None;
        }
        Some(AgentSteps {
            ids,
            t0,
            dt,
            steps,
            cells: agents.into_iter().flatten().collect(),
        })
    }

    fn from_cells<G: LieGroup>(
        scenario: &Scenario<G>,
        ids: Vec<String>,
        steps: usize,
        cells: Vec<T>,
    ) -> Self {
        AgentSteps {
            ids,
            t0: scenario.t0,
            dt: scenario.dt,
            steps,
            cells,
        }
    }

    /// Number of recorded steps (steps_total + 1).
    pub fn len(&self) -> usize {
        if self.cells.is_empty() { 0 } else { self.steps }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Time of step `i`, `t0 + i dt`, computed as the simulator does.
    pub fn time(&self, step: usize) -> f64 {
        self.t0 + step as f64 * self.dt
    }

    /// Agent `agent`'s values, step by step.
    pub fn agent(&self, agent: usize) -> &[T] {
        &self.cells[agent * self.steps..(agent + 1) * self.steps]
    }

    /// Agent `agent`'s values, step by step, to fill.
    pub fn agent_mut(&mut self, agent: usize) -> &mut [T] {
        &mut self.cells[agent * self.steps..(agent + 1) * self.steps]
    }

    /// Agent `agent` at step `step`, if the run has them.
    pub fn get(&self, agent: usize, step: usize) -> Option<&T> {
        if step < self.steps {
            self.cells
                .get(agent.checked_mul(self.steps)?.checked_add(step)?)
        } else {
            None
        }
    }

    /// Every agent's values in agent order.
    pub fn agents(&self) -> impl ExactSizeIterator<Item = &[T]> {
        self.cells.chunks_exact(self.steps.max(1))
    }

    /// Every agent's values in agent order, to fill.
    pub fn agents_mut(&mut self) -> impl ExactSizeIterator<Item = &mut [T]> {
        self.cells.chunks_exact_mut(self.steps.max(1))
    }
}

/// `matrix[agent]`: that agent's values, step by step (`matrix[agent][step]`).
impl<T> Index<usize> for AgentSteps<T> {
    type Output = [T];

    fn index(&self, agent: usize) -> &[T] {
        self.agent(agent)
    }
}

impl<T> IndexMut<usize> for AgentSteps<T> {
    fn index_mut(&mut self, agent: usize) -> &mut [T] {
        self.agent_mut(agent)
    }
}

/// The recorded steps of a run of `scenario` (steps_total + 1), if they can be counted
/// in memory.
pub fn scenario_steps<G: LieGroup>(scenario: &Scenario<G>) -> Option<usize> {
    usize::try_from(scenario.steps_total)
        .ok()
        .and_then(|s| s.checked_add(1))
}

/// "reference", then the scenario's vehicles in file order.
fn agent_ids<G: LieGroup>(scenario: &Scenario<G>) -> Vec<String> {
    std::iter::once(REFERENCE.to_string())
        .chain(scenario.vehicles.iter().map(|v| v.id.clone()))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenario() -> Scenario<formation_lie::Se2> {
        let text = include_str!("../../../../scenarios/paper-example-3.toml");
        let mut s =
            crate::scenario::parse(text, std::path::Path::new("example-3.toml")).expect("valid");
        s.steps_total = 3;
        s
    }

    #[test]
    fn each_agent_holds_its_own_steps_in_agent_order() {
        let s = scenario();
        let mut m = AgentSteps::try_filled(&s, 0usize, "a test").expect("small");
        assert_eq!((m.ids.len(), m.len()), (5, 4));
        assert_eq!(m.ids[0], "reference");
        for (a, agent) in m.agents_mut().enumerate() {
            for (i, cell) in agent.iter_mut().enumerate() {
                *cell = 10 * a + i;
            }
        }
        assert_eq!(m[2][3], 23);
        assert_eq!(m.agent(4), [40, 41, 42, 43]);
        assert_eq!(m.get(1, 2), Some(&12));
        assert_eq!((m.get(1, 4), m.get(5, 0)), (None, None));
        assert_eq!(m.agents().len(), 5);
        let filled = AgentSteps::filled(&s, 7u8);
        assert_eq!(
            Some(&filled),
            AgentSteps::try_filled(&s, 7u8, "a test").ok().as_ref()
        );
        let rows = m.agents().map(<[usize]>::to_vec).collect();
        let again = AgentSteps::from_agents(m.ids.clone(), m.t0, m.dt, rows);
        assert_eq!(again.as_ref(), Some(&m));
        let ids = vec!["reference".to_string(), "v1".to_string()];
        assert_eq!(
            AgentSteps::from_agents(ids, 0.0, 0.1, vec![vec![1], vec![]]),
            None
        );
        let none = AgentSteps::<u8>::from_agents(vec![], 0.0, 0.1, vec![]).expect("no agents");
        assert!(none.is_empty() && none.agents().next().is_none());
        assert_eq!(none.get(0, 0), None);
    }
}
