//! The launcher's table of its child processes: it learns of each death from
//! waitpid at once, and signals only children it has not reaped yet, by pid, so a
//! recycled pid is never hit.

use rustix::process::{Pid, Signal};
use std::collections::HashMap;
use std::sync::mpsc::Sender;
use std::sync::{Arc, Mutex};

/// How a child ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ended {
    Exited(i32),
    Signaled(i32),
}

impl std::fmt::Display for Ended {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Ended::Exited(code) => write!(f, "exited with code {code}"),
            Ended::Signaled(sig) => write!(f, "was killed by signal {sig}"),
        }
    }
}

/// Live children by pid, shared between the supervisor and the reaper thread.
#[derive(Clone, Default)]
pub struct Children {
    alive: Arc<Mutex<HashMap<u32, usize>>>,
    /// Set when the supervisor is done: the reaper may stop once nobody is left.
    done: Arc<std::sync::atomic::AtomicBool>,
}

impl Children {
    /// Starts a child with `spawn` and registers its pid as agent number `index`
    /// while holding the table, so that the reaper, which takes the table before it
    /// reaps, cannot see the child die before it is known.
    pub fn spawn_registered<T>(
        &self,
        index: usize,
        spawn: impl FnOnce() -> anyhow::Result<(u32, T)>,
    ) -> anyhow::Result<(u32, T)> {
        let mut table = self.lock();
        let (pid, rest) = spawn()?;
        table.insert(pid, index);
        Ok((pid, rest))
    }

    pub fn alive(&self) -> usize {
        self.lock().len()
    }

    /// Sends `signal` to every child still alive.
    pub fn signal_all(&self, signal: Signal) {
        for &pid in self.lock().keys() {
            // A pid we spawned and have not reaped (a zombie at worst): never recycled.
            send(pid, signal);
        }
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, HashMap<u32, usize>> {
        self.alive
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    /// Lets the reaper end once no child is left.
    pub fn finish(&self) {
        self.done.store(true, std::sync::atomic::Ordering::SeqCst);
    }

    /// Reaps children as they die and reports `(agent index, how it ended)`, until
    /// [`Children::finish`] was called and no child is left. Waits without reaping
    /// first (WNOWAIT), so the pid stays reserved while it is removed from the table.
    pub fn spawn_reaper(
        &self,
        events: Sender<super::events::Event>,
    ) -> std::thread::JoinHandle<()> {
        let table = self.clone();
        std::thread::Builder::new()
            .name("reaper".into())
            .spawn(move || {
                loop {
                    // SAFETY: siginfo_t is plain data; all zeroes is a valid value.
                    let mut info: libc::siginfo_t = unsafe { std::mem::zeroed() };
                    // SAFETY: waitid writes only into `info`, which outlives the call.
                    // (rustix's waitid does not tell the pid of an P_ALL wait.)
                    let rc = unsafe {
                        libc::waitid(libc::P_ALL, 0, &mut info, libc::WEXITED | libc::WNOWAIT)
                    };
                    if rc != 0 {
                        let err = std::io::Error::last_os_error();
                        if err.raw_os_error() == Some(libc::EINTR) {
                            continue;
                        }
                        // ECHILD: nobody left for now; a restart may bring a new child.
                        if table.done.load(std::sync::atomic::Ordering::SeqCst) {
                            return;
                        }
                        std::thread::sleep(std::time::Duration::from_millis(2));
                        continue;
                    }
                    // SAFETY: filled by a successful waitid.
                    let pid = unsafe { info.si_pid() } as u32;
                    let mut alive = table.lock();
                    let index = alive.remove(&pid);
                    let mut status = 0;
                    // SAFETY: reaps exactly the child reported above.
                    unsafe { libc::waitpid(pid as libc::pid_t, &mut status, 0) };
                    drop(alive);
                    let ended = if libc::WIFSIGNALED(status) {
                        Ended::Signaled(libc::WTERMSIG(status))
                    } else {
                        Ended::Exited(libc::WEXITSTATUS(status))
                    };
                    if let Some(index) = index {
                        if events
                            .send(super::events::Event::Ended { index, ended })
                            .is_err()
                        {
                            return;
                        }
                    }
                }
            })
            .expect("spawning the reaper thread")
    }
}

impl Children {
    /// Sends `signal` to `pid` if it is a live child; whether it was.
    pub fn signal(&self, pid: u32, signal: Signal) -> bool {
        let alive = self.lock();
        if alive.contains_key(&pid) {
            send(pid, signal);
            true
        } else {
            false
        }
    }
}

/// kill(2) of a child that is in the table (so not yet reaped).
fn send(pid: u32, signal: Signal) {
    if let Some(pid) = i32::try_from(pid).ok().and_then(Pid::from_raw) {
        let _ = rustix::process::kill_process(pid, signal);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::launch::events::Event;
    use std::time::Duration;

    /// A child that dies before `spawn()` has returned (here: while the spawning
    /// closure still sleeps) is still reported as its agent's death.
    #[test]
    fn a_child_dying_before_spawn_returns_is_not_lost() {
        let children = Children::default();
        let (tx, rx) = std::sync::mpsc::channel();
        let reaper = children.spawn_reaper(tx);
        let (pid, ()) = children
            .spawn_registered(7, || {
                let child = std::process::Command::new("sh")
                    .args(["-c", "exit 3"])
                    .spawn()?;
                // The child exits meanwhile; the reaper must wait for the table.
                std::thread::sleep(Duration::from_millis(200));
                Ok((child.id(), ()))
            })
            .expect("spawning");
        assert!(pid > 0);
        match rx.recv_timeout(Duration::from_secs(5)) {
            Ok(Event::Ended { index, ended }) => {
                assert_eq!(index, 7);
                assert_eq!(ended, Ended::Exited(3));
            }
            other => panic!("the death of agent 7 was lost: {other:?}"),
        }
        assert_eq!(children.alive(), 0);
        children.finish();
        reaper.join().expect("the reaper ends");
    }
}
