//! The run's events for `/formation/events`: every fault of the report's
//! `supervision` record, every restart, an aborted run, and per vehicle its stalls
//! and rejected samples. Faults carry their time (the step they landed at, or their
//! planned time); stalls, rejections, an abort and a crash the record has no time of
//! are counted in the report without a time, and are shown at the end of the run.

use super::McapError;
use crate::Report;
use formation_core::scenario::Scenario;
use formation_lie::LieGroup;
use serde::Deserialize;

/// How serious an event is (foxglove.Log's levels).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    Info,
    Warning,
    Error,
    Fatal,
}

impl Level {
    /// The `foxglove.Log` level.
    pub fn foxglove(self) -> foxglove::messages::log::Level {
        use foxglove::messages::log::Level as L;
        match self {
            Level::Info => L::Info,
            Level::Warning => L::Warning,
            Level::Error => L::Error,
            Level::Fatal => L::Fatal,
        }
    }
}

/// One event: when (scenario time), how serious, which agent, what.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    pub t: f64,
    pub level: Level,
    /// The agent it is about (`launcher` for the run as a whole).
    pub name: String,
    pub message: String,
}

/// The supervision record as the report holds it (the fields events need).
#[derive(Debug, Deserialize)]
struct Supervision {
    #[serde(default)]
    faults: Vec<Fault>,
    #[serde(default)]
    aborted: Option<String>,
}

#[derive(Debug, Deserialize)]
struct Fault {
    kind: String,
    agent: String,
    #[serde(default)]
    at: Option<f64>,
    #[serde(default)]
    step: Option<u64>,
    #[serde(default)]
    pid: u32,
    #[serde(default)]
    detected_after_ms: Option<f64>,
    #[serde(default)]
    recovered_after_ms: Option<f64>,
    outcome: String,
}

/// The events of a run of `scenario` that `report` describes, in time order (events
/// of the same time in the order of the record).
pub fn events<G: LieGroup>(
    scenario: &Scenario<G>,
    report: &Report,
) -> Result<Vec<Event>, McapError> {
    let t_end = scenario.time(scenario.steps_total);
    let at_step = |step: u64| scenario.time(step.min(scenario.steps_total));
    let mut out = Vec::new();
    if let Some(value) = &report.supervision {
        let record =
            Supervision::deserialize(value).map_err(|e| McapError::Supervision(e.to_string()))?;
        for f in &record.faults {
            let (t, untimed) = match (f.step, f.at) {
                (Some(step), _) => (at_step(step), false),
                (None, Some(at)) => (at.clamp(scenario.t0, t_end), false),
                (None, None) => (t_end, true),
            };
            let level = match (f.kind.as_str(), f.outcome.as_str()) {
                (_, "aborted") => Level::Fatal,
                ("crash", _) => Level::Error,
                _ => Level::Warning,
            };
            out.push(Event {
                t,
                level,
                name: f.agent.clone(),
                message: fault_message(f, untimed),
            });
            if f.outcome == "restarted" {
                let recovered = f.recovered_after_ms.map_or(String::new(), |ms| {
                    format!(" (publishing again after {ms:.1} ms)")
                });
                out.push(Event {
                    t,
                    level: Level::Info,
                    name: f.agent.clone(),
                    message: format!("restart {}: a new process took over{recovered}", f.agent),
                });
            }
        }
        if let Some(why) = &record.aborted {
            out.push(Event {
                t: t_end,
                level: Level::Fatal,
                name: "launcher".to_string(),
                message: format!("run aborted: {why}"),
            });
        }
    }
    for v in &report.vehicles {
        if v.stalls > 0 {
            out.push(Event {
                t: t_end,
                level: Level::Warning,
                name: v.id.clone(),
                message: format!(
                    "stall {}: {} stall(s), {} s stalled in all (when is not recorded)",
                    v.id, v.stalls, v.stall_s
                ),
            });
        }
        if v.rejected > 0 {
            out.push(Event {
                t: t_end,
                level: Level::Warning,
                name: v.id.clone(),
                message: format!(
                    "rejected {}: {} sample(s) from it rejected by receivers (when is not recorded)",
                    v.id, v.rejected
                ),
            });
        }
    }
    // Stable: same-time events keep the record's order.
    out.sort_by(|a, b| a.t.total_cmp(&b.t));
    Ok(out)
}

/// `KIND AGENT[ at t = AT][ (step S)][, pid P]: OUTCOME[, detected in X ms][, publishing
/// again after Y ms]`, as `formation launch` prints it.
fn fault_message(f: &Fault, untimed: bool) -> String {
    let mut m = format!("{} {}", f.kind, f.agent);
    if let Some(at) = f.at {
        m += &format!(" at t = {at}");
    }
    if let Some(step) = f.step {
        m += &format!(" (step {step})");
    }
    if f.pid != 0 {
        m += &format!(", pid {}", f.pid);
    }
    m += &format!(": {}", f.outcome);
    if let Some(ms) = f.detected_after_ms {
        m += &format!(", detected in {ms:.1} ms");
    }
    if let Some(ms) = f.recovered_after_ms {
        m += &format!(", publishing again after {ms:.1} ms");
    }
    if untimed {
        m += " (its time is not recorded: shown at the end of the run)";
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use formation_lie::Se2;

    fn scenario() -> Scenario<Se2> {
        formation_core::scenario::load(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../scenarios/paper-example-3.toml"
        )))
        .expect("scenario")
    }

    #[test]
    fn faults_restarts_stalls_and_rejections_become_events_in_time_order() {
        let s = scenario();
        let trajectory = formation_core::sim::simulate(&s);
        let mut report = Report::evaluate(&s, &trajectory, "deterministic");
        report.vehicles[1].stalls = 2;
        report.vehicles[1].stall_s = 0.25;
        report.vehicles[0].rejected = 1;
        report.supervision = Some(serde_json::json!({
            "on_crash": "restart",
            "max_restarts": 5,
            "faults": [
                {"kind": "crash", "agent": "v3", "phase": "running", "pid": 7,
                 "injected": false, "outcome": "restarted"},
                {"kind": "kill", "agent": "v2", "phase": "running", "at": 2.0, "step": 200,
                 "pid": 42, "injected": true, "detected_after_ms": 0.3,
                 "recovered_after_ms": 12.0, "outcome": "restarted"},
            ],
            "agents": [],
        }));
        let e = events(&s, &report).expect("events");
        let said: Vec<(f64, Level, &str, &str)> = e
            .iter()
            .map(|e| (e.t, e.level, e.name.as_str(), e.message.as_str()))
            .collect();
        let end = s.time(s.steps_total);
        assert_eq!(
            said,
            [
                (
                    s.time(200),
                    Level::Warning,
                    "v2",
                    "kill v2 at t = 2 (step 200), pid 42: restarted, detected in 0.3 ms, \
                     publishing again after 12.0 ms"
                ),
                (
                    s.time(200),
                    Level::Info,
                    "v2",
                    "restart v2: a new process took over (publishing again after 12.0 ms)"
                ),
                (
                    end,
                    Level::Error,
                    "v3",
                    "crash v3, pid 7: restarted (its time is not recorded: shown at the end \
                     of the run)"
                ),
                (
                    end,
                    Level::Info,
                    "v3",
                    "restart v3: a new process took over"
                ),
                (
                    end,
                    Level::Warning,
                    "v1",
                    "rejected v1: 1 sample(s) from it rejected by receivers (when is not \
                     recorded)"
                ),
                (
                    end,
                    Level::Warning,
                    "v2",
                    "stall v2: 2 stall(s), 0.25 s stalled in all (when is not recorded)"
                ),
            ]
        );
    }

    #[test]
    fn a_run_without_supervision_has_no_events() {
        let s = scenario();
        let report = Report::evaluate(&s, &formation_core::sim::simulate(&s), "simulate");
        assert_eq!(events(&s, &report).expect("events"), []);
    }
}
