//! How the sessions of a multi-host run are secured: mutual TLS, where every host
//! holds a certificate of the run's CA whose common name is its name, and access
//! rules that let each host speak only under its own name ([`super::access`]); or,
//! when asked for (`--insecure`), plain TCP, where anyone who reaches a port can read,
//! forge and steer the run.

use crate::AgentError;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// A host's TLS files: the run's CA certificate, and the host's certificate and
/// private key (PEM).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct TlsFiles {
    pub ca: PathBuf,
    pub cert: PathBuf,
    pub key: PathBuf,
}

/// The security of a run's sessions.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub enum Security {
    /// Mutual TLS with these files, and the access rules of the run's placement.
    Tls(TlsFiles),
    /// Plain TCP: no authentication, no encryption, no access rules.
    Insecure,
}

impl Security {
    /// The transport every endpoint must use.
    pub fn protocol(&self) -> &'static str {
        match self {
            Security::Tls(_) => "tls",
            Security::Insecure => "tcp",
        }
    }

    /// Sets Zenoh's TLS link configuration (certificates for both directions, the
    /// peer's certificate required, the server's name checked).
    pub fn apply(&self, config: &mut zenoh::Config) -> Result<(), AgentError> {
        let Security::Tls(files) = self else {
            return Ok(());
        };
        let path = |p: &PathBuf| serde_json::to_string(&p.to_string_lossy()).unwrap_or_default();
        let (ca, cert, key) = (path(&files.ca), path(&files.cert), path(&files.key));
        for (k, v) in [
            ("transport/link/tls/root_ca_certificate", ca.as_str()),
            ("transport/link/tls/listen_certificate", cert.as_str()),
            ("transport/link/tls/listen_private_key", key.as_str()),
            ("transport/link/tls/connect_certificate", cert.as_str()),
            ("transport/link/tls/connect_private_key", key.as_str()),
            ("transport/link/tls/enable_mtls", "true"),
            ("transport/link/tls/verify_name_on_connect", "true"),
        ] {
            super::session::set(config, k, v)?;
        }
        Ok(())
    }

    /// A peer that is given nothing to listen on listens on every interface, on a
    /// port of the system's choice (Zenoh's default, `tcp/[::]:0`), so that peers it
    /// learns of can reach it: over TLS, on the same terms.
    pub fn default_listen(&self, config: &mut zenoh::Config) -> Result<(), AgentError> {
        if *self == Security::Insecure {
            return Ok(());
        }
        let endpoints = endpoints(config, "listen/endpoints");
        if !endpoints.is_empty() && endpoints.iter().all(|e| e == "tcp/[::]:0") {
            super::session::set(config, "listen/endpoints", "[\"tls/[::]:0\"]")?;
        }
        Ok(())
    }

    /// Checks that every endpoint of `config` uses this security's transport: a
    /// `tcp/` endpoint of a TLS run would be open to anyone, a `tls/` one of an
    /// insecure run has no certificate, and any other transport is not built.
    pub fn check_endpoints(&self, config: &zenoh::Config) -> Result<(), AgentError> {
        let want = self.protocol();
        for which in ["listen/endpoints", "connect/endpoints"] {
            for e in endpoints(config, which) {
                let protocol = e.split_once('/').map_or("", |(p, _)| p);
                if protocol == want {
                    continue;
                }
                let why = match (self, protocol) {
                    (Security::Tls(_), "tcp") => {
                        "a plain TCP endpoint: anyone who reaches it could read, forge and \
                         steer the run; use tls/ endpoints, or --insecure on a network you trust"
                            .to_string()
                    }
                    (Security::Insecure, "tls") => {
                        "a TLS endpoint needs certificates: give --tls DIR (see `formation \
                         certs`) instead of --insecure"
                            .to_string()
                    }
                    _ => format!(
                        "this build of formation speaks tcp/ and tls/ only (not {protocol:?})"
                    ),
                };
                return Err(AgentError::NetworkSetup(format!("{which} {e}: {why}")));
            }
        }
        Ok(())
    }
}

/// The endpoints of `config` under `which`: a list, or a list per mode, of which the
/// session's mode's (peer unless the configuration says otherwise).
fn endpoints(config: &zenoh::Config, which: &str) -> Vec<String> {
    let read = |key: &str| -> serde_json::Value {
        let json = config.get_json(key).unwrap_or_default();
        serde_json::from_str(&json).unwrap_or_default()
    };
    let value = read(which);
    let mode = read("mode");
    let value = match &value {
        serde_json::Value::Object(per_mode) => per_mode
            .get(mode.as_str().unwrap_or("peer"))
            .cloned()
            .unwrap_or_default(),
        _ => value,
    };
    let mut out = Vec::new();
    strings(&value, &mut out);
    out
}

/// Every string in `value` (a list of endpoints).
fn strings(value: &serde_json::Value, out: &mut Vec<String>) {
    match value {
        serde_json::Value::String(s) => out.push(s.clone()),
        serde_json::Value::Array(a) => a.iter().for_each(|v| strings(v, out)),
        _ => {}
    }
}
