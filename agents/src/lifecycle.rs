//! Ties an agent's life to its launcher's: the kernel kills the agent when the
//! launcher dies (PR_SET_PDEATHSIG), so no agent outlives its supervisor.

use crate::AgentError;

/// Asks for SIGKILL when the parent process exits, then checks that the parent is
/// still the launcher (it may have died before the request took effect).
pub fn die_with_launcher(launcher_pid: u32) -> Result<(), AgentError> {
    // SAFETY: prctl with PR_SET_PDEATHSIG takes a signal number and no pointers.
    let rc = unsafe {
        libc::prctl(
            libc::PR_SET_PDEATHSIG,
            libc::SIGKILL as libc::c_ulong,
            0,
            0,
            0,
        )
    };
    if rc != 0 {
        return Err(AgentError::Setup(format!(
            "prctl(PR_SET_PDEATHSIG): {}",
            std::io::Error::last_os_error()
        )));
    }
    // SAFETY: getppid has no preconditions.
    let parent = unsafe { libc::getppid() };
    if parent as u32 != launcher_pid {
        return Err(AgentError::Setup(format!(
            "launcher (pid {launcher_pid}) is gone; parent is now pid {parent}"
        )));
    }
    Ok(())
}
