//! Blocking until one of a process's subscribers has news, or a deadline: epoll over the
//! listeners' sockets plus a timerfd, no busy loop.

use std::cell::{Cell, RefCell};
use std::os::fd::{AsFd, AsRawFd, BorrowedFd, OwnedFd, RawFd};
use std::time::Duration;

use iceoryx2::prelude::FileDescriptorBased;
use rustix::event::epoll::{self, CreateFlags, Event, EventData, EventFlags};
use rustix::io::Errno;
use rustix::time::{
    Itimerspec, TimerfdClockId, TimerfdFlags, TimerfdTimerFlags, Timespec, timerfd_create,
    timerfd_settime,
};

use super::{StateSample, StateSubscriber, TransportError, monotonic_ns};

/// Waits on the listeners of a set of [`StateSubscriber`]s.
///
/// The subscribers are passed to every [`Waiter::wait`]; the epoll registration is kept
/// between calls and rebuilt only when the set of subscribers changes, so a monitor waiting
/// on 1024 subscribers pays one `epoll_wait`, not 1024 registrations, per call.
/// Readiness is level-triggered: a subscriber stays "ready" until it is drained.
#[derive(Debug)]
pub struct Waiter {
    timer: OwnedFd,
    /// The absolute deadline the timer is armed at (`None`: disarmed or expired). The
    /// timer is left armed after a wait that an event ended, so that the next wait for
    /// the same deadline (a paced loop woken early by a sample) costs no
    /// timerfd_settime; any other deadline re-arms it, which also clears a stale expiry.
    armed: Cell<Option<u64>>,
    inner: RefCell<Inner>,
}

struct Inner {
    epoll: OwnedFd,
    /// (listener fd, listener id) of the subscribers registered in `epoll`, in call order.
    registered: Vec<(RawFd, u128)>,
    events: Vec<Event>,
}

// By hand: rustix's epoll `Event` has no Debug.
impl std::fmt::Debug for Inner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Inner")
            .field("epoll", &self.epoll)
            .field("registered", &self.registered)
            .field("events", &self.events.len())
            .finish()
    }
}

const TIMER_TOKEN: u64 = u64::MAX;
const NO_EVENT: Event = Event {
    flags: EventFlags::empty(),
    data: EventData::new_u64(0),
};
const ZERO: Timespec = Timespec {
    tv_sec: 0,
    tv_nsec: 0,
};

fn os_error(what: &'static str, errno: Errno) -> TransportError {
    TransportError::Wait {
        what,
        source: errno.into(),
    }
}

impl Waiter {
    /// A waiter over an epoll set and a timer of its own.
    pub fn new() -> Result<Self, TransportError> {
        let epoll = epoll_set()?;
        let timer = timerfd_create(
            TimerfdClockId::Monotonic,
            TimerfdFlags::NONBLOCK | TimerfdFlags::CLOEXEC,
        )
        .map_err(|e| os_error("timerfd_create", e))?;
        add(&epoll, timer.as_fd(), TIMER_TOKEN)?;
        Ok(Waiter {
            timer,
            armed: Cell::new(None),
            inner: RefCell::new(Inner {
                epoll,
                registered: Vec::new(),
                events: vec![NO_EVENT; 64],
            }),
        })
    }

    /// Blocks until one of `subs` has a pending event (`Ok(true)`) or `timeout` passed
    /// (`Ok(false)`). `Duration::ZERO` polls. Returns at once if a subscriber was not drained.
    /// Also calls [`StateSubscriber::connect`] on each (see there).
    pub fn wait<M: StateSample>(
        &self,
        subs: &[&StateSubscriber<M>],
        timeout: Duration,
    ) -> Result<bool, TransportError> {
        let now = monotonic_ns();
        let deadline = u64::try_from(timeout.as_nanos())
            .ok()
            .and_then(|t| now.checked_add(t));
        self.wait_impl(subs, deadline)
    }

    /// Like [`Waiter::wait`] with an absolute `CLOCK_MONOTONIC` deadline in ns (see
    /// [`monotonic_ns`]): a periodic loop `deadline += dt` does not drift.
    pub fn wait_until<M: StateSample>(
        &self,
        subs: &[&StateSubscriber<M>],
        deadline_ns: u64,
    ) -> Result<bool, TransportError> {
        self.wait_impl(subs, Some(deadline_ns))
    }

    /// Connects `subs` and builds the epoll set for them now, so that the first
    /// [`Waiter::wait`] on the same subscribers does not (a start-up's work kept out
    /// of a run's first wake-up).
    pub fn prepare<M: StateSample>(
        &self,
        subs: &[&StateSubscriber<M>],
    ) -> Result<(), TransportError> {
        for sub in subs {
            sub.connect()?;
        }
        let mut inner = self.inner.borrow_mut();
        let inner = &mut *inner;
        inner.register(self.timer.as_fd(), subs)?;
        if inner.events.len() < subs.len() + 1 {
            inner.events.resize(subs.len() + 1, NO_EVENT);
        }
        Ok(())
    }

    fn wait_impl<M: StateSample>(
        &self,
        subs: &[&StateSubscriber<M>],
        deadline_ns: Option<u64>,
    ) -> Result<bool, TransportError> {
        // A subscriber created before its publisher gets its port now (cheap when
        // connected), and the epoll set is rebuilt if the subscribers changed.
        self.prepare(subs)?;
        let mut inner = self.inner.borrow_mut();
        let inner = &mut *inner;
        // Arm the timer (absolute, so EINTR retries keep the deadline); None blocks forever.
        let poll_only = matches!(deadline_ns, Some(d) if d <= monotonic_ns());
        if !poll_only && self.armed.get() != deadline_ns {
            self.arm(deadline_ns)?;
        }
        loop {
            let timeout = if poll_only { Some(&ZERO) } else { None };
            let n = match epoll::wait(&inner.epoll, &mut inner.events[..], timeout) {
                Ok(n) => n,
                Err(Errno::INTR) => continue,
                Err(e) => return Err(os_error("epoll_wait", e)),
            };
            let ready = &inner.events[..n];
            let mut woken = false;
            let mut timed_out = false;
            for e in ready {
                let token = e.data.u64();
                if token == TIMER_TOKEN {
                    timed_out = true;
                } else if let Some(sub) = subs.get(token as usize) {
                    sub.flag_events();
                    woken = true;
                }
            }
            if timed_out {
                // One-shot: an expired timer is disarmed.
                self.clear_timer();
                self.armed.set(None);
            }
            if woken || timed_out || poll_only {
                return Ok(woken);
            }
        }
    }

    /// Arms the timer at the absolute deadline, or disarms it with `None`.
    fn arm(&self, deadline_ns: Option<u64>) -> Result<(), TransportError> {
        let value = match deadline_ns {
            Some(d) => Timespec {
                tv_sec: (d / 1_000_000_000) as i64,
                // A zero it_value would disarm: deadlines are never exactly 0 ns.
                tv_nsec: (d % 1_000_000_000).max(u64::from(d == 0)) as i64,
            },
            None => ZERO,
        };
        let spec = Itimerspec {
            it_interval: ZERO,
            it_value: value,
        };
        timerfd_settime(&self.timer, TimerfdTimerFlags::ABSTIME, &spec)
            .map_err(|e| os_error("timerfd_settime", e))?;
        self.armed.set(deadline_ns);
        Ok(())
    }

    /// Consumes the expiry count (8 bytes); the fd is non-blocking, EAGAIN is fine.
    fn clear_timer(&self) {
        let mut ticks = [0u8; 8];
        let _ = rustix::io::read(&self.timer, &mut ticks);
    }
}

impl Inner {
    /// Makes the epoll set hold exactly the listeners of `subs` (rebuilt when it changed).
    fn register<M: StateSample>(
        &mut self,
        timer: BorrowedFd<'_>,
        subs: &[&StateSubscriber<M>],
    ) -> Result<(), TransportError> {
        let unchanged = self.registered.len() == subs.len()
            && subs
                .iter()
                .zip(&self.registered)
                .all(|(s, &r)| key(s).is_ok_and(|k| k == r));
        if unchanged {
            return Ok(());
        }
        let wanted: Vec<(RawFd, u128)> = subs.iter().map(|s| key(s)).collect::<Result<_, _>>()?;
        // Rebuild from scratch: a closed listener's fd may have been reused by a new one.
        self.epoll = epoll_set()?;
        self.registered.clear();
        add(&self.epoll, timer, TIMER_TOKEN)?;
        for (i, sub) in subs.iter().enumerate() {
            match add(&self.epoll, listener_fd(sub)?, i as u64) {
                Ok(()) => {}
                // The same subscriber passed twice.
                Err(_) if wanted[..i].iter().any(|&(f, _)| f == wanted[i].0) => {}
                Err(e) => return Err(e),
            }
        }
        self.registered = wanted;
        Ok(())
    }
}

/// What identifies a registration: the listener's descriptor and id.
fn key<M: StateSample>(sub: &StateSubscriber<M>) -> Result<(RawFd, u128), TransportError> {
    Ok((listener_fd(sub)?.as_raw_fd(), listener(sub)?.id().value()))
}

/// `sub`'s listener (one opened without is refused).
fn listener<M: StateSample>(
    sub: &StateSubscriber<M>,
) -> Result<&iceoryx2::port::listener::Listener<iceoryx2::prelude::ipc::Service>, TransportError> {
    sub.listener
        .as_ref()
        .ok_or_else(|| TransportError::NoListener {
            service: sub.service_name().to_string(),
        })
}

/// The descriptor of `sub`'s listener, borrowed for as long as `sub` is.
fn listener_fd<M: StateSample>(sub: &StateSubscriber<M>) -> Result<BorrowedFd<'_>, TransportError> {
    let listener = listener(sub)?;
    // SAFETY: `native_handle` is the descriptor the listener owns and keeps open for
    // its whole life (iceoryx2 never swaps it); the listener lives in `sub`, so the
    // returned borrow, tied to `sub`'s lifetime, cannot outlive it. The descriptor is
    // only registered with epoll here, never closed, read or stored as an owner.
    Ok(unsafe { BorrowedFd::borrow_raw(listener.file_descriptor().native_handle()) })
}

/// A new, empty epoll set (close-on-exec).
fn epoll_set() -> Result<OwnedFd, TransportError> {
    epoll::create(CreateFlags::CLOEXEC).map_err(|e| os_error("epoll_create1", e))
}

/// Registers `fd` for input readiness (level-triggered) under `token`.
fn add(epoll: &OwnedFd, fd: BorrowedFd<'_>, token: u64) -> Result<(), TransportError> {
    epoll::add(epoll, fd, EventData::new_u64(token), EventFlags::IN)
        .map_err(|e| os_error("epoll_ctl(ADD)", e))
}
