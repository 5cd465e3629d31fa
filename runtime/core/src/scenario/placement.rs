//! Where each agent runs: the hosts of a scenario (`host = "NAME"` on `[reference]`,
//! `[[vehicles]]` and `[monitor]`) and the edges of the dataflow that cross hosts.
//!
//! A scenario without any `host` key is single-host: every agent on [`DEFAULT_HOST`]
//! ([`Placement::default`]). Placement never changes what is computed: `simulate`
//! ignores it, and only a launcher decides from it which processes run where.

use super::model::{Parent, Scenario};
use formation_lie::LieGroup;
use std::fmt::Write as _;

/// The host of a reference that names none (and so of every agent that names none).
pub const DEFAULT_HOST: &str = "local";

/// One agent of a scenario: the reference, a vehicle (index into
/// [`Scenario::vehicles`]) or the monitor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Agent {
    Reference,
    Vehicle(usize),
    Monitor,
}

impl From<Parent> for Agent {
    fn from(p: Parent) -> Agent {
        match p {
            Parent::Reference => Agent::Reference,
            Parent::Vehicle(j) => Agent::Vehicle(j),
        }
    }
}

/// A stream of states from one agent to another: parent to child, or any agent to
/// the monitor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Edge {
    /// The publisher.
    pub from: Agent,
    /// The subscriber.
    pub to: Agent,
}

/// The host of every agent, as indices into [`Placement::hosts`].
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Placement {
    /// Distinct host names: the reference's first (index 0), then in the order the
    /// vehicles (in file order) and the monitor first name them.
    hosts: Vec<String>,
    /// Per vehicle, in file order; a vehicle past the end is on the reference's host.
    vehicles: Vec<usize>,
    monitor: usize,
    /// Whether the file has at least one `host` key.
    explicit: bool,
}

impl Default for Placement {
    /// Single-host: every agent on [`DEFAULT_HOST`], no `host` key written.
    fn default() -> Self {
        Placement {
            hosts: vec![DEFAULT_HOST.to_owned()],
            vehicles: Vec::new(),
            monitor: 0,
            explicit: false,
        }
    }
}

impl Placement {
    /// An explicit placement: `hosts[0]` is the reference's host, every index is
    /// into `hosts`. `None` if an index is out of range or `hosts` is empty.
    pub(crate) fn explicit(
        hosts: Vec<String>,
        vehicles: Vec<usize>,
        monitor: usize,
    ) -> Option<Self> {
        let n = hosts.len();
        (n > 0 && monitor < n && vehicles.iter().all(|&h| h < n)).then_some(Placement {
            hosts,
            vehicles,
            monitor,
            explicit: true,
        })
    }

    /// The distinct host names, the reference's first.
    pub fn hosts(&self) -> &[String] {
        &self.hosts
    }

    /// Whether the scenario file names any host (even if only one).
    pub fn is_explicit(&self) -> bool {
        self.explicit
    }

    /// Whether the agents are spread over more than one host.
    pub fn is_multi_host(&self) -> bool {
        self.hosts.len() > 1
    }

    /// The index into [`Placement::hosts`] of `agent`'s host.
    pub fn host_index(&self, agent: Agent) -> usize {
        match agent {
            Agent::Reference => 0,
            Agent::Vehicle(k) => self.vehicles.get(k).copied().unwrap_or(0),
            Agent::Monitor => self.monitor,
        }
    }

    /// The name of `agent`'s host.
    pub fn host_of(&self, agent: Agent) -> &str {
        self.hosts
            .get(self.host_index(agent))
            .map_or(DEFAULT_HOST, String::as_str)
    }

    /// The edges whose ends are on different hosts, for vehicles with the given
    /// parents (in file order): parent-to-child edges first (by child), then every
    /// agent (reference, vehicles) not on the monitor's host to the monitor.
    pub fn cross_host_edges(&self, parents: &[Parent]) -> Vec<Edge> {
        let crosses = |e: &Edge| self.host_index(e.from) != self.host_index(e.to);
        let tree = parents.iter().enumerate().map(|(k, &p)| Edge {
            from: p.into(),
            to: Agent::Vehicle(k),
        });
        let to_monitor = std::iter::once(Agent::Reference)
            .chain((0..parents.len()).map(Agent::Vehicle))
            .map(|from| Edge {
                from,
                to: Agent::Monitor,
            });
        tree.chain(to_monitor).filter(crosses).collect()
    }
}

impl<G: LieGroup> Scenario<G> {
    /// The reference, every vehicle in file order, and the monitor.
    pub fn agents(&self) -> impl Iterator<Item = Agent> + '_ {
        std::iter::once(Agent::Reference)
            .chain((0..self.vehicles.len()).map(Agent::Vehicle))
            .chain(std::iter::once(Agent::Monitor))
    }

    /// The agent's id: "reference", "monitor" or the vehicle's id (`?` past the vehicles).
    pub fn agent_id(&self, agent: Agent) -> &str {
        match agent {
            Agent::Reference => super::validate::REFERENCE,
            Agent::Vehicle(k) => self.vehicles.get(k).map_or("?", |v| v.id.as_str()),
            Agent::Monitor => super::supervision::MONITOR,
        }
    }

    /// The name of `agent`'s host.
    pub fn host_of(&self, agent: Agent) -> &str {
        self.placement.host_of(agent)
    }

    /// Whether the agents are spread over more than one host.
    pub fn is_multi_host(&self) -> bool {
        self.placement.is_multi_host()
    }

    /// The edges of the dataflow whose ends are on different hosts.
    pub fn cross_host_edges(&self) -> Vec<Edge> {
        let parents: Vec<Parent> = self.vehicles.iter().map(|v| v.parent).collect();
        self.placement.cross_host_edges(&parents)
    }

    /// One line: `hosts: alpha (reference, v1, monitor), bravo (v2); 2 edges cross
    /// hosts: v1->v2, v2->monitor`.
    pub fn describe_placement(&self) -> String {
        let mut line = String::from("hosts: ");
        for (h, host) in self.placement.hosts().iter().enumerate() {
            let agents: Vec<&str> = self
                .agents()
                .filter(|&a| self.placement.host_index(a) == h)
                .map(|a| self.agent_id(a))
                .collect();
            let sep = if h > 0 { ", " } else { "" };
            let _ = write!(line, "{sep}{host} ({})", agents.join(", "));
        }
        let edges: Vec<String> = self
            .cross_host_edges()
            .iter()
            .map(|e| format!("{}->{}", self.agent_id(e.from), self.agent_id(e.to)))
            .collect();
        let _ = match edges.len() {
            0 => write!(line, "; no edge crosses hosts"),
            1 => write!(line, "; 1 edge crosses hosts: {}", edges.join(", ")),
            n => write!(line, "; {n} edges cross hosts: {}", edges.join(", ")),
        };
        line
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(list: &[&str]) -> Vec<String> {
        list.iter().map(|s| (*s).to_owned()).collect()
    }

    #[test]
    fn the_default_is_everyone_on_the_default_host() {
        let p = Placement::default();
        assert_eq!(p.hosts(), ["local"]);
        assert!(!p.is_explicit() && !p.is_multi_host());
        for a in [
            Agent::Reference,
            Agent::Vehicle(0),
            Agent::Vehicle(99),
            Agent::Monitor,
        ] {
            assert_eq!(p.host_of(a), DEFAULT_HOST);
        }
        let parents = [Parent::Reference, Parent::Vehicle(0), Parent::Vehicle(1)];
        assert!(p.cross_host_edges(&parents).is_empty());
    }

    #[test]
    fn indices_must_name_a_host() {
        assert!(Placement::explicit(Vec::new(), Vec::new(), 0).is_none());
        assert!(Placement::explicit(names(&["a"]), vec![0, 1], 0).is_none());
        assert!(Placement::explicit(names(&["a"]), vec![0], 1).is_none());
        let p = Placement::explicit(names(&["a"]), vec![0], 0);
        assert!(p.is_some_and(|p| p.is_explicit() && !p.is_multi_host()));
    }

    #[test]
    fn edges_cross_where_the_hosts_differ() {
        // reference -> v0 -> {v1, v2}, v2 -> v3; a: reference, v0, v3, monitor; b: v1, v2.
        let parents = [
            Parent::Reference,
            Parent::Vehicle(0),
            Parent::Vehicle(0),
            Parent::Vehicle(2),
        ];
        let Some(p) = Placement::explicit(names(&["a", "b"]), vec![0, 1, 1, 0], 0) else {
            panic!("a valid placement");
        };
        assert!(p.is_multi_host());
        assert_eq!(p.host_of(Agent::Vehicle(2)), "b");
        assert_eq!(p.host_of(Agent::Monitor), "a");
        let edge = |from, to| Edge { from, to };
        assert_eq!(
            p.cross_host_edges(&parents),
            [
                edge(Agent::Vehicle(0), Agent::Vehicle(1)),
                edge(Agent::Vehicle(0), Agent::Vehicle(2)),
                edge(Agent::Vehicle(2), Agent::Vehicle(3)),
                edge(Agent::Vehicle(1), Agent::Monitor),
                edge(Agent::Vehicle(2), Agent::Monitor),
            ]
        );
    }

    #[test]
    fn a_monitor_apart_receives_from_everyone_on_other_hosts() {
        let parents = [Parent::Reference, Parent::Vehicle(0)];
        let Some(p) = Placement::explicit(names(&["a", "m"]), vec![0, 1], 1) else {
            panic!("a valid placement");
        };
        let to_monitor: Vec<Agent> = p
            .cross_host_edges(&parents)
            .into_iter()
            .filter(|e| e.to == Agent::Monitor)
            .map(|e| e.from)
            .collect();
        // v1 shares the monitor's host: its edge to the monitor stays local.
        assert_eq!(to_monitor, [Agent::Reference, Agent::Vehicle(0)]);
    }
}
