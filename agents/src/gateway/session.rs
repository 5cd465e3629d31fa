//! Opening a Zenoh session of a multi-host run (the gateways' and the launchers').
//!
//! Peer mode; multicast scouting off unless a configuration file says otherwise, so
//! that a run reaches exactly the endpoints it is given; the flags' endpoints override
//! the file's. Peers learn of each other by gossip through the endpoints they connect
//! to, and connect directly (since Zenoh 1.9 peers do not relay for other peers).
//! Secured ([`Security::Tls`]): mutual TLS and the run's access rules
//! ([`super::access`]) override whatever the file says of them, and every endpoint
//! must be `tls/`.

use super::security::Security;
use formation_runtime::transport::RunKeys;

use crate::AgentError;

/// The environment variable through which Zenoh sizes its runtimes (RON syntax).
pub const RUNTIME_ENV: &str = "ZENOH_RUNTIME";

/// What every `formation` process gives Zenoh when [`RUNTIME_ENV`] is unset: one
/// receive worker instead of two. A process of a run holds one link per other host,
/// and with two workers each message woke both, by turns (two threads per received
/// message on two cores; `bench latency`, row formation-zenoh, in BENCHMARKS.md).
pub const RUNTIME_DEFAULT: &str = "(rx: (worker_threads: 1))";
use std::path::Path;
use zenoh::Wait as _;

/// Where a session listens and what it connects to, and how it is secured.
#[derive(Debug, Clone)]
pub struct SessionSpec<'a> {
    pub listen: &'a [String],
    pub connect: &'a [String],
    /// A Zenoh JSON5 configuration (routers, timeouts, anything this build of Zenoh
    /// offers: TCP and TLS).
    pub config_file: Option<&'a Path>,
    pub security: &'a Security,
    /// The run and its hosts, whose access rules a secured session enforces (`None`:
    /// a session of no run, such as a benchmark's).
    pub run: Option<(&'a RunKeys, &'a [String])>,
}

/// A configuration file's (refused if it is not one), or a peer's with multicast
/// scouting off; then the endpoints given, over the file's.
pub(crate) fn with_endpoints(
    config_file: Option<&Path>,
    listen: &[String],
    connect: &[String],
) -> Result<zenoh::Config, AgentError> {
    let mut config = match config_file {
        Some(path) => zenoh::Config::from_file(path).map_err(|source| AgentError::Zenoh {
            what: format!("{}: not a Zenoh configuration", path.display()),
            source,
        })?,
        None => {
            let mut c = zenoh::Config::default();
            set(&mut c, "mode", "\"peer\"")?;
            set(&mut c, "scouting/multicast/enabled", "false")?;
            c
        }
    };
    let list = |v: &[String]| serde_json::to_string(v).unwrap_or_else(|_| "[]".into());
    if !listen.is_empty() {
        set(&mut config, "listen/endpoints", &list(listen))?;
    }
    if !connect.is_empty() {
        set(&mut config, "connect/endpoints", &list(connect))?;
    }
    Ok(config)
}

/// The Zenoh configuration of `spec` (checked, not opened).
pub fn config(spec: &SessionSpec) -> Result<zenoh::Config, AgentError> {
    let mut config = with_endpoints(spec.config_file, spec.listen, spec.connect)?;
    spec.security.default_listen(&mut config)?;
    spec.security.check_endpoints(&config)?;
    spec.security.apply(&mut config)?;
    if let (Security::Tls(_), Some((keys, hosts))) = (spec.security, spec.run) {
        let rules = super::access::rules(keys, hosts).to_string();
        set(&mut config, "access_control", &rules)?;
    }
    Ok(config)
}

pub(crate) fn set(config: &mut zenoh::Config, key: &str, value: &str) -> Result<(), AgentError> {
    config
        .insert_json5(key, value)
        .map_err(|e| AgentError::NetworkSetup(format!("zenoh configuration {key}: {e}")))
}

/// Opens the session.
pub fn open(spec: &SessionSpec) -> Result<zenoh::Session, AgentError> {
    let config = config(spec)?;
    zenoh::open(config)
        .wait()
        .map_err(|source| AgentError::Zenoh {
            what: format!(
                "opening a zenoh session (listen {:?}, connect {:?})",
                spec.listen, spec.connect
            ),
            source,
        })
}
