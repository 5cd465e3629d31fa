//! Per-edge ages from report.json, grouped by the child's depth, and summed along
//! each root-to-vehicle path.

use formation_runtime::lie::Se2;
use formation_runtime::record::EdgeLatency;
use formation_runtime::scenario::{Parent, Scenario};
use serde::Serialize;

/// One edge (parent -> child) of the tree, with the child's depth.
#[derive(Debug, Clone, Serialize)]
pub struct Edge {
    pub parent: String,
    pub child: String,
    pub depth: usize,
    pub samples: u64,
    pub p50_ns: u64,
    pub p99_ns: u64,
    pub max_ns: u64,
    pub deadline_misses: u64,
    /// Across hosts: the parent's host.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub parent_host: Option<String>,
    /// Across hosts: the child's host.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub child_host: Option<String>,
    /// An edge between hosts: the clock offset (the parent's host's CLOCK_REALTIME
    /// minus the child's, as the launchers measured it) by which the child's gateway
    /// corrected the parent's send stamps. On one machine the true offset is 0, so
    /// the edge's ages are off by exactly this much.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub clock_offset_ns: Option<i64>,
}

impl Edge {
    /// Whether parent and child are on different hosts.
    pub fn crosses_hosts(&self) -> bool {
        matches!((&self.parent_host, &self.child_host), (Some(a), Some(b)) if a != b)
    }
}

/// The edges into the vehicles at one depth.
#[derive(Debug, Clone, Serialize)]
pub struct Level {
    pub depth: usize,
    pub edges: usize,
    /// Median over the level's edges of their p50.
    pub edge_p50_ns: u64,
    /// Worst p99 of the level's edges.
    pub edge_p99_ns: u64,
    /// Worst max of the level's edges.
    pub edge_max_ns: u64,
    pub deadline_misses: u64,
    /// Worst over the level's vehicles of the sum of edge p50s from the reference.
    pub path_p50_ns: u64,
    /// The same with edge p99s (percentiles do not add: a conservative figure).
    pub path_p99_ns: u64,
}

/// Matches report edges to the scenario's vehicles (by child id).
pub fn edges(scenario: &Scenario<Se2>, reported: &[EdgeLatency]) -> anyhow::Result<Vec<Edge>> {
    scenario
        .vehicles
        .iter()
        .map(|v| {
            let e = reported
                .iter()
                .find(|e| e.child == v.id)
                .ok_or_else(|| anyhow::anyhow!("report.json has no edge into {}", v.id))?;
            Ok(Edge {
                parent: e.parent.clone(),
                child: e.child.clone(),
                depth: v.depth,
                samples: e.samples,
                p50_ns: e.p50_ns,
                p99_ns: e.p99_ns,
                max_ns: e.max_ns,
                deadline_misses: e.deadline_misses,
                parent_host: None,
                child_host: None,
                clock_offset_ns: None,
            })
        })
        .collect()
}

/// `edges[k]` must be the edge into vehicle k (as [`edges`] gives them).
pub fn levels(scenario: &Scenario<Se2>, edges: &[Edge]) -> Vec<Level> {
    // Path sums, parents first.
    let mut path = vec![(0u64, 0u64); edges.len()];
    for &k in &scenario.order {
        let above = match scenario.vehicles[k].parent {
            Parent::Reference => (0, 0),
            Parent::Vehicle(j) => path[j],
        };
        path[k] = (above.0 + edges[k].p50_ns, above.1 + edges[k].p99_ns);
    }
    (1..=scenario.depth())
        .map(|depth| {
            let at: Vec<usize> = (0..edges.len())
                .filter(|&k| edges[k].depth == depth)
                .collect();
            let mut p50s: Vec<u64> = at.iter().map(|&k| edges[k].p50_ns).collect();
            p50s.sort_unstable();
            let worst = |f: &dyn Fn(usize) -> u64| at.iter().map(|&k| f(k)).max().unwrap_or(0);
            Level {
                depth,
                edges: at.len(),
                edge_p50_ns: p50s.get(p50s.len() / 2).copied().unwrap_or(0),
                edge_p99_ns: worst(&|k| edges[k].p99_ns),
                edge_max_ns: worst(&|k| edges[k].max_ns),
                deadline_misses: at.iter().map(|&k| edges[k].deadline_misses).sum(),
                path_p50_ns: worst(&|k| path[k].0),
                path_p99_ns: worst(&|k| path[k].1),
            }
        })
        .collect()
}
