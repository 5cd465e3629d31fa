//! What the supervisor did, as it goes into report.json (`supervision`): every fault
//! with a real outcome, and per-agent totals. Another host's record arrives over the
//! network in the same form (`crate::hosts::messages`), hence `Deserialize`.

use formation_runtime::RunGroup;
use formation_runtime::scenario::OnCrash;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;

/// What kind of fault a record is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FaultKind {
    /// SIGKILL sent by the launcher.
    Kill,
    /// SIGSTOP sent by the launcher (SIGCONT after the fault's duration).
    Stop,
    /// A death the launcher did not cause (an agent that failed, or `kill` from outside).
    Crash,
    /// A partition: the host's gateway dropped all traffic for the fault's duration.
    Cut,
    /// A ROS 2 robot's poses stopped coming (older than its `stale_after`): its
    /// vehicle sent it zero twists for the fault's duration.
    #[serde(rename = "plant-stale")]
    PlantStale,
}

impl fmt::Display for FaultKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            FaultKind::Kill => "kill",
            FaultKind::Stop => "stop",
            FaultKind::Crash => "crash",
            FaultKind::Cut => "cut",
            FaultKind::PlantStale => "plant-stale",
        })
    }
}

/// When in the run a fault happened.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Phase {
    /// Before every agent was ready and the start was broadcast.
    StartUp,
    Running,
}

/// Why a planned fault was not applied.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Skip {
    /// The agent was down, waiting for its new process.
    Restarting,
    /// The launcher had already killed this process and not yet seen it die.
    AlreadyKilled,
    /// The agent had finished its run.
    Finished,
    /// The agent was dropped from the tree (reparent policy).
    Lost,
}

/// How a fault ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Signalled; the death (kill) or the SIGCONT (stop) has not come yet. Never left
    /// in a finished record: [`SupervisionRecord::settle`] resolves it.
    Pending,
    Restarted,
    Reparented,
    Aborted,
    /// A stopped agent was continued.
    Continued,
    /// A cut that ended after its duration (the gateway carries traffic again).
    Healed,
    /// A stopped agent died (killed) before its SIGCONT was due.
    DiedWhileStopped,
    Skipped(Skip),
    /// The run ended before the fault took effect.
    RunEnded,
    /// A robot's poses came again (its vehicle commands it again).
    PosesReturned,
    /// A robot's poses had not come again when the run ended.
    StaleToTheEnd,
}

impl fmt::Display for Skip {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Skip::Restarting => "agent was restarting",
            Skip::AlreadyKilled => "agent was already killed",
            Skip::Finished => "agent had finished",
            Skip::Lost => "agent was lost",
        })
    }
}

impl fmt::Display for Outcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Outcome::Pending => f.write_str("pending"),
            Outcome::Restarted => f.write_str("restarted"),
            Outcome::Reparented => f.write_str("reparented"),
            Outcome::Aborted => f.write_str("aborted"),
            Outcome::Continued => f.write_str("continued"),
            Outcome::Healed => f.write_str("healed"),
            Outcome::DiedWhileStopped => f.write_str("died while stopped"),
            Outcome::Skipped(why) => write!(f, "skipped: {why}"),
            Outcome::RunEnded => f.write_str("none: the run ended first"),
            Outcome::PosesReturned => f.write_str("poses returned"),
            Outcome::StaleToTheEnd => f.write_str("stale to the end of the run"),
        }
    }
}

impl Outcome {
    /// Every outcome, each as it is written.
    const ALL: [Outcome; 14] = [
        Outcome::Pending,
        Outcome::Restarted,
        Outcome::Reparented,
        Outcome::Aborted,
        Outcome::Continued,
        Outcome::Healed,
        Outcome::DiedWhileStopped,
        Outcome::Skipped(Skip::Restarting),
        Outcome::Skipped(Skip::AlreadyKilled),
        Outcome::Skipped(Skip::Finished),
        Outcome::Skipped(Skip::Lost),
        Outcome::RunEnded,
        Outcome::PosesReturned,
        Outcome::StaleToTheEnd,
    ];
}

/// An outcome as written in a record (its `Display`).
impl std::str::FromStr for Outcome {
    type Err = String;

    fn from_str(text: &str) -> Result<Outcome, String> {
        Outcome::ALL
            .into_iter()
            .find(|o| o.to_string() == text)
            .ok_or_else(|| format!("unknown fault outcome {text:?}"))
    }
}

impl Serialize for Outcome {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for Outcome {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Outcome, D::Error> {
        let text = String::deserialize(d)?;
        text.parse().map_err(serde::de::Error::custom)
    }
}

/// `on_crash` as a record writes it: the scenario's name of the policy (`"restart"`).
mod on_crash_name {
    use super::*;

    pub fn serialize<S: Serializer>(policy: &OnCrash, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(policy.name())
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<OnCrash, D::Error> {
        let text = String::deserialize(d)?;
        [OnCrash::Restart, OnCrash::Reparent, OnCrash::Abort]
            .into_iter()
            .find(|p| p.name() == text)
            .ok_or_else(|| serde::de::Error::custom(format!("unknown policy {text:?}")))
    }
}

/// One fault: injected by the launcher, or seen (an agent that died on its own or
/// was killed from outside).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FaultRecord {
    pub kind: FaultKind,
    pub agent: String,
    pub phase: Phase,
    /// Scenario time the fault was planned for (none for a crash).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub at: Option<f64>,
    /// The step the agent had published when the signal was sent (deterministic mode).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub step: Option<u64>,
    /// The process signalled (or that died); 0 when the fault was skipped.
    pub pid: u32,
    pub injected: bool,
    /// Signal to the supervisor learning of the death (kills only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub detected_after_ms: Option<f64>,
    /// Signal (or death) to the new process publishing again, on the agents' clock.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub recovered_after_ms: Option<f64>,
    pub outcome: Outcome,
    /// How long it lasted, in seconds (plant-stale only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<f64>,
    /// CLOCK_MONOTONIC ns of the signal (launcher faults) or of the death (crashes:
    /// the dead process's last sign of life, see the supervisor).
    #[serde(skip)]
    pub signalled_ns: Option<u64>,
}

/// Per-agent supervision totals (another host's arrive as JSON, hence Deserialize).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct AgentRecord {
    pub id: String,
    pub restarts: u32,
    /// Death to the new process publishing again, summed over restarts, as the
    /// agents measured it (the launcher's own delays do not count).
    pub downtime_s: f64,
    pub lost: bool,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SupervisionRecord {
    #[serde(with = "on_crash_name")]
    pub on_crash: OnCrash,
    pub max_restarts: u32,
    pub faults: Vec<FaultRecord>,
    pub agents: Vec<AgentRecord>,
    /// Set when the run was aborted.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub aborted: Option<String>,
}

impl SupervisionRecord {
    /// Nothing happened (the run did not get as far as starting).
    pub fn empty<G: RunGroup>(s: &formation_runtime::scenario::Scenario<G>) -> Self {
        SupervisionRecord {
            on_crash: s.supervision.on_crash,
            max_restarts: s.supervision.max_restarts,
            faults: Vec::new(),
            agents: Vec::new(),
            aborted: None,
        }
    }

    /// At the end of a run: a fault still pending never took effect.
    pub fn settle(&mut self) {
        for f in &mut self.faults {
            if f.outcome == Outcome::Pending {
                f.outcome = Outcome::RunEnded;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outcomes_read_as_words() {
        assert_eq!(
            Outcome::Skipped(Skip::Restarting).to_string(),
            "skipped: agent was restarting"
        );
        assert_eq!(
            serde_json::to_string(&Outcome::Restarted).unwrap(),
            "\"restarted\""
        );
        assert_eq!(
            serde_json::to_string(&FaultKind::Crash).unwrap(),
            "\"crash\""
        );
        assert_eq!(
            serde_json::to_string(&Phase::StartUp).unwrap(),
            "\"start-up\""
        );
    }

    /// Another host's record reads back as it was written, every outcome and policy
    /// included, and an unknown word is refused.
    #[test]
    fn a_record_round_trips_through_its_json() {
        for outcome in Outcome::ALL {
            let text = serde_json::to_string(&outcome).unwrap();
            assert_eq!(serde_json::from_str::<Outcome>(&text).unwrap(), outcome);
        }
        assert!(serde_json::from_str::<Outcome>("\"exploded\"").is_err());
        for on_crash in [OnCrash::Restart, OnCrash::Reparent, OnCrash::Abort] {
            let record = SupervisionRecord {
                on_crash,
                max_restarts: 3,
                faults: vec![FaultRecord {
                    kind: FaultKind::Kill,
                    agent: "v2".into(),
                    phase: Phase::Running,
                    at: Some(0.1 + 0.2),
                    step: Some(7),
                    pid: 42,
                    injected: true,
                    detected_after_ms: Some(1.25),
                    recovered_after_ms: None,
                    outcome: Outcome::Skipped(Skip::Lost),
                    duration_s: None,
                    signalled_ns: None,
                }],
                agents: vec![AgentRecord {
                    id: "v2".into(),
                    restarts: 1,
                    downtime_s: 0.3,
                    lost: false,
                }],
                aborted: Some("why".into()),
            };
            let text = serde_json::to_string(&record).unwrap();
            assert!(text.contains(&format!("\"on_crash\":\"{}\"", on_crash.name())));
            let back: SupervisionRecord = serde_json::from_str(&text).unwrap();
            assert_eq!(serde_json::to_string(&back).unwrap(), text);
        }
        let bad = r#"{"on_crash":"explode","max_restarts":0,"faults":[],"agents":[]}"#;
        assert!(serde_json::from_str::<SupervisionRecord>(bad).is_err());
    }
}
