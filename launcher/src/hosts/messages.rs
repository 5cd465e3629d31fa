//! The typed messages of the hosts' control plane besides its liveliness tokens:
//! what one host serves the others as JSON on a Zenoh queryable. The faults given on
//! a host's command line are [`CliFaults`](crate::launch::faults::CliFaults)
//! (`faults/<host>`); at the end of a run each host offers the monitor's host its
//! [`HostRecord`] (`record/<host>`), which becomes the host's [`HostEntry`] in
//! `report.json`; where its gateway listens is [`GatewayEndpoints`]
//! (`endpoints/<host>`).

use crate::launch::records::SupervisionRecord;
use formation_agents::gateway::GatewayStats;
use serde::{Deserialize, Serialize};

/// Where a host's gateway listens, as the other hosts' gateways may reach it: the
/// launcher picks the gateway's ports before the gateway starts and offers them at
/// join (`endpoints/<host>`), so that every other host's gateway can connect to it
/// by configuration, and Zenoh makes that link again whenever it closes. A link
/// learnt by gossip alone may not come back (a one-second cut once left two
/// gateways without a path for the rest of the run).
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct GatewayEndpoints {
    /// Its endpoints with their ports (one on every address, `0.0.0.0` or `[::]`,
    /// is reached at the address the other host joined through).
    pub endpoints: Vec<String>,
}

/// What a host offers the monitor's host once its agents are done: its supervision
/// record and what its gateway carried and refused (`None`: it wrote nothing).
#[derive(Debug, Serialize, Deserialize)]
pub struct HostRecord {
    pub host: String,
    pub supervision: SupervisionRecord,
    pub gateway: Option<GatewayStats>,
    /// Control-plane tokens this host's launcher refused (`Seen::refused`).
    pub control_refused: u64,
}

/// One host in the report's `hosts`: its agents, its clock against the reference's
/// host's, and its record (`None` for a host that offered none).
#[derive(Debug, Serialize)]
pub struct HostEntry<'a> {
    pub name: &'a str,
    /// Its agents and its gateway, in agent order.
    pub agents: Vec<String>,
    pub clock_offset_ns: i64,
    pub round_trip_ns: u64,
    pub gateway: Option<&'a GatewayStats>,
    /// Control-plane tokens the host's launcher refused (`None`: it offered no record).
    pub control_refused: Option<u64>,
    pub supervision: Option<&'a SupervisionRecord>,
}
