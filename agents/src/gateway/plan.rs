//! Which states a host's gateway carries: out, the states of this host's agents that
//! another host needs (a child or the monitor there); in, the states of other hosts'
//! agents that this host needs.

use formation_runtime::RunGroup;
use formation_runtime::scenario::{Agent, Parent, Scenario};

#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Crossings {
    /// Agents of this host whose states go out, in agent order.
    pub outbound: Vec<Parent>,
    /// Agents of other hosts whose states come in, in agent order.
    pub inbound: Vec<Parent>,
}

/// The crossings of host `host` (an index into the scenario's hosts).
pub fn crossings<G: RunGroup>(scenario: &Scenario<G>, host: usize) -> Crossings {
    let p = &scenario.placement;
    let mut c = Crossings::default();
    for e in scenario.cross_host_edges() {
        let from = match e.from {
            Agent::Reference => Parent::Reference,
            Agent::Vehicle(k) => Parent::Vehicle(k),
            Agent::Monitor => continue,
        };
        if p.host_index(e.from) == host && !c.outbound.contains(&from) {
            c.outbound.push(from);
        }
        if p.host_index(e.to) == host && !c.inbound.contains(&from) {
            c.inbound.push(from);
        }
    }
    let order = |a: &Parent| match a {
        Parent::Reference => 0,
        Parent::Vehicle(k) => k + 1,
    };
    c.outbound.sort_by_key(order);
    c.inbound.sort_by_key(order);
    c
}
