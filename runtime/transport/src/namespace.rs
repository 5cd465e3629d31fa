//! Per-run namespace: the iceoryx2 config (prefix + root path) every process of one run shares.

use std::path::{Path as StdPath, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

use iceoryx2::config::Config;
use iceoryx2::node::NodeView;
use iceoryx2::prelude::*;

use super::error::DeadNodeError;
use super::{TransportError, cleanup, half_created, monotonic_ns, unsized_storage};

/// Parent of this user's runs' root paths: `/dev/shm/formation-<euid>` (mode 0700,
/// owned by the user; see [`super::ensure_base_dir`]), so that one user's runs are
/// invisible to and untouchable by the others. A run's iceoryx2 files live in
/// `base_dir()/<run id>/`. On tmpfs: iceoryx2 fsyncs its node and service files,
/// which on a disk-backed /tmp made start-up of 256 agents take 5.8 s instead of 1.6 s.
pub fn base_dir() -> PathBuf {
    PathBuf::from(format!(
        "{SHM_DIR}/formation-{}",
        rustix::process::geteuid().as_raw()
    ))
}

/// Where POSIX shared memory appears on Linux.
pub const SHM_DIR: &str = "/dev/shm";

/// Longest run id. Listener sockets are `base_dir()/<id>/fm<id>_<u128 listener id>.event`,
/// and a Unix socket path must fit 107 bytes: with a 10-digit uid,
/// 29 + 1 + 12 + 1 + 15 + 39 + 6 = 103.
pub const MAX_RUN_ID_LEN: usize = 12;

/// Departed publishers' connections a subscriber keeps until it has read what they
/// left (iceoryx2's `subscriber_expired_connection_buffer`; at least the most samples
/// any of the run's subscribers borrows, [`super::OBSERVER_BORROWS`]).
pub const EXPIRED_CONNECTIONS: usize = 4;
const _: () = assert!(EXPIRED_CONNECTIONS >= super::OBSERVER_BORROWS);

/// Everything one run creates carries its prefix `fm<id>_` (in `/dev/shm`) or lives under its
/// own root path `base_dir()/<id>/`, so parallel runs never interfere and a finished or dead run
/// can be wiped completely. All processes of a run build the namespace from the same id.
#[derive(Debug, Clone)]
pub struct RunNamespace {
    id: String,
    prefix: String,
    root: PathBuf,
    config: Config,
}

impl RunNamespace {
    /// The namespace of run `run_id`: 1 ..= 12 characters of `[a-z0-9]`.
    pub fn new(run_id: &str) -> Result<Self, TransportError> {
        let invalid = |reason| TransportError::InvalidRunId {
            id: run_id.to_string(),
            reason,
        };
        if run_id.is_empty() {
            return Err(invalid("empty"));
        }
        if run_id.len() > MAX_RUN_ID_LEN {
            return Err(invalid("longer than 12 characters"));
        }
        if !run_id
            .bytes()
            .all(|b| b.is_ascii_lowercase() || b.is_ascii_digit())
        {
            return Err(invalid("only [a-z0-9] allowed"));
        }
        let prefix = format!("fm{run_id}_");
        let root = base_dir().join(run_id);
        let root_str = root_path_text(&root);

        // Config::default(), never Config::global_config(): nothing is read from
        // ./config/iceoryx2.toml, ~/.config or /etc.
        let mut config = Config::default();
        config.global.prefix =
            FileName::new(prefix.as_bytes()).map_err(|e| TransportError::InvalidRunId {
                id: run_id.to_string(),
                reason: match e {
                    SemanticStringError::ExceedsMaximumLength => "prefix too long",
                    _ => "prefix is not a valid file name",
                },
            })?;
        let root_path = Path::new(root_str.as_bytes()).map_err(|_| invalid("root path invalid"))?;
        config.global.set_root_path(&root_path);
        // iceoryx2 by default scans every node of the namespace for dead ones whenever a
        // node is created or destroyed and a service is opened: quadratic in the number
        // of processes (1024 agents: a million checks at start-up). A run's supervisor
        // cleans dead nodes explicitly instead (`remove_dead_nodes`).
        config.global.node.cleanup_dead_nodes_on_creation = false;
        config.global.node.cleanup_dead_nodes_on_destruction = false;
        config.global.service.cleanup_dead_nodes_on_open = false;
        // Every subscriber allocates and initialises room for this many departed
        // publishers' connections beside its live ones (3.6 kB each): iceoryx2's default
        // of 128 is 475 kB per subscriber, 0.5 GB for the monitor of 1024 vehicles, all
        // of it zeroed at start-up. A run's service has at most two publishers (one and
        // its restart), so a few suffice.
        config
            .defaults
            .publish_subscribe
            .subscriber_expired_connection_buffer = EXPIRED_CONNECTIONS;

        Ok(RunNamespace {
            id: run_id.to_string(),
            prefix,
            root,
            config,
        })
    }

    /// A namespace with a new unique id: pid, monotonic time and a process-local counter,
    /// each fixed-width base 36 (5 + 5 + 2 characters).
    pub fn fresh() -> Self {
        static COUNTER: AtomicU64 = AtomicU64::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let pid = u64::from(std::process::id());
        let micros = monotonic_ns() / 1_000;
        let id = format!("{}{}{}", base36(pid, 5), base36(micros, 5), base36(n, 2));
        // Always valid: 12 characters of [a-z0-9].
        match RunNamespace::new(&id) {
            Ok(ns) => ns,
            Err(e) => unreachable!("fresh run id {id} rejected: {e}"),
        }
    }

    pub fn id(&self) -> &str {
        &self.id
    }

    /// The file-name prefix of this run's iceoryx2 resources, `fm<id>_`.
    pub fn prefix(&self) -> &str {
        &self.prefix
    }

    /// This run's iceoryx2 root path, `base_dir()/<id>`.
    pub fn root(&self) -> &StdPath {
        &self.root
    }

    /// The root path exactly as this run's iceoryx2 config holds it: `base_dir()/<id>/`
    /// (iceoryx2 appends names to it, so the trailing `/` matters).
    pub fn root_path(&self) -> String {
        root_path_text(&self.root)
    }

    /// The iceoryx2 configuration of this run (defaults + prefix + root path).
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// A node of this run. Signal handling is disabled: SIGINT/SIGTERM keep their default
    /// action (iceoryx2 would otherwise install handlers that swallow them).
    pub fn create_node(&self, name: &str) -> Result<Node<ipc::Service>, TransportError> {
        self.create_node_of::<ipc::Service>(name)
    }

    /// As [`RunNamespace::create_node`], for another iceoryx2 service type (the
    /// thread-safe `ipc_threadsafe::Service`, which shares `ipc`'s shared memory).
    pub fn create_node_of<S: Service>(&self, name: &str) -> Result<Node<S>, TransportError> {
        self.ensure_root()?;
        self.node::<S>(name)
    }

    /// A node of this run for a reader outside it (an observer): as
    /// [`RunNamespace::create_node`], but it never creates the run's folders, so that a
    /// reader of a run that has ended (or not begun) leaves nothing behind.
    pub fn attach_node(&self, name: &str) -> Result<Node<ipc::Service>, TransportError> {
        if !self.root.is_dir() {
            return Err(TransportError::NoRun {
                run: self.id.clone(),
                root: self.root.clone(),
            });
        }
        self.node::<ipc::Service>(name)
    }

    fn node<S: Service>(&self, name: &str) -> Result<Node<S>, TransportError> {
        let node_name = NodeName::new(name).map_err(|e| TransportError::InvalidNodeName {
            name: name.to_string(),
            source: e,
        })?;
        NodeBuilder::new()
            .name(&node_name)
            .config(&self.config)
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .create::<S>()
            .map_err(|e| TransportError::CreateNode {
                node: name.to_string(),
                source: e,
            })
    }

    /// Creates the base folder (0700, checked) and this run's root folder in it
    /// (0700), never leaving either to iceoryx2, which would create them
    /// group-readable. A concurrent wipe may remove the then-empty base folder in
    /// between: once the root exists inside, it cannot.
    pub(crate) fn ensure_root(&self) -> Result<(), TransportError> {
        let mut last = None;
        for _ in 0..5 {
            super::ensure_base_dir()?;
            match rustix::fs::mkdir(&self.root, rustix::fs::Mode::RWXU) {
                Ok(()) | Err(rustix::io::Errno::EXIST) => return Ok(()),
                Err(rustix::io::Errno::NOENT) => last = Some(rustix::io::Errno::NOENT),
                Err(e) => last = Some(e),
            }
        }
        Err(TransportError::UnsafeBase {
            path: self.root.clone(),
            reason: format!(
                "cannot create the run's folder: {}",
                last.map_or_else(|| "unknown error".to_string(), |e| e.to_string())
            ),
        })
    }

    /// Runs iceoryx2's stale-resource cleanup on every dead node of this run (a process that
    /// died without dropping its node), then removes any service a dead process left
    /// half-created. Returns how many nodes and services were cleaned up. Afterwards
    /// publishers and subscribers of living processes see the dead ports disconnected.
    pub fn remove_dead_nodes(&self) -> Result<usize, TransportError> {
        if !self.root.exists() {
            return Ok(0);
        }
        let (mut cleaned, mut failure) = self.remove_dead_node_resources()?;
        // A creator killed inside service creation leaves a service no one can open or
        // create again, which iceoryx2's cleanup above does not remove (see half_created).
        let half = half_created::remove_half_created(&self.config, || self.ids_not_dead())?;
        cleaned += half.removed.len();
        if failure.is_some() && !half.removed.is_empty() {
            // iceoryx2 may fail to take a dead node out of a service it left
            // half-created (an internal error, now and then): with those services
            // gone, its cleanup has nothing left to trip on.
            let (again, still) = self.remove_dead_node_resources()?;
            cleaned += again;
            failure = still;
        }
        if let (None, Some((path, source))) = (&failure, half.failed.into_iter().next()) {
            failure = Some(DeadNodeError::HalfCreated { path, source });
        }
        match failure {
            Some(source) => Err(TransportError::RemoveDeadNodes {
                run: self.id.clone(),
                source,
            }),
            None => Ok(cleaned),
        }
    }

    /// iceoryx2's cleanup of every dead node of the run: how many were cleaned, and the
    /// last failure.
    /// It never waits without end on a dynamic config a dead creator left unsized (see
    /// unsized_storage).
    fn remove_dead_node_resources(&self) -> Result<(usize, Option<DeadNodeError>), TransportError> {
        let (result, emptied) =
            unsized_storage::remove_dead_node_resources_bounded(&self.config, &self.prefix, || {
                self.remove_dead_node_resources_unbounded()
            });
        result.map(|(cleaned, failure)| (cleaned + emptied.len(), failure))
    }

    fn remove_dead_node_resources_unbounded(
        &self,
    ) -> Result<(usize, Option<DeadNodeError>), TransportError> {
        let mut cleaned = 0;
        let mut failure = None;
        Node::<ipc::Service>::list(&self.config, |state| {
            if let NodeState::Dead(view) = state {
                let node = format!("{:?}", view.id());
                match view.blocking_remove_stale_resources(Duration::from_secs(2)) {
                    Ok(()) => cleaned += 1,
                    Err(source) => failure = Some(DeadNodeError::Node { node, source }),
                }
            }
            CallbackProgression::Continue
        })
        .map_err(|e| TransportError::ListNodes {
            run: self.id.clone(),
            source: e,
        })?;
        Ok((cleaned, failure))
    }

    /// The ids of this run's nodes not known to be dead (alive, or of a state this process
    /// cannot tell).
    fn ids_not_dead(&self) -> Result<Vec<u128>, TransportError> {
        let mut ids = Vec::new();
        self.each_node(|state| match state {
            NodeState::Alive(view) => ids.push(view.id().value()),
            NodeState::Inaccessible(id) | NodeState::Undefined(id) => ids.push(id.value()),
            NodeState::Dead(_) => {}
        })?;
        Ok(ids)
    }

    /// Nodes of this run whose process is alive.
    pub fn live_nodes(&self) -> Result<usize, TransportError> {
        if !self.root.exists() {
            return Ok(0);
        }
        let mut alive = 0;
        self.each_node(|state| {
            if matches!(state, NodeState::Alive(_)) {
                alive += 1;
            }
        })?;
        Ok(alive)
    }

    fn each_node(&self, mut f: impl FnMut(NodeState<ipc::Service>)) -> Result<(), TransportError> {
        Node::<ipc::Service>::list(&self.config, |state| {
            f(state);
            CallbackProgression::Continue
        })
        .map_err(|e| TransportError::ListNodes {
            run: self.id.clone(),
            source: e,
        })
    }

    /// Removes every file of this run from `/dev/shm` (names starting with the prefix) and the
    /// whole root path. Call it only when no process of the run is alive any more (after a
    /// clean end, or after [`RunNamespace::remove_dead_nodes`] for killed ones). Returns the
    /// number of files and directories removed.
    pub fn wipe(&self) -> Result<usize, TransportError> {
        cleanup::wiped_or_error(self.wipe_all())
    }

    /// As [`RunNamespace::wipe`], but goes on past files it cannot remove and says
    /// which they were (for `formation clean`).
    pub fn wipe_all(&self) -> cleanup::Wiped {
        let done = cleanup::wipe(&self.prefix, &self.root);
        // This user's base folder goes too once no run uses it (a run's owner record
        // keeps it, see `release`).
        let base = base_dir();
        if super::base_dir_problem(&base).is_none() {
            let _ = std::fs::remove_dir(base);
        }
        done
    }

    /// What of this run is still on disk: `/dev/shm/<prefix>*` and everything under (and
    /// including) the root path.
    pub fn leftovers(&self) -> Vec<PathBuf> {
        cleanup::leftovers(&self.prefix, &self.root)
    }
}

fn root_path_text(root: &StdPath) -> String {
    format!("{}/", root.display())
}

fn base36(mut v: u64, width: usize) -> String {
    const DIGITS: &[u8; 36] = b"0123456789abcdefghijklmnopqrstuvwxyz";
    let mut out = vec![b'0'; width];
    for slot in out.iter_mut().rev() {
        *slot = DIGITS[(v % 36) as usize];
        v /= 36;
    }
    String::from_utf8(out).unwrap_or_default()
}
