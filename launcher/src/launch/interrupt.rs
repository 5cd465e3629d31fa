//! Every signal that would end the launcher (SIGINT, SIGTERM, SIGHUP of a closed
//! terminal or a dropped ssh, SIGQUIT, SIGUSR1/2, SIGALRM, the real-time signals,
//! ...) is noted by a flag instead, so that the supervisor stops the agents, removes
//! everything of the run and exits 3 naming the signal. SIGKILL cannot be caught:
//! the agents then die with the launcher (PR_SET_PDEATHSIG) and the next `launch` or
//! `clean` removes the remains. SIGPIPE stays ignored (a dead agent's pipe is an
//! error to handle); SIGTSTP, SIGTTIN and SIGTTOU keep stopping the launcher, as
//! job control expects.

use std::sync::atomic::{AtomicI32, Ordering};

static RECEIVED: AtomicI32 = AtomicI32::new(0);

extern "C" fn note(signal: libc::c_int) {
    RECEIVED.store(signal, Ordering::SeqCst);
}

/// The signals whose default action terminates the process, with their names.
/// (SIGKILL and SIGSTOP cannot be caught; SIGPIPE is ignored while supervising.)
const TERMINATING: [(libc::c_int, &str); 21] = [
    (libc::SIGHUP, "SIGHUP"),
    (libc::SIGINT, "SIGINT"),
    (libc::SIGQUIT, "SIGQUIT"),
    (libc::SIGILL, "SIGILL"),
    (libc::SIGTRAP, "SIGTRAP"),
    (libc::SIGABRT, "SIGABRT"),
    (libc::SIGBUS, "SIGBUS"),
    (libc::SIGFPE, "SIGFPE"),
    (libc::SIGUSR1, "SIGUSR1"),
    (libc::SIGSEGV, "SIGSEGV"),
    (libc::SIGUSR2, "SIGUSR2"),
    (libc::SIGALRM, "SIGALRM"),
    (libc::SIGTERM, "SIGTERM"),
    (libc::SIGSTKFLT, "SIGSTKFLT"),
    (libc::SIGXCPU, "SIGXCPU"),
    (libc::SIGXFSZ, "SIGXFSZ"),
    (libc::SIGVTALRM, "SIGVTALRM"),
    (libc::SIGPROF, "SIGPROF"),
    (libc::SIGIO, "SIGIO"),
    (libc::SIGPWR, "SIGPWR"),
    (libc::SIGSYS, "SIGSYS"),
];

/// Signals that a fault of the launcher itself raises: their handler is reset after
/// one delivery, so that a real fault, which recurs on return, still ends the
/// process (the agents follow it) instead of looping.
const SYNCHRONOUS: [libc::c_int; 5] = [
    libc::SIGILL,
    libc::SIGTRAP,
    libc::SIGBUS,
    libc::SIGFPE,
    libc::SIGSEGV,
];

/// Installs the handler for every terminating signal.
pub fn install() {
    let realtime = libc::SIGRTMIN()..=libc::SIGRTMAX();
    let all = TERMINATING.iter().map(|&(s, _)| s).chain(realtime);
    for signal in all {
        // SAFETY: sigaction is plain data; all zeroes is a valid (empty) value.
        let mut action: libc::sigaction = unsafe { std::mem::zeroed() };
        action.sa_sigaction = note as *const () as libc::sighandler_t;
        action.sa_flags = libc::SA_RESTART;
        if SYNCHRONOUS.contains(&signal) {
            action.sa_flags |= libc::SA_RESETHAND;
        }
        // SAFETY: `note` only stores to an atomic, which is async-signal-safe; the
        // action outlives the call and the old action is not asked for.
        unsafe {
            libc::sigemptyset(&mut action.sa_mask);
            libc::sigaction(signal, &action, std::ptr::null_mut());
        }
    }
}

/// The signal received, if any.
pub fn received() -> Option<i32> {
    match RECEIVED.load(Ordering::SeqCst) {
        0 => None,
        s => Some(s),
    }
}

/// `SIGHUP`, `SIGRTMIN+3`, ...
pub fn name(signal: i32) -> String {
    if let Some((_, name)) = TERMINATING.iter().find(|(s, _)| *s == signal) {
        return (*name).to_string();
    }
    let min = libc::SIGRTMIN();
    match signal - min {
        0 => "SIGRTMIN".to_string(),
        n if n > 0 && signal <= libc::SIGRTMAX() => format!("SIGRTMIN+{n}"),
        _ => format!("signal {signal}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn signals_are_named() {
        assert_eq!(name(libc::SIGHUP), "SIGHUP");
        assert_eq!(name(libc::SIGUSR2), "SIGUSR2");
        assert_eq!(name(libc::SIGRTMIN() + 3), "SIGRTMIN+3");
        assert_eq!(name(libc::SIGRTMIN()), "SIGRTMIN");
        assert_eq!(name(0), "signal 0");
    }
}
