//! Services whose creator died in the middle of creating them.
//!
//! iceoryx2 0.10 creates a service in this order: the creator's service tag (a file in its
//! node's folder), the service's static config file with mode 0600 ("being created"), its
//! contents and then mode 0400 ("created"), the resources, the dynamic config. A process
//! killed between the second and the third step leaves a static config that stays 0600:
//! every later open waits for the creation to finish and fails with `HangsInCreation`, and
//! iceoryx2's dead-node cleanup does not remove it (it reads a 0600 config as "no service"
//! and only drops the dead creator's tag). A restarted agent could then never open that
//! service again.
//!
//! Such a file is recognised without guessing at times: a service being created by a living
//! process always has that process's service tag beside a living node (the tag is made
//! first), so a 0600 static config that no living node holds a tag for belongs to a dead
//! creator and is removed. Nothing else of the service exists yet (resources and the dynamic
//! config come later, and iceoryx2's own cleanup handles a creator killed after them).

use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};

use iceoryx2::config::Config;
use iceoryx2::prelude::SemanticString;

/// Mode of a static config that is still being written (iceoryx2-cal's `INIT_PERMISSIONS`).
const BEING_CREATED: u32 = 0o600;

/// What [`remove_half_created`] found and did.
#[derive(Debug, Default)]
pub(crate) struct HalfCreated {
    /// Static config files of dead creators that were removed.
    pub removed: Vec<PathBuf>,
    /// Files that could not be inspected or removed, with the reason.
    pub failed: Vec<(PathBuf, std::io::Error)>,
}

/// Removes the static config of every service of this namespace that is being created but
/// whose creator is not alive. `live_nodes` lists the ids of the nodes whose processes are
/// alive (or not known dead); it is called after the service files were looked at, so that a creator that
/// started in between (its node made before its file) is among them.
pub(crate) fn remove_half_created<E>(
    config: &Config,
    live_nodes: impl FnOnce() -> Result<Vec<u128>, E>,
) -> Result<HalfCreated, E> {
    let mut out = HalfCreated::default();
    let prefix = text(config.global.prefix.as_bytes());
    let suffix = text(
        config
            .global
            .service
            .static_config_storage_suffix
            .as_bytes(),
    );
    let tag_suffix = text(config.global.node.service_tag_suffix.as_bytes());
    let service_dir = PathBuf::from(text(config.global.service_dir().as_bytes()));
    let node_dir = PathBuf::from(text(config.global.node_dir().as_bytes()));
    let Ok(entries) = std::fs::read_dir(&service_dir) else {
        return Ok(out); // no service was ever created in this namespace
    };
    let mut candidates = Vec::new();
    for entry in entries.filter_map(Result::ok) {
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some(hash) = name
            .strip_prefix(prefix.as_str())
            .and_then(|rest| rest.strip_suffix(suffix.as_str()))
        else {
            continue;
        };
        let path = entry.path();
        match std::fs::symlink_metadata(&path) {
            Ok(meta) if meta.is_file() && meta.permissions().mode() & 0o777 == BEING_CREATED => {}
            Ok(_) => continue,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => continue,
            Err(e) => {
                out.failed.push((path, e));
                continue;
            }
        }
        candidates.push((path, format!("{prefix}{hash}{tag_suffix}")));
    }
    if candidates.is_empty() {
        return Ok(out);
    }
    let live = live_nodes()?;
    for (path, tag) in candidates {
        if held_by_a_living_node(&node_dir, &live, &tag) {
            continue; // its creator is still at work
        }
        match std::fs::remove_file(&path) {
            Ok(()) => out.removed.push(path),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => out.failed.push((path, e)),
        }
    }
    Ok(out)
}

fn held_by_a_living_node(node_dir: &Path, live_nodes: &[u128], tag: &str) -> bool {
    live_nodes
        .iter()
        .any(|id| node_dir.join(id.to_string()).join(tag).exists())
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}
