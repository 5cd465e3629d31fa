//! The ROS 2 Zenoh session: a peer that connects to the robots' router (rmw_zenoh's
//! nodes connect to `tcp/localhost:7447` by default) or to the endpoints given, with
//! multicast scouting off, as rmw_zenoh's default session configuration has it.
//!
//! Plain TCP carries no authentication: a session may listen on TCP only on the
//! loopback interface; to listen beyond it, give a Zenoh configuration file
//! (`--ros2-zenoh-config`) that secures it (TLS), as rmw_zenoh's own security
//! guide does for the robots.

use crate::AgentError;
use crate::gateway::session::{set, with_endpoints};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use zenoh::Wait as _;

/// rmw_zenoh's router endpoint, where its nodes connect by default.
pub const DEFAULT_ROUTER: &str = "tcp/localhost:7447";

/// Where the ROS 2 session connects and listens.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Ros2Net {
    /// Endpoints to connect to ([`DEFAULT_ROUTER`] when this and `listen` are empty
    /// and no configuration file is given).
    pub connect: Vec<String>,
    /// Endpoints to listen on.
    pub listen: Vec<String>,
    /// A Zenoh JSON5 configuration file, under the endpoints above.
    pub zenoh_config: Option<PathBuf>,
}

impl Default for Ros2Net {
    fn default() -> Self {
        Ros2Net {
            connect: vec![DEFAULT_ROUTER.into()],
            listen: Vec::new(),
            zenoh_config: None,
        }
    }
}

/// Whether a TCP endpoint's address is on the loopback interface (`localhost`,
/// `127.x`, `[::1]`).
fn is_loopback(endpoint: &str) -> bool {
    let Some(addr) = endpoint.strip_prefix("tcp/") else {
        return false;
    };
    let host = match addr.rsplit_once(':') {
        Some((host, _)) => host,
        None => addr,
    };
    let host = host.trim_start_matches('[').trim_end_matches(']');
    host == "localhost"
        || host == "::1"
        || host
            .parse::<std::net::Ipv4Addr>()
            .is_ok_and(|a| a.is_loopback())
}

impl Ros2Net {
    /// Refuses what would listen unauthenticated beyond this machine: a `tcp/`
    /// endpoint not on the loopback interface, without a configuration file.
    pub fn check(&self) -> Result<(), String> {
        if self.zenoh_config.is_some() {
            return Ok(());
        }
        for l in &self.listen {
            if l.starts_with("tcp/") && !is_loopback(l) {
                return Err(format!(
                    "listening on {l} would let anyone who reaches it command the robots: \
                     plain TCP may listen on the loopback interface only (tcp/127.0.0.1:PORT); \
                     give a Zenoh configuration that secures it with TLS (--ros2-zenoh-config)"
                ));
            }
            if !l.starts_with("tcp/") {
                return Err(format!(
                    "{l}: a ROS 2 endpoint given on the command line is tcp/HOST:PORT; \
                     other links need a Zenoh configuration file (--ros2-zenoh-config)"
                ));
            }
        }
        Ok(())
    }

    /// The Zenoh configuration (checked, not opened): nothing listens unless asked
    /// to (a Zenoh default would listen on every address).
    pub fn config(&self) -> Result<zenoh::Config, AgentError> {
        self.check().map_err(AgentError::NetworkSetup)?;
        let listen = if self.listen.is_empty() && self.zenoh_config.is_none() {
            None
        } else {
            Some(self.listen.as_slice())
        };
        let mut config = with_endpoints(
            self.zenoh_config.as_deref(),
            listen.unwrap_or_default(),
            &self.connect,
        )?;
        if listen.is_none() {
            set(&mut config, "listen/endpoints", "[]")?;
        }
        Ok(config)
    }

    /// Opens the session.
    pub fn open(&self) -> Result<zenoh::Session, AgentError> {
        let config = self.config()?;
        zenoh::open(config)
            .wait()
            .map_err(|source| AgentError::Zenoh {
                what: format!(
                    "opening the ROS 2 zenoh session (connect {:?}, listen {:?})",
                    self.connect, self.listen
                ),
                source,
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tcp_listens_on_the_loopback_only_without_a_configuration() {
        let net = |listen: &str| Ros2Net {
            connect: Vec::new(),
            listen: vec![listen.into()],
            zenoh_config: None,
        };
        for ok in ["tcp/127.0.0.1:7447", "tcp/localhost:7447", "tcp/[::1]:7447"] {
            assert_eq!(net(ok).check(), Ok(()), "{ok}");
        }
        for refused in ["tcp/0.0.0.0:7447", "tcp/10.0.0.2:7447", "tcp/[::]:7447"] {
            let e = net(refused).check().unwrap_err();
            assert!(e.contains("anyone who reaches it"), "{refused}: {e}");
        }
        assert!(
            net("udp/127.0.0.1:7447")
                .check()
                .unwrap_err()
                .contains("tcp/HOST:PORT")
        );
        let configured = Ros2Net {
            zenoh_config: Some("z.json5".into()),
            ..net("tls/0.0.0.0:7447")
        };
        assert_eq!(configured.check(), Ok(()));
    }
}
