//! Ties an agent's life to its launcher's: the kernel kills the agent when the
//! launcher dies (PR_SET_PDEATHSIG), so no agent outlives its supervisor.

use crate::AgentError;

/// Asks for SIGKILL when the parent process exits, then checks that the parent is
/// still the launcher (it may have died before the request took effect).
pub fn die_with_launcher(launcher_pid: u32) -> Result<(), AgentError> {
    rustix::process::set_parent_process_death_signal(Some(rustix::process::Signal::KILL))
        .map_err(|e| AgentError::Setup(format!("prctl(PR_SET_PDEATHSIG): {e}")))?;
    let parent = rustix::process::getppid().map_or(0, |p| p.as_raw_nonzero().get());
    if parent as u32 != launcher_pid {
        return Err(AgentError::Setup(format!(
            "launcher (pid {launcher_pid}) is gone; parent is now pid {parent}"
        )));
    }
    Ok(())
}
