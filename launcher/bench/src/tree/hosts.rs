//! `bench tree --hosts N`: the split tree's edges by host, the cross-host ones apart
//! from the local ones, the hosts' clock offsets, and the single-host launch of the
//! same tree as the baseline.

use formation_runtime::lie::Se2;
use formation_runtime::scenario::{Agent, Scenario};
use serde::Serialize;

use super::{Edge, Tree};
use crate::throughput::launch::Launched;

/// What a split tree adds to its measurement.
#[derive(Debug, Clone, Serialize)]
pub struct TreeAcrossHosts {
    pub hosts: usize,
    /// Vehicles on each host, in the scenario's order of hosts (h0 first).
    pub vehicles_per_host: Vec<usize>,
    /// Tree edges whose parent and child are on different hosts.
    pub cross_host: EdgeGroup,
    /// The other tree edges.
    pub local: EdgeGroup,
    /// Every host's measured clock offsets (on one machine the true offsets are 0).
    pub clocks: Vec<HostClock>,
    /// The same tree launched on one host just before, in the same invocation.
    pub single_host: SingleHost,
}

/// A group of edges of one run.
#[derive(Debug, Clone, Serialize)]
pub struct EdgeGroup {
    pub edges: usize,
    /// edges * (steps + 1).
    pub edge_steps: u64,
    pub deadline_misses: u64,
    pub deadline_miss_rate: f64,
    /// Of the misses, the steps at which the child had no parent sample at all: a
    /// vehicle keeps its parent's newest sample, so these are the steps before the
    /// first one arrived (`steps + 1 - samples` per edge, at most its misses). The
    /// rest came late.
    pub misses_without_sample: u64,
    /// Median over the group's edges of their p50.
    pub median_edge_p50_ns: u64,
    pub worst_edge_p99_ns: u64,
    pub worst_edge_max_ns: u64,
}

impl EdgeGroup {
    fn of<'a>(edges: impl Iterator<Item = &'a Edge>, ticks: u64) -> EdgeGroup {
        let edges: Vec<&Edge> = edges.collect();
        let mut p50s: Vec<u64> = edges.iter().map(|e| e.p50_ns).collect();
        p50s.sort_unstable();
        let misses = edges.iter().map(|e| e.deadline_misses).sum();
        let edge_steps = edges.len() as u64 * ticks;
        EdgeGroup {
            edges: edges.len(),
            edge_steps,
            deadline_misses: misses,
            deadline_miss_rate: misses as f64 / edge_steps.max(1) as f64,
            misses_without_sample: edges
                .iter()
                .map(|e| ticks.saturating_sub(e.samples).min(e.deadline_misses))
                .sum(),
            median_edge_p50_ns: p50s.get(p50s.len() / 2).copied().unwrap_or(0),
            worst_edge_p99_ns: edges.iter().map(|e| e.p99_ns).max().unwrap_or(0),
            worst_edge_max_ns: edges.iter().map(|e| e.max_ns).max().unwrap_or(0),
        }
    }
}

/// One host's view of another's clock (its run.json `clocks`).
#[derive(Debug, Clone, Serialize)]
pub struct HostClock {
    /// The host that measured.
    pub host: String,
    /// The host measured.
    pub from: String,
    /// `from`'s CLOCK_REALTIME minus `host`'s.
    pub clock_offset_ns: i64,
    pub round_trip_ns: u64,
}

/// The single-host baseline's figures.
#[derive(Debug, Clone, Serialize)]
pub struct SingleHost {
    pub startup_s: f64,
    pub wall_s: f64,
    pub missing_states: u64,
    pub deadline_misses: u64,
    pub edge_steps: u64,
    pub deadline_miss_rate: f64,
    /// As [`EdgeGroup::misses_without_sample`].
    pub misses_without_sample: u64,
    pub median_edge_p50_ns: u64,
    pub worst_edge_p99_ns: u64,
    pub worst_edge_max_ns: u64,
    pub cpu_per_process_tick_ns: f64,
}

/// Names each edge's hosts and, between hosts, the clock offset its ages carry.
pub fn mark_edges(s: &Scenario<Se2>, run: &Launched, edges: &mut [Edge]) {
    for (k, e) in edges.iter_mut().enumerate() {
        let parent = s.host_of(s.vehicles[k].parent.into()).to_string();
        let child = s.host_of(Agent::Vehicle(k)).to_string();
        if parent != child {
            e.clock_offset_ns = run
                .hosts
                .iter()
                .find(|h| h.host == child)
                .and_then(|h| h.clocks.iter().find(|c| c.host == parent))
                .map(|c| c.clock_offset_ns);
        }
        e.parent_host = Some(parent);
        e.child_host = Some(child);
    }
}

/// The split run `tree` (edges marked) against its single-host `baseline`.
pub fn summarise(
    s: &Scenario<Se2>,
    run: &Launched,
    tree: &Tree,
    baseline: &Tree,
) -> TreeAcrossHosts {
    let ticks = tree.steps + 1;
    let hosts = s.placement.hosts();
    TreeAcrossHosts {
        hosts: hosts.len(),
        vehicles_per_host: (0..hosts.len())
            .map(|h| {
                (0..s.vehicles.len())
                    .filter(|&k| s.placement.host_index(Agent::Vehicle(k)) == h)
                    .count()
            })
            .collect(),
        cross_host: EdgeGroup::of(tree.edges.iter().filter(|e| e.crosses_hosts()), ticks),
        local: EdgeGroup::of(tree.edges.iter().filter(|e| !e.crosses_hosts()), ticks),
        clocks: run
            .hosts
            .iter()
            .flat_map(|h| {
                h.clocks.iter().map(|c| HostClock {
                    host: h.host.clone(),
                    from: c.host.clone(),
                    clock_offset_ns: c.clock_offset_ns,
                    round_trip_ns: c.round_trip_ns,
                })
            })
            .collect(),
        single_host: SingleHost {
            startup_s: baseline.startup_s,
            wall_s: baseline.wall_s,
            missing_states: baseline.missing_states,
            deadline_misses: baseline.deadline_misses,
            edge_steps: baseline.edge_steps,
            deadline_miss_rate: baseline.deadline_miss_rate,
            misses_without_sample: EdgeGroup::of(baseline.edges.iter(), baseline.steps + 1)
                .misses_without_sample,
            median_edge_p50_ns: baseline.median_edge_p50_ns,
            worst_edge_p99_ns: baseline.worst_edge_p99_ns,
            worst_edge_max_ns: baseline.worst_edge_max_ns,
            cpu_per_process_tick_ns: baseline.cpu_per_process_tick_ns,
        },
    }
}
