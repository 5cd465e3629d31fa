//! The file-descriptor budget: a monitor holding ~1025 subscribers needs several thousand fds.

use super::TransportError;

/// Raises the soft `RLIMIT_NOFILE` to the hard limit; returns the new soft limit.
///
/// Each [`StateSubscriber`](super::StateSubscriber) keeps a handful of descriptors open
/// (listener socket, service and connection segments, see the transport tests), so a process
/// subscribing to 1024 agents exceeds the common default soft limit of 1024.
pub fn raise_fd_limit() -> Result<u64, TransportError> {
    let mut lim = libc::rlimit {
        rlim_cur: 0,
        rlim_max: 0,
    };
    // SAFETY: valid out-pointer.
    if unsafe { libc::getrlimit(libc::RLIMIT_NOFILE, &mut lim) } != 0 {
        return Err(TransportError::FdLimit(std::io::Error::last_os_error()));
    }
    if lim.rlim_cur < lim.rlim_max {
        lim.rlim_cur = lim.rlim_max;
        // SAFETY: valid in-pointer.
        if unsafe { libc::setrlimit(libc::RLIMIT_NOFILE, &lim) } != 0 {
            return Err(TransportError::FdLimit(std::io::Error::last_os_error()));
        }
    }
    Ok(lim.rlim_cur)
}

/// Number of file descriptors this process has open (entries of `/proc/self/fd`).
pub fn open_fds() -> usize {
    std::fs::read_dir("/proc/self/fd").map_or(0, |d| d.count().saturating_sub(1))
}
