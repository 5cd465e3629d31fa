//! iceoryx2's global management segment, created owner-only.
//!
//! iceoryx2 0.10 keeps a 16-byte node counter per namespace in
//! `/dev/shm/<prefix><type hash>_node.<version>.global_mgmt` and creates it readable
//! and writable by everyone (`enable_global_access(true)`). Restricting it after the
//! fact leaves a window in which another user watching `/dev/shm` can open it and
//! keep the descriptor (then scribble on it, so that later nodes fail with
//! `UnableToGenerateUniqueNodeId`). So the launcher creates the segment itself,
//! mode 0600, already initialised as iceoryx2 initialises it (its version word, a
//! zero counter); iceoryx2 then opens it instead of creating it, and nobody else
//! ever could. [`RunNamespace::secure_shared_memory`] checks afterwards that
//! iceoryx2 did use this file, and fails the launch otherwise.

use super::namespace::SHM_DIR;
use super::{RunNamespace, TransportError};
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::os::unix::fs::{MetadataExt, OpenOptionsExt, PermissionsExt};
use std::path::PathBuf;

/// SHA-1 of iceoryx2's type name of the segment's content
/// (`iceoryx2::node::global_management_segment::State`), as iceoryx2 0.10 writes it
/// into the file name.
const TYPE_HASH: &str = "9204dd183d1c4d8e1ff592a30766ffa6765aa8b5";
/// iceoryx2's package version as its segments record it: major << 32 | minor << 16 | patch.
const VERSION: (u64, u64, u64) = (0, 10, 0);

/// The segment's path for a namespace prefix.
pub(crate) fn segment_path(prefix: &str) -> PathBuf {
    let (major, minor, patch) = VERSION;
    PathBuf::from(SHM_DIR).join(format!(
        "{prefix}{TYPE_HASH}_node.{major}_{minor}_{patch}.global_mgmt"
    ))
}

/// Creates the segment owner-only and initialised; fails if it exists.
fn create(prefix: &str) -> Result<File, TransportError> {
    let path = segment_path(prefix);
    let fail = |what: &'static str| {
        let path = path.clone();
        move |source| TransportError::GlobalSegmentIo { path, what, source }
    };
    let mut file = OpenOptions::new()
        .read(true)
        .write(true)
        .create_new(true)
        .mode(0o600)
        .custom_flags(libc::O_NOFOLLOW | libc::O_CLOEXEC)
        .open(&path)
        .map_err(fail("cannot create it"))?;
    let (major, minor, patch) = VERSION;
    let version = (major << 32) | (minor << 16) | patch;
    // { version: AtomicU64, node_counter: AtomicU32 } padded to 16 bytes, native order.
    let mut bytes = [0u8; 16];
    bytes[..8].copy_from_slice(&version.to_ne_bytes());
    file.write_all(&bytes)
        .map_err(fail("cannot initialise it"))?;
    Ok(file)
}

impl RunNamespace {
    /// Makes every shared-memory file of the run owner-only before any agent
    /// starts: creates iceoryx2's global segment itself (see the module docs), lets
    /// iceoryx2 open it through a node of the launcher's, and checks that no file of
    /// the run is accessible to others and that the segment is the one created here.
    pub fn secure_shared_memory(&self) -> Result<(), TransportError> {
        let ours = create(self.prefix())?;
        drop(self.create_node("launcher")?);
        let path = segment_path(self.prefix());
        let fail = |reason: String| TransportError::GlobalSegment {
            path: path.clone(),
            reason,
        };
        let same = match (ours.metadata(), path.symlink_metadata()) {
            (Ok(a), Ok(b)) => a.ino() == b.ino() && a.dev() == b.dev(),
            _ => false,
        };
        if !same {
            return Err(fail("iceoryx2 replaced the segment created for it".into()));
        }
        for file in super::cleanup::shm_files(self.prefix()) {
            let mode = file
                .symlink_metadata()
                .map(|m| m.permissions().mode() & 0o777)
                .unwrap_or(0);
            if mode & 0o077 != 0 {
                let _ = std::fs::set_permissions(&file, std::fs::Permissions::from_mode(0o600));
                return Err(fail(format!(
                    "iceoryx2 created {} with mode {mode:04o}: this iceoryx2 version names \
                     or creates its segments otherwise than expected",
                    file.display()
                )));
            }
        }
        Ok(())
    }
}
