//! `agents.json`: every process of the run with its pid, so that outside tools can
//! find (and kill) a given agent.

use super::spawn::AgentSpec;
use anyhow::Context;
use serde::Serialize;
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
    let tmp = path.with_extension("json.tmp");
    std::fs::write(&tmp, serde_json::to_string_pretty(&entries)?)
        .and_then(|()| std::fs::rename(&tmp, path))
        .with_context(|| format!("cannot write {}", path.display()))
}
