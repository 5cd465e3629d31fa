//! `formation launch SCENARIO --host NAME ...`: joins the run's other hosts, then
//! runs this host's agents and its gateway under this launcher's supervisor.

use super::control::{Control, JoinError};
use super::messages::{GatewayEndpoints, HostEntry, HostRecord};
use crate::exit::BadInput;
use crate::launch::faults::CliFaults;
use crate::launch::plan::LaunchPlan;
use crate::launch::records::{AgentRecord, SupervisionRecord};
use crate::launch::spawn::AgentSpec;
use crate::tls::check::check_host_files;
use crate::tls::files;
use formation_agents::Role;
use formation_agents::gateway::GatewayStats;
use formation_agents::gateway::security::{Security, TlsFiles};
use formation_agents::gateway::session::{SessionSpec, open};
use formation_runtime::RunGroup;
use formation_runtime::record::bounded_read::{bounds, read_bytes};
use formation_runtime::record::check_finite;
use formation_runtime::scenario::{GATEWAY_PREFIX, Scenario};
use formation_runtime::transport::{RunKeys, content_hash};
use std::path::Path;
use std::time::Duration;

/// How long a host waits for the monitor's host's verdict once its agents are done,
/// and the monitor's host for the others to read it.
pub const VERDICT_TIMEOUT: Duration = Duration::from_secs(30);

/// This machine's part of a multi-host run.
pub struct HostRun {
    pub host: String,
    host_index: usize,
    pub net_run: String,
    pub control: Control,
    listen: Vec<String>,
    connect: Vec<String>,
    /// Where this host's gateway will listen (ports picked at join).
    gateway_listen: Vec<String>,
    /// Where the other hosts' gateways listen, as they said at join.
    other_gateways: Vec<String>,
    zenoh_config: Option<std::path::PathBuf>,
    security: Security,
    /// Every host's command-line faults, in host order (this one's included).
    pub cli_faults: Vec<CliFaults>,
}

/// Joins the run as host `host`: checks the name, opens the control plane, waits for
/// every host of the scenario, and measures their clocks.
pub fn join<G: RunGroup>(
    plan: &LaunchPlan,
    s: &Scenario<G>,
    text: &str,
    host: &str,
) -> anyhow::Result<HostRun> {
    let file = plan.scenario.display();
    let Some(host_index) = s.placement.hosts().iter().position(|h| h == host) else {
        return Err(BadInput(format!(
            "--host {host}: {file} has no such host (its hosts: {})",
            s.placement.hosts().join(", ")
        ))
        .into());
    };
    let net_run = plan.net.run.clone().unwrap_or_else(|| s.name.clone());
    let keys = RunKeys::new(&net_run).map_err(|e| {
        BadInput(format!(
            "run name {net_run:?} (--run, or the scenario's name): {e}"
        ))
    })?;
    if !(plan.net.join_timeout.is_finite() && plan.net.join_timeout > 0.0) {
        return Err(BadInput(format!(
            "--join-timeout must be a positive number of seconds, got {}",
            plan.net.join_timeout
        ))
        .into());
    }
    if let Some(path) = &plan.net.zenoh_config {
        if !path.is_file() {
            return Err(
                BadInput(format!("--zenoh-config {}: no such file", path.display())).into(),
            );
        }
    }
    let security = security_of(plan, host)?;
    let hosts = s.placement.hosts().to_vec();
    let spec = SessionSpec {
        listen: &plan.net.listen,
        connect: &plan.net.connect,
        config_file: plan.net.zenoh_config.as_deref(),
        security: &security,
        run: Some((&keys, &hosts)),
    };
    // A configuration that Zenoh refuses is the user's (exit 2), a session that
    // cannot open is the machine's (exit 3).
    formation_agents::gateway::session::config(&spec).map_err(|e| BadInput(e.to_string()))?;
    let session = open(&spec)?;
    let hash = content_hash(text.as_bytes());
    let monitor_host = s.host_of(formation_runtime::scenario::Agent::Monitor);
    let mut control = Control::open(
        session,
        keys.clone(),
        host,
        s.placement.hosts().to_vec(),
        monitor_host,
        hash,
    )
    .map_err(join_error)?;
    eprintln!(
        "formation: host {host} of run {net_run}: waiting for {} to join",
        s.placement.hosts().join(", ")
    );
    control
        .await_hosts(hash, Duration::from_secs_f64(plan.net.join_timeout))
        .map_err(join_error)?;
    control.measure_clocks();
    // Every host learns every host's command-line faults (`--kill v3@2` on any host
    // kills v3 wherever it lives).
    let own = plan.faults.clone();
    own.parse(s)?;
    control.offer_faults(&own);
    // The gateway listens beside each of the launcher's endpoints (a host that only
    // connects lets Zenoh choose, on every address).
    let beside: Vec<String> = plan.net.listen.iter().map(|e| with_port(e, 0)).collect();
    let gateway_listen = gateway_ports(&beside);
    control.offer_endpoints(&announced(&gateway_listen));
    let mut cli_faults = Vec::new();
    let mut other_gateways = Vec::new();
    for h in s.placement.hosts() {
        if h == host {
            cli_faults.push(own.clone());
            continue;
        }
        let theirs = control
            .fetch_faults(h, Duration::from_secs(10))
            .ok_or_else(|| anyhow::anyhow!("host {h} did not say which faults it was given"))?;
        cli_faults.push(theirs);
        let gateway = control
            .fetch_endpoints(h, Duration::from_secs(10))
            .ok_or_else(|| anyhow::anyhow!("host {h} did not say where its gateway listens"))?;
        other_gateways.extend(reachable_gateways(&gateway, &plan.net.connect));
    }
    Ok(HostRun {
        cli_faults,
        host: host.to_owned(),
        host_index,
        net_run,
        control,
        listen: plan.net.listen.clone(),
        connect: plan.net.connect.clone(),
        gateway_listen,
        other_gateways,
        zenoh_config: plan.net.zenoh_config.clone(),
        security,
    })
}

/// How this host's sessions are secured: mutual TLS with the files given (checked
/// here: exit 2 for a wrong one), or plain TCP when `--insecure` says so; neither is
/// refused, since a host that listens must say who may join.
fn security_of(plan: &LaunchPlan, host: &str) -> anyhow::Result<Security> {
    let tls = &plan.net.tls;
    if plan.net.insecure {
        return Ok(Security::Insecure);
    }
    if !tls.given() {
        return Err(BadInput(format!(
            "--host {host}: a host of a multi-host run needs --tls DIR (the certificates \
             of `formation certs`: mutual TLS, and each host may speak only for its own \
             agents) or --insecure (plain TCP: anyone who reaches a port can read, forge \
             and steer the run)"
        ))
        .into());
    }
    let from_dir = tls.dir.as_deref().map(|d| files::of_host(d, host));
    let pick =
        |own: &Option<std::path::PathBuf>, of_dir: Option<std::path::PathBuf>, flag: &str| {
            own.clone()
                .or(of_dir)
                .ok_or_else(|| BadInput(format!("--tls-{flag} is needed without --tls DIR")))
        };
    let files = TlsFiles {
        ca: pick(&tls.ca, from_dir.as_ref().map(|f| f.ca.clone()), "ca")?,
        cert: pick(&tls.cert, from_dir.as_ref().map(|f| f.cert.clone()), "cert")?,
        key: pick(&tls.key, from_dir.as_ref().map(|f| f.key.clone()), "key")?,
    };
    Ok(Security::Tls(check_host_files(&files, host)?))
}

fn join_error(e: JoinError) -> anyhow::Error {
    match e {
        JoinError::OtherScenario { .. } | JoinError::Duplicate(_) => BadInput(e.to_string()).into(),
        other => anyhow::Error::new(other),
    }
}

impl HostRun {
    /// Whether agent `id` (reference, monitor, a vehicle) lives on this host.
    pub fn hosts_agent<G: RunGroup>(&self, s: &Scenario<G>, id: &str) -> bool {
        s.agents()
            .find(|&a| s.agent_id(a) == id)
            .is_some_and(|a| s.placement.host_index(a) == self.host_index)
    }

    pub fn gateway_id(&self) -> String {
        format!("{GATEWAY_PREFIX}{}", self.host)
    }

    pub fn gateway_spec(&self) -> AgentSpec {
        AgentSpec {
            id: self.gateway_id(),
            role: Role::Gateway,
            parent: None,
            misbehave: None,
            startup_delay_ms: 0,
        }
    }

    /// What the gateway is told: it listens where the launcher does (on the ports
    /// picked at join) and connects to the launcher, to what the launcher connects
    /// to, and to every other host's gateway that said where it listens.
    pub fn gateway_net(&self) -> formation_agents::NetConfig {
        let listen = self.gateway_listen.clone();
        let mut connect: Vec<String> = self.listen.iter().map(|e| reachable(e)).collect();
        connect.extend(self.connect.iter().cloned());
        connect.extend(self.other_gateways.iter().cloned());
        formation_agents::NetConfig {
            host: self.host.clone(),
            run: self.net_run.clone(),
            connect,
            listen,
            zenoh_config: self.zenoh_config.clone(),
            security: self.security.clone(),
            clock_offsets: self
                .control
                .clocks
                .iter()
                .map(|c| (c.host.clone(), c.clock_offset_ns))
                .collect(),
        }
    }

    pub fn close(self) {
        self.control.close();
    }

    /// What this host offers the monitor's host: its supervision record and what its
    /// gateway carried and refused.
    pub fn record_to_offer(&self, record: &SupervisionRecord, dir: &Path) -> HostRecord {
        HostRecord {
            host: self.host.clone(),
            supervision: record.clone(),
            gateway: gateway_stats(dir),
            control_refused: self.control.seen().refused,
        }
    }

    /// The monitor's host: the report's `hosts` (each host, its agents, its clock
    /// against the reference's host's, its supervision record) and the other hosts'
    /// per-agent records.
    pub fn hosts_report<G: RunGroup>(
        &self,
        s: &Scenario<G>,
        own: &SupervisionRecord,
        dir: &Path,
        others: &[(String, Option<HostRecord>)],
    ) -> anyhow::Result<(serde_json::Value, Vec<AgentRecord>)> {
        let own_gateway = gateway_stats(dir);
        let offset = |h: &str| {
            self.control
                .clocks
                .iter()
                .find(|c| c.host == h)
                .map(|c| (c.clock_offset_ns, c.round_trip_ns))
        };
        let reference = s.placement.hosts()[0].as_str();
        let to_reference = offset(reference).map_or(0, |(o, _)| o);
        let mut remote_agents = Vec::new();
        let mut hosts = Vec::new();
        for (i, name) in s.placement.hosts().iter().enumerate() {
            let mut agents: Vec<String> = s
                .agents()
                .filter(|&a| s.placement.host_index(a) == i)
                .map(|a| s.agent_id(a).to_owned())
                .collect();
            agents.push(format!("{GATEWAY_PREFIX}{name}"));
            let (clock_offset_ns, round_trip_ns) = if *name == self.host {
                (-to_reference, 0)
            } else {
                let (o, rtt) = offset(name).unwrap_or((0, 0));
                (o - to_reference, rtt)
            };
            let (supervision, gateway, control_refused) = if *name == self.host {
                (
                    Some(own),
                    own_gateway.as_ref(),
                    Some(self.control.seen().refused),
                )
            } else {
                let offered = others
                    .iter()
                    .find(|(h, _)| h == name)
                    .and_then(|(_, r)| r.as_ref());
                if let Some(r) = offered {
                    remote_agents.extend(r.supervision.agents.iter().cloned());
                }
                (
                    offered.map(|r| &r.supervision),
                    offered.and_then(|r| r.gateway.as_ref()),
                    offered.map(|r| r.control_refused),
                )
            };
            hosts.push(HostEntry {
                name,
                agents,
                clock_offset_ns,
                round_trip_ns,
                gateway,
                control_refused,
                supervision,
            });
        }
        // As JSON a number that is not finite would be null: refused before.
        check_finite(&hosts, "report.hosts")?;
        Ok((serde_json::to_value(hosts)?, remote_agents))
    }
}

/// What this host's gateway wrote at its exit (`None` if it wrote nothing readable).
fn gateway_stats(dir: &Path) -> Option<GatewayStats> {
    let path = dir.join(formation_agents::gateway::STATS_FILE);
    read_bytes(&path, &bounds::SMALL_RECORD)
        .ok()
        .and_then(|b| serde_json::from_slice(&b).ok())
}

/// `tcp/10.0.0.2:7447` with another port (`tcp/10.0.0.2:0`: any free one).
fn with_port(endpoint: &str, port: u16) -> String {
    let (locator, rest) = endpoint
        .split_once('#')
        .map_or((endpoint, None), |(l, r)| (l, Some(r)));
    let base = match locator.rsplit_once(':') {
        Some((addr, p)) if p.parse::<u16>().is_ok() => format!("{addr}:{port}"),
        _ => locator.to_owned(),
    };
    match rest {
        Some(r) => format!("{base}#{r}"),
        None => base,
    }
}

/// `endpoints` with each port 0 replaced by a port that was free on its address
/// a moment ago (bound and released here, so that the other hosts can be told it
/// before the gateway listens on it; drawn from below the ephemeral range, so that
/// no outgoing connection takes it meanwhile: [`super::ports`]). An endpoint whose address does not resolve
/// or bind here keeps port 0: the gateway then picks its port, and the other hosts
/// learn it by gossip only.
fn gateway_ports(endpoints: &[String]) -> Vec<String> {
    endpoints
        .iter()
        .map(|e| match socket_address(e) {
            Some((address, 0)) => super::ports::free_ports_on(&address, 1)
                .map_or_else(|_| e.clone(), |ports| with_port(e, ports[0])),
            _ => e.clone(),
        })
        .collect()
}

/// The endpoints of `listen` that another host could connect to: those with a port
/// (not 0). One on every address (`0.0.0.0`, `[::]`) is offered as it is: the other
/// host puts in the address it reaches this one by ([`reachable_gateways`]).
fn announced(listen: &[String]) -> GatewayEndpoints {
    let endpoints = listen
        .iter()
        .filter(|e| socket_address(e).is_some_and(|(_, port)| port != 0))
        .cloned()
        .collect();
    GatewayEndpoints { endpoints }
}

/// Where this host's gateway may reach another host's, from what that host offered
/// and this host's own `connect` endpoints: an endpoint on a given address as it is;
/// one on every address (`0.0.0.0`, `[::]`) at the address of each endpoint this host
/// connects to (one of them is that host's when this host joined through it; a
/// connection to another is retried in the background, unanswered). With no
/// `connect` endpoint such an endpoint is left out: the other host connects here.
fn reachable_gateways(offered: &GatewayEndpoints, connect: &[String]) -> Vec<String> {
    let unspecified = |a: &str| {
        a.parse::<std::net::IpAddr>()
            .is_ok_and(|ip| ip.is_unspecified())
    };
    let mut reachable = Vec::new();
    for e in &offered.endpoints {
        let Some((address, port)) = socket_address(e) else {
            continue;
        };
        if !unspecified(&address) {
            reachable.push(e.clone());
            continue;
        }
        let protocol = e.split_once('/').map_or("", |(p, _)| p);
        for c in connect {
            if let Some((theirs, _)) = socket_address(c).filter(|(a, _)| !unspecified(a)) {
                let host = if theirs.contains(':') {
                    format!("[{theirs}]")
                } else {
                    theirs
                };
                let endpoint = format!("{protocol}/{host}:{port}");
                if !reachable.contains(&endpoint) {
                    reachable.push(endpoint);
                }
            }
        }
    }
    reachable
}

/// The address (brackets removed) and port of an endpoint `proto/address:port[#...]`.
fn socket_address(endpoint: &str) -> Option<(String, u16)> {
    let locator = endpoint.split_once('#').map_or(endpoint, |(l, _)| l);
    let (_, address) = locator.split_once('/')?;
    let (host, port) = address.rsplit_once(':')?;
    let host = host
        .strip_prefix('[')
        .and_then(|h| h.strip_suffix(']'))
        .unwrap_or(host);
    Some((host.to_owned(), port.parse().ok()?))
}

/// Where a local process reaches a listening endpoint: an unspecified address
/// (0.0.0.0, [::]) through loopback.
fn reachable(endpoint: &str) -> String {
    endpoint
        .replacen("/0.0.0.0:", "/127.0.0.1:", 1)
        .replacen("/[::]:", "/[::1]:", 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_gateway_listens_beside_its_launcher_and_reaches_it() {
        assert_eq!(with_port("tcp/10.0.0.2:7447", 0), "tcp/10.0.0.2:0");
        assert_eq!(with_port("tcp/[::1]:7447", 0), "tcp/[::1]:0");
        assert_eq!(with_port("tcp/h:7447#iface=eth0", 0), "tcp/h:0#iface=eth0");
        assert_eq!(reachable("tcp/0.0.0.0:7447"), "tcp/127.0.0.1:7447");
        assert_eq!(reachable("tcp/10.0.0.2:7447"), "tcp/10.0.0.2:7447");
    }

    #[test]
    fn the_gateways_ports_are_picked_at_join_and_offered_where_the_others_reach_them() {
        let picked = gateway_ports(&[
            "tcp/127.0.0.1:0".into(),
            "tcp/no.such.host.invalid:0".into(),
        ]);
        let (address, port) = socket_address(&picked[0]).unwrap();
        assert_eq!(address, "127.0.0.1");
        assert_ne!(port, 0, "{picked:?}");
        // The port was free a moment ago, and is again.
        std::net::TcpListener::bind(("127.0.0.1", port)).unwrap();
        assert_eq!(picked[1], "tcp/no.such.host.invalid:0");
        let listen = [
            "tls/10.0.0.1:4000".to_string(),
            "tls/[::]:4001".into(),
            "tls/0.0.0.0:4002".into(),
            "tls/[fd00::1]:4003#iface=eth0".into(),
            "tls/10.0.0.1:0".into(),
            "tls/gw.example:4004".into(),
        ];
        let offered = announced(&listen);
        assert_eq!(
            offered.endpoints,
            [
                "tls/10.0.0.1:4000",
                "tls/[::]:4001",
                "tls/0.0.0.0:4002",
                "tls/[fd00::1]:4003#iface=eth0",
                "tls/gw.example:4004"
            ]
        );
        // Where a host that joined through 10.0.0.9 (and [fd00::9]) reaches them.
        let connect = ["tls/10.0.0.9:7447".to_string(), "tls/[fd00::9]:7447".into()];
        assert_eq!(
            reachable_gateways(&offered, &connect),
            [
                "tls/10.0.0.1:4000",
                "tls/10.0.0.9:4001",
                "tls/[fd00::9]:4001",
                "tls/10.0.0.9:4002",
                "tls/[fd00::9]:4002",
                "tls/[fd00::1]:4003#iface=eth0",
                "tls/gw.example:4004"
            ]
        );
        // A host that only listens leaves the unspecified ones out: the others connect.
        assert_eq!(
            reachable_gateways(&offered, &[]),
            [
                "tls/10.0.0.1:4000",
                "tls/[fd00::1]:4003#iface=eth0",
                "tls/gw.example:4004"
            ]
        );
        assert_eq!(socket_address("tcp/[::1]:7447"), Some(("::1".into(), 7447)));
        assert_eq!(socket_address("tcp/h"), None);
    }
}
