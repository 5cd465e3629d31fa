//! Realtime scheduling of the control path (`launch --rt-priority N`): the reference
//! and every vehicle run their realtime loop under `SCHED_FIFO` at priority N, so that
//! a vehicle woken by its parent's state takes a core at once from any ordinary
//! process (a build beside the run, the monitor's drain, the launcher) instead of
//! waiting out its time slice. The monitor and the launcher stay ordinary processes:
//! they are not on the path a step takes down the tree.
//!
//! Entered once the agent is ready (its start-up, with the whole tree's, stays an
//! ordinary process's), for the thread that runs the loop. The kernel's realtime
//! throttling (`/proc/sys/kernel/sched_rt_runtime_us`, by default 95 % of each
//! second) leaves the rest of the machine its share.

use std::io;

use crate::{AgentConfig, AgentError, Mode};

/// What the kernel says the calling thread now runs under.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Fifo {
    pub priority: u8,
}

/// Moves the calling thread to `SCHED_FIFO` at `priority` (1 ..= 99) and reads the
/// policy back from the kernel.
pub fn enter_fifo(priority: u8) -> io::Result<Fifo> {
    let param = libc::sched_param {
        sched_priority: i32::from(priority),
    };
    // SAFETY: `param` is a valid, initialised sched_param that outlives the call; pid
    // 0 is the calling thread.
    if unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) } != 0 {
        return Err(io::Error::last_os_error());
    }
    current()
}

/// The calling thread's policy, if it is `SCHED_FIFO`; an error naming it otherwise.
pub fn current() -> io::Result<Fifo> {
    // SAFETY: no pointer is passed; pid 0 is the calling thread.
    let policy = unsafe { libc::sched_getscheduler(0) };
    if policy < 0 {
        return Err(io::Error::last_os_error());
    }
    if policy != libc::SCHED_FIFO {
        return Err(io::Error::other(format!(
            "the thread's policy is {policy}, not SCHED_FIFO"
        )));
    }
    let mut param = libc::sched_param { sched_priority: 0 };
    // SAFETY: `param` is a valid sched_param the kernel writes into; pid 0 is the
    // calling thread.
    if unsafe { libc::sched_getparam(0, &mut param) } != 0 {
        return Err(io::Error::last_os_error());
    }
    Ok(Fifo {
        priority: u8::try_from(param.sched_priority).unwrap_or(0),
    })
}

/// Whether this process may run threads under `SCHED_FIFO` at `priority`: tried on a
/// thread of its own, which then ends (the caller's own scheduling is unchanged).
pub fn may_use_fifo(priority: u8) -> io::Result<()> {
    std::thread::spawn(move || enter_fifo(priority).map(|_| ()))
        .join()
        .unwrap_or_else(|_| Err(io::Error::other("the probing thread panicked")))
}

/// The log line an agent writes once its loop runs under `fifo`.
pub fn describe(fifo: Fifo) -> String {
    format!("scheduling: SCHED_FIFO priority {}", fifo.priority)
}

/// A realtime reference or vehicle launched with `--rt-priority`: enters
/// `SCHED_FIFO` before its loop and says so in its log (stderr); nothing otherwise.
pub fn enter_for_loop(config: &AgentConfig) -> Result<(), AgentError> {
    let (Mode::Realtime, Some(priority)) = (config.mode, config.rt_priority) else {
        return Ok(());
    };
    let fifo =
        enter_fifo(priority).map_err(|source| AgentError::Scheduling { priority, source })?;
    eprintln!("{} {}", config.id, describe(fifo));
    Ok(())
}
