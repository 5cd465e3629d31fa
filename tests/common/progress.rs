//! Waiting for a live run to get somewhere, instead of for time: `formation observe
//! --until-step`, a reader of the agents' observer services, ends once the agents it
//! follows have published a step.

use serde_json::Value;
use std::path::Path;
use std::time::{Duration, Instant};

/// The agents of this host's part of the run in `out` that publish states (the
/// reference and the vehicles of its agents.json, waited for).
pub fn publishing_agents(out: &Path, timeout: Duration) -> Vec<String> {
    let began = Instant::now();
    loop {
        let listed = std::fs::read_to_string(out.join("agents.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<Value>(&t).ok());
        if let Some(Value::Array(agents)) = listed {
            return agents
                .iter()
                .filter(|a| a["role"] == "reference" || a["role"] == "vehicle")
                .map(|a| a["id"].as_str().expect("id").to_string())
                .collect();
        }
        assert!(
            began.elapsed() < timeout,
            "no agents.json in {} after {timeout:?}",
            out.display()
        );
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Waits until every publishing agent of this host's part of the run in `out` has
/// published step `step` or a later one (failing after `timeout`).
pub fn await_every_agent_at(out: &Path, step: u64, timeout: Duration) {
    let agents = publishing_agents(out, timeout);
    assert!(!agents.is_empty(), "{}: no agent publishes", out.display());
    let mut args = vec![
        "observe".to_string(),
        out.to_str().expect("a UTF-8 path").to_string(),
        "--until-step".to_string(),
        step.to_string(),
        "--seconds".to_string(),
        timeout.as_secs_f64().to_string(),
    ];
    for a in &agents {
        args.extend(["--agent".to_string(), a.clone()]);
    }
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let r = super::formation(&args);
    assert_eq!(super::code(&r), 0, "{}", super::stderr(&r));
    let rows = super::observe::rows(&super::stdout(&r));
    for a in &agents {
        let newest = rows
            .iter()
            .filter(|((_, id), _)| id == a)
            .map(|((s, _), _)| *s)
            .max();
        assert!(
            newest.is_some_and(|s| s >= step),
            "{a} had not published step {step} within {timeout:?} (newest {newest:?}): {}",
            super::stderr(&r)
        );
    }
}
