//! What a launch is asked to do, as plain data: the command line builds a
//! [`LaunchPlan`] and hands it to the engine ([`super::engine`]); nothing under
//! `launch/` or `hosts/` knows the command line.

use super::faults::CliFaults;
use formation_agents::{Misbehave, Mode};
use std::fmt;
use std::path::PathBuf;
use std::str::FromStr;

/// One launch: the scenario, where its outputs go, how it runs, what is done to it.
#[derive(Debug, Clone, PartialEq)]
pub struct LaunchPlan {
    /// The scenario file.
    pub scenario: PathBuf,
    /// The output folder (`None`: a fresh folder under runs/).
    pub out: Option<PathBuf>,
    pub mode: Mode,
    /// Realtime: scenario seconds per wall-clock second (positive, finite).
    pub speed: f64,
    /// The faults given for this launch, as given (every host plans every host's).
    pub faults: CliFaults,
    /// Test only: what chosen agents do wrong on purpose.
    pub quirks: Vec<Quirk>,
    /// The multi-host settings (all empty for a launch of every host here).
    pub net: NetPlan,
    /// Also write run.mcap once the monitor's outputs are there.
    pub mcap: bool,
    /// Observer slots per agent.
    pub observers: usize,
    /// Realtime: the `SCHED_FIFO` priority of the reference's and the vehicles' loops.
    pub rt_priority: Option<u8>,
    /// Realtime runs with ROS 2 robots: where their session connects, and whether
    /// the robots' first poses become the vehicles' initial poses.
    pub robots: RobotsPlan,
}

/// The ROS 2 part of a [`LaunchPlan`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RobotsPlan {
    pub net: formation_agents::ros2::Ros2Net,
    pub take_poses: bool,
}

/// The multi-host part of a [`LaunchPlan`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct NetPlan {
    /// Run only this host's agents (one such launch per machine).
    pub host: Option<String>,
    /// Zenoh endpoints to listen on.
    pub listen: Vec<String>,
    /// Zenoh endpoints of other hosts to connect to.
    pub connect: Vec<String>,
    /// A Zenoh JSON5 configuration, under the endpoints above.
    pub zenoh_config: Option<PathBuf>,
    /// Where this host's TLS files are.
    pub tls: TlsPlan,
    /// Plain TCP, asked for.
    pub insecure: bool,
    /// The run's name on the network (default: the scenario's name).
    pub run: Option<String>,
    /// How long to wait for every host to join, in seconds.
    pub join_timeout: f64,
}

impl NetPlan {
    /// Whether any multi-host setting was given (beyond the join timeout).
    pub fn given(&self) -> bool {
        self.host.is_some()
            || !self.listen.is_empty()
            || !self.connect.is_empty()
            || self.zenoh_config.is_some()
            || self.run.is_some()
            || self.tls.given()
            || self.insecure
    }

    /// Whether a setting that only a per-host launch takes was given (`--insecure`
    /// also serves the one-command local run).
    pub fn given_for_a_host(&self) -> bool {
        self.host.is_some()
            || !self.listen.is_empty()
            || !self.connect.is_empty()
            || self.zenoh_config.is_some()
            || self.run.is_some()
            || self.tls.given()
    }
}

/// Where a host's TLS files are: a folder of `formation certs` and any file given
/// on its own (which wins over the folder's).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TlsPlan {
    pub dir: Option<PathBuf>,
    pub ca: Option<PathBuf>,
    pub cert: Option<PathBuf>,
    pub key: Option<PathBuf>,
}

impl TlsPlan {
    pub fn given(&self) -> bool {
        self.dir.is_some() || self.ca.is_some() || self.cert.is_some() || self.key.is_some()
    }
}

/// A test-only misbehaviour of one agent: `ID=slow-start@MS` (any agent sleeps MS
/// before it connects) or `ID=KIND@STEP` (a vehicle publishes one malformed sample,
/// see [`Misbehave`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Quirk {
    pub agent: String,
    pub what: QuirkKind,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum QuirkKind {
    SlowStart { ms: u64 },
    BadSample(Misbehave),
}

impl FromStr for Quirk {
    type Err = String;

    fn from_str(s: &str) -> Result<Quirk, String> {
        let (agent, what) = s
            .split_once('=')
            .ok_or_else(|| format!("{s}: expected ID=KIND@STEP"))?;
        let what = match what.strip_prefix("slow-start@") {
            Some(ms) => QuirkKind::SlowStart {
                ms: ms
                    .parse()
                    .map_err(|_| format!("{s}: {ms:?} is not milliseconds"))?,
            },
            None => QuirkKind::BadSample(what.parse().map_err(|e| format!("{s}: {e}"))?),
        };
        Ok(Quirk {
            agent: agent.to_string(),
            what,
        })
    }
}

impl fmt::Display for Quirk {
    /// The form [`Quirk::from_str`] reads.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.what {
            QuirkKind::SlowStart { ms } => write!(f, "{}=slow-start@{ms}", self.agent),
            QuirkKind::BadSample(m) => write!(f, "{}={m}", self.agent),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use formation_agents::BadSample;

    #[test]
    fn quirks_read_back_from_what_they_write() {
        for text in [
            "v1=slow-start@1500",
            "reference=slow-start@0",
            "v2=nan@5",
            "v3=backwards@900",
        ] {
            let q: Quirk = text.parse().expect(text);
            assert_eq!(q.to_string(), text);
        }
        assert_eq!(
            "v2=layout@7".parse::<Quirk>(),
            Ok(Quirk {
                agent: "v2".into(),
                what: QuirkKind::BadSample(Misbehave {
                    kind: BadSample::WrongLayout,
                    step: 7
                })
            })
        );
        for bad in ["v1", "v1=slow-start@soon", "v1=inf@3", "v1=nan@"] {
            assert!(bad.parse::<Quirk>().is_err(), "{bad}");
        }
    }
}
