//! The file-descriptor budget: a monitor holding ~1025 subscribers needs several thousand fds.

use rustix::process::{Resource, Rlimit, getrlimit, setrlimit};

use super::TransportError;

/// Raises the soft `RLIMIT_NOFILE` to the hard limit; returns the new soft limit.
///
/// Each [`StateSubscriber`](super::StateSubscriber) keeps a handful of descriptors open
/// (listener socket, service and connection segments, see the transport tests), so a process
/// subscribing to 1024 agents exceeds the common default soft limit of 1024.
pub fn raise_fd_limit() -> Result<u64, TransportError> {
    let lim = getrlimit(Resource::Nofile);
    // `None` is RLIM_INFINITY.
    let soft = lim.current.unwrap_or(u64::MAX);
    let hard = lim.maximum.unwrap_or(u64::MAX);
    if soft < hard {
        let raised = Rlimit {
            current: lim.maximum,
            maximum: lim.maximum,
        };
        setrlimit(Resource::Nofile, raised).map_err(|e| TransportError::FdLimit(e.into()))?;
        return Ok(hard);
    }
    Ok(soft)
}

/// Number of file descriptors this process has open (entries of `/proc/self/fd`).
pub fn open_fds() -> usize {
    std::fs::read_dir("/proc/self/fd").map_or(0, |d| d.count().saturating_sub(1))
}
