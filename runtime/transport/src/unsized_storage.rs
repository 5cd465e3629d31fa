//! Dynamic configs that a dead creator made but never sized.
//!
//! iceoryx2 0.10 creates a service's dynamic config as a POSIX shared memory: `shm_open`,
//! then `ftruncate` to its size, then the contents. A creator killed between the first two
//! steps leaves a file of zero bytes, and iceoryx2's open of it (in its dead-node cleanup,
//! `open_dynamic_config`) retries "mapping size is zero" without any time limit: the
//! cleanup never returns. [`remove_dead_node_resources_bounded`] runs that cleanup on a
//! thread of its own and, while it is stuck, removes the run's zero-byte dynamic configs
//! that stayed zero bytes for [`STUCK`]: the stuck open then sees "does not exist" and the
//! cleanup goes on. A living creator sizes its file within microseconds of making it, so a
//! file still empty after that long is a dead creator's.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use iceoryx2::config::Config;
use iceoryx2::prelude::SemanticString;

use super::cleanup::shm_files;

/// How long the cleanup may run before its empty dynamic configs are looked at, and how
/// long such a file must have been empty to be taken as a dead creator's.
pub(crate) const STUCK: Duration = Duration::from_secs(3);

/// Runs `cleanup` (iceoryx2's dead-node cleanup of the namespace with `config` and `prefix`)
/// on a scoped thread; while it has not returned after [`STUCK`], removes the namespace's
/// dynamic configs that are zero bytes long and were so [`STUCK`] earlier. Returns the
/// cleanup's result and the paths removed.
pub(crate) fn remove_dead_node_resources_bounded<T: Send>(
    config: &Config,
    prefix: &str,
    cleanup: impl FnOnce() -> T + Send,
) -> (T, Vec<PathBuf>) {
    let suffix = String::from_utf8_lossy(
        config
            .global
            .service
            .dynamic_config_storage_suffix
            .as_bytes(),
    )
    .into_owned();
    let mut removed = Vec::new();
    let result = std::thread::scope(|scope| {
        let worker = scope.spawn(cleanup);
        let mut since = Instant::now();
        let mut empty_before: Vec<PathBuf> = Vec::new();
        while !worker.is_finished() {
            std::thread::sleep(Duration::from_millis(5));
            if since.elapsed() < STUCK {
                continue;
            }
            since = Instant::now();
            let empty_now = empty_dynamic_configs(prefix, &suffix);
            for path in &empty_now {
                if empty_before.contains(path) && std::fs::remove_file(path).is_ok() {
                    removed.push(path.clone());
                }
            }
            empty_before = empty_now;
        }
        match worker.join() {
            Ok(result) => result,
            Err(panic) => std::panic::resume_unwind(panic),
        }
    });
    (result, removed)
}

/// This namespace's dynamic configs in /dev/shm that are zero bytes long.
fn empty_dynamic_configs(prefix: &str, suffix: &str) -> Vec<PathBuf> {
    shm_files(prefix)
        .into_iter()
        .filter(|path| {
            path.file_name()
                .is_some_and(|name| name.to_string_lossy().ends_with(suffix))
                && std::fs::symlink_metadata(path).is_ok_and(|meta| meta.len() == 0)
        })
        .collect()
}
