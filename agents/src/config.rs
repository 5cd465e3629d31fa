//! What one agent process is told by the launcher: one [`AgentConfig`], encoded on
//! the agent's command line by [`AgentConfig::encode`] and read back by
//! [`AgentConfig::decode`], the only two places it is written and read.

use crate::AgentError;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// The kinds of process of a run (in files and on command lines: `reference`,
/// `vehicle`, `monitor`, `gateway`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    /// Publishes the reference trajectory (the root of the tree, eq. 7).
    Reference,
    /// One vehicle: subscribes to its parent, evaluates its law, publishes its state.
    Vehicle,
    /// Subscribes to every agent, records the run and writes the report.
    Monitor,
    /// Carries the edges that cross hosts: one per host of a multi-host run.
    Gateway,
}

impl Role {
    pub fn name(self) -> &'static str {
        match self {
            Role::Reference => "reference",
            Role::Vehicle => "vehicle",
            Role::Monitor => "monitor",
            Role::Gateway => "gateway",
        }
    }
}

impl std::fmt::Display for Role {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Role {
    type Err = String;

    fn from_str(s: &str) -> Result<Role, String> {
        [Role::Reference, Role::Vehicle, Role::Monitor, Role::Gateway]
            .into_iter()
            .find(|r| r.name() == s)
            .ok_or_else(|| format!("{s:?} is not a role (reference, vehicle, monitor, gateway)"))
    }
}

/// Deterministic dataflow, or paced by CLOCK_MONOTONIC (in run.json as
/// `"deterministic"` or `"realtime"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    Deterministic,
    Realtime,
}

impl Mode {
    pub fn name(self) -> &'static str {
        match self {
            Mode::Deterministic => "deterministic",
            Mode::Realtime => "realtime",
        }
    }
}

/// Everything one agent process is told by the launcher.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AgentConfig {
    pub role: Role,
    /// Vehicle id ("reference" and "monitor" for those roles).
    pub id: String,
    /// The run's iceoryx2 namespace id.
    pub run: String,
    /// The validated scenario file (the launcher's copy in the output folder).
    pub scenario: PathBuf,
    /// The launcher's run plan of that file (`scenario::write_plan`), read instead of
    /// parsing the file when given.
    pub plan: Option<PathBuf>,
    pub mode: Mode,
    /// Realtime: scenario seconds per wall-clock second.
    pub speed: f64,
    /// The run's output folder (the monitor writes there).
    pub out: PathBuf,
    /// The launcher's pid: the agent exits when its parent process is gone.
    pub launcher_pid: u32,
    /// A restart: continue after the last state in this agent's journal.
    pub resume: bool,
    /// Test only: publish one malformed sample (see [`Misbehave`]).
    pub misbehave: Option<Misbehave>,
    /// Reference, deterministic mode: publish only up to the step the launcher
    /// allows (`allow <step>`), so that injected faults land at a chosen step.
    pub gated: bool,
    /// Test only: how long to sleep before connecting (a slow start-up).
    pub startup_delay: std::time::Duration,
    /// Subscriber slots of each observer service this agent publishes (`launch
    /// --observers`, the same in every process of the run; 0: none).
    pub observers: usize,
    /// A multi-host run: this agent's host and, for the gateway, how to reach the others.
    pub net: Option<NetConfig>,
    /// Realtime reference and vehicles: run the loop under `SCHED_FIFO` at this
    /// priority (`launch --rt-priority`; see [`crate::scheduling`]).
    pub rt_priority: Option<u8>,
}

/// What an agent of a multi-host run knows of the network.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NetConfig {
    /// This agent's host (as named in the scenario).
    pub host: String,
    /// The run's name on the network (`--run`, default the scenario's name).
    pub run: String,
    /// Gateway: Zenoh endpoints to connect to (the host's launcher).
    pub connect: Vec<String>,
    /// Gateway: Zenoh endpoints to listen on (where the other hosts' peers reach it).
    pub listen: Vec<String>,
    /// Gateway: a Zenoh JSON5 configuration file, under the endpoints above.
    pub zenoh_config: Option<PathBuf>,
    /// Gateway: mutual TLS with the host's files, or plain TCP (`--insecure`).
    pub security: crate::gateway::security::Security,
    /// Realtime: CLOCK_REALTIME of each other host minus this host's (ns), as the
    /// launchers measured at join; cross-host send stamps are corrected by it.
    pub clock_offsets: Vec<(String, i64)>,
}

impl AgentConfig {
    /// The configuration of agent `id` in role `role` of run `run` on `scenario`,
    /// writing into `out`, with this process as its launcher and every option at its
    /// default: no run plan, speed 1, a first start (no resume), no misbehaviour, no
    /// gate, no start-up delay, no observers, one host, no realtime priority.
    pub fn new(
        role: Role,
        id: impl Into<String>,
        run: impl Into<String>,
        scenario: impl Into<PathBuf>,
        mode: Mode,
        out: impl Into<PathBuf>,
    ) -> AgentConfig {
        AgentConfig {
            role,
            id: id.into(),
            run: run.into(),
            scenario: scenario.into(),
            plan: None,
            mode,
            speed: 1.0,
            out: out.into(),
            launcher_pid: std::process::id(),
            resume: false,
            misbehave: None,
            gated: false,
            startup_delay: std::time::Duration::ZERO,
            observers: 0,
            net: None,
            rt_priority: None,
        }
    }

    /// The configuration as the one argument of `formation agent --config` (JSON;
    /// floats in their shortest round-trip form, so they read back bit for bit).
    pub fn encode(&self) -> String {
        serde_json::to_string(self).expect("an agent configuration is always JSON")
    }

    /// The configuration [`AgentConfig::encode`] wrote.
    pub fn decode(text: &str) -> Result<AgentConfig, AgentError> {
        serde_json::from_str(text)
            .map_err(|e| AgentError::Config(format!("not an agent configuration: {e}")))
    }

    /// Where every agent of the run journals its states.
    pub fn journal_dir(&self) -> PathBuf {
        self.out.join("journal")
    }
}

/// A deliberately malformed sample that a test vehicle publishes at `step`, to prove
/// that receivers reject it (tests/bad_samples.rs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Misbehave {
    pub kind: BadSample,
    pub step: u64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum BadSample {
    /// x = NaN.
    NonFinite,
    /// cos = 2: not a rotation.
    NotRigid,
    /// A wrong layout word.
    WrongLayout,
    /// After step s, the state of step s - 5 again.
    Backwards,
}

impl BadSample {
    /// Every kind, with its name in `--misbehave ID=KIND@STEP`.
    pub const NAMED: [(BadSample, &'static str); 4] = [
        (BadSample::NonFinite, "nan"),
        (BadSample::NotRigid, "non-rigid"),
        (BadSample::WrongLayout, "layout"),
        (BadSample::Backwards, "backwards"),
    ];
}

impl std::fmt::Display for Misbehave {
    /// `KIND@STEP`, as [`Misbehave::from_str`](std::str::FromStr) reads it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let name = BadSample::NAMED
            .iter()
            .find(|(k, _)| *k == self.kind)
            .map_or("?", |(_, name)| name);
        write!(f, "{name}@{}", self.step)
    }
}

impl std::str::FromStr for Misbehave {
    type Err = String;

    /// `KIND@STEP`, KIND one of `nan`, `non-rigid`, `layout`, `backwards`.
    fn from_str(s: &str) -> Result<Misbehave, String> {
        let (kind, step) = s.split_once('@').ok_or("expected KIND@STEP")?;
        let kind = BadSample::NAMED
            .iter()
            .find(|(_, name)| *name == kind)
            .map(|(k, _)| *k)
            .ok_or_else(|| {
                format!("unknown bad sample {kind:?} (nan, non-rigid, layout, backwards)")
            })?;
        let step = step.parse().map_err(|e| format!("step {step:?}: {e}"))?;
        Ok(Misbehave { kind, step })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config() -> AgentConfig {
        AgentConfig {
            role: Role::Gateway,
            id: "gateway-alpha".into(),
            run: "r1".into(),
            scenario: "/out/scenario.toml".into(),
            plan: Some("/out/plan.json".into()),
            mode: Mode::Realtime,
            speed: 0.1 + 0.2,
            out: "/out".into(),
            launcher_pid: 42,
            resume: true,
            misbehave: Some(Misbehave {
                kind: BadSample::Backwards,
                step: 7,
            }),
            gated: false,
            startup_delay: std::time::Duration::from_millis(1500),
            observers: 2,
            net: Some(NetConfig {
                host: "alpha".into(),
                run: "deploy".into(),
                connect: vec!["tcp/127.0.0.1:7447".into()],
                listen: vec![],
                zenoh_config: None,
                security: crate::gateway::security::Security::Tls(
                    crate::gateway::security::TlsFiles {
                        ca: "/certs/ca.pem".into(),
                        cert: "/certs/alpha.pem".into(),
                        key: "/certs/alpha.key".into(),
                    },
                ),
                clock_offsets: vec![("bravo".into(), -12)],
            }),
            rt_priority: Some(5),
        }
    }

    #[test]
    fn a_configuration_reads_back_as_it_was_written() {
        let c = config();
        let back = AgentConfig::decode(&c.encode()).expect("decodes");
        assert_eq!(back, c);
        assert_eq!(back.speed.to_bits(), (0.1f64 + 0.2).to_bits());
        let err = AgentConfig::decode("{\"role\": \"pilot\"}")
            .unwrap_err()
            .to_string();
        assert!(err.contains("not an agent configuration"), "{err}");
    }

    #[test]
    fn misbehaviours_parse_by_name_and_step() {
        for (kind, name) in BadSample::NAMED {
            assert_eq!(format!("{name}@3").parse(), Ok(Misbehave { kind, step: 3 }));
        }
        assert!(
            "nan"
                .parse::<Misbehave>()
                .unwrap_err()
                .contains("KIND@STEP")
        );
        assert!(
            "inf@3"
                .parse::<Misbehave>()
                .unwrap_err()
                .contains("unknown bad sample")
        );
        assert!("nan@x".parse::<Misbehave>().unwrap_err().contains("step"));
    }
}
