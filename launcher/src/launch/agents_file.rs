//! `agents.json`: every process of the run with its pid, so that outside tools can
//! find (and kill) a given agent.

use super::spawn::AgentSpec;
use formation_runtime::record::write_atomic;
use serde::Serialize;
use std::io::Write;
use std::path::Path;

#[derive(Serialize)]
struct Entry<'a> {
    id: &'a str,
    role: formation_agents::Role,
    pid: u32,
    parent: Option<&'a str>,
}

/// Writes the file atomically (temp file + rename), so readers never see half of it.
pub fn write(path: &Path, agents: &[(AgentSpec, u32)]) -> anyhow::Result<()> {
    let entries: Vec<Entry> = agents
        .iter()
        .map(|(a, pid)| Entry {
            id: &a.id,
            role: a.role,
            pid: *pid,
            parent: a.parent.as_deref(),
        })
        .collect();
    let text = serde_json::to_string_pretty(&entries)?;
    Ok(write_atomic(path, |w| w.write_all(text.as_bytes()))?)
}
