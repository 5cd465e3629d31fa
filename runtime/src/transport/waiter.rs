//! Blocking until one of a process's subscribers has news, or a deadline: epoll over the
//! listeners' sockets plus a timerfd, no busy loop.

use std::cell::RefCell;
use std::os::fd::{AsRawFd, FromRawFd, OwnedFd, RawFd};
use std::time::Duration;

use iceoryx2::prelude::FileDescriptorBased;

use super::{StateSubscriber, TransportError, monotonic_ns};

/// Waits on the listeners of a set of [`StateSubscriber`]s.
///
/// The subscribers are passed to every [`Waiter::wait`]; the epoll registration is kept
/// between calls and rebuilt only when the set of subscribers changes, so a monitor waiting
/// on 1024 subscribers pays one `epoll_wait`, not 1024 registrations, per call.
/// Readiness is level-triggered: a subscriber stays "ready" until it is drained.
#[derive(Debug)]
pub struct Waiter {
    timer: OwnedFd,
    inner: RefCell<Inner>,
}

#[derive(Debug)]
struct Inner {
    epoll: OwnedFd,
    /// (listener fd, listener id) of the subscribers registered in `epoll`, in call order.
    registered: Vec<(RawFd, u128)>,
    events: Vec<libc::epoll_event>,
}

const TIMER_TOKEN: u64 = u64::MAX;

fn os_error(what: &str) -> TransportError {
    TransportError::Wait {
        detail: format!("{what}: {}", std::io::Error::last_os_error()),
    }
}

impl Waiter {
    /// A waiter over an epoll set and a timer of its own.
    pub fn new() -> Result<Self, TransportError> {
        // SAFETY: plain syscalls; the returned descriptors are owned below.
        let epoll = unsafe { libc::epoll_create1(libc::EPOLL_CLOEXEC) };
        if epoll < 0 {
            return Err(os_error("epoll_create1"));
        }
        let epoll = unsafe { OwnedFd::from_raw_fd(epoll) };
        let timer = unsafe {
            libc::timerfd_create(
                libc::CLOCK_MONOTONIC,
                libc::TFD_NONBLOCK | libc::TFD_CLOEXEC,
            )
        };
        if timer < 0 {
            return Err(os_error("timerfd_create"));
        }
        let timer = unsafe { OwnedFd::from_raw_fd(timer) };
        add(&epoll, timer.as_raw_fd(), TIMER_TOKEN)?;
        Ok(Waiter {
            timer,
            inner: RefCell::new(Inner {
                epoll,
                registered: Vec::new(),
                events: vec![libc::epoll_event { events: 0, u64: 0 }; 64],
            }),
        })
    }

    /// Blocks until one of `subs` has a pending event (`Ok(true)`) or `timeout` passed
    /// (`Ok(false)`). `Duration::ZERO` polls. Returns at once if a subscriber was not drained.
    /// Also calls [`StateSubscriber::connect`] on each (see there).
    pub fn wait(
        &self,
        subs: &[&StateSubscriber],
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
    pub fn wait_until(
        &self,
        subs: &[&StateSubscriber],
        deadline_ns: u64,
    ) -> Result<bool, TransportError> {
        self.wait_impl(subs, Some(deadline_ns))
    }

    fn wait_impl(
        &self,
        subs: &[&StateSubscriber],
        deadline_ns: Option<u64>,
    ) -> Result<bool, TransportError> {
        // A subscriber created before its publisher gets its port now (cheap when connected).
        for sub in subs {
            sub.connect()?;
        }
        let mut inner = self.inner.borrow_mut();
        let inner = &mut *inner;
        inner.register(self.timer.as_raw_fd(), subs)?;
        if inner.events.len() < subs.len() + 1 {
            inner
                .events
                .resize(subs.len() + 1, libc::epoll_event { events: 0, u64: 0 });
        }
        // Arm the timer (absolute, so EINTR retries keep the deadline); None blocks forever.
        let poll_only = matches!(deadline_ns, Some(d) if d <= monotonic_ns());
        if !poll_only {
            self.arm(deadline_ns)?;
        }
        loop {
            let timeout_ms = if poll_only { 0 } else { -1 };
            // SAFETY: `events` is a valid buffer of `events.len()` entries.
            let n = unsafe {
                libc::epoll_wait(
                    inner.epoll.as_raw_fd(),
                    inner.events.as_mut_ptr(),
                    inner.events.len() as i32,
                    timeout_ms,
                )
            };
            if n < 0 {
                if std::io::Error::last_os_error().kind() == std::io::ErrorKind::Interrupted {
                    continue;
                }
                return Err(os_error("epoll_wait"));
            }
            let ready = &inner.events[..n as usize];
            let mut woken = false;
            let mut timed_out = false;
            for e in ready {
                let token = e.u64;
                if token == TIMER_TOKEN {
                    timed_out = true;
                } else if let Some(sub) = subs.get(token as usize) {
                    sub.flag_events();
                    woken = true;
                }
            }
            if timed_out {
                self.clear_timer();
            }
            if !poll_only {
                self.arm(None)?;
            }
            if woken || timed_out || poll_only {
                return Ok(woken);
            }
        }
    }

    /// Arms the timer at the absolute deadline, or disarms it with `None`.
    fn arm(&self, deadline_ns: Option<u64>) -> Result<(), TransportError> {
        let value = match deadline_ns {
            Some(d) => libc::timespec {
                tv_sec: (d / 1_000_000_000) as libc::time_t,
                // A zero it_value would disarm: deadlines are never exactly 0 ns.
                tv_nsec: (d % 1_000_000_000).max(u64::from(d == 0)) as libc::c_long,
            },
            None => libc::timespec {
                tv_sec: 0,
                tv_nsec: 0,
            },
        };
        let spec = libc::itimerspec {
            it_interval: libc::timespec {
                tv_sec: 0,
                tv_nsec: 0,
            },
            it_value: value,
        };
        // SAFETY: valid timer fd and itimerspec.
        let rc = unsafe {
            libc::timerfd_settime(
                self.timer.as_raw_fd(),
                libc::TFD_TIMER_ABSTIME,
                &spec,
                std::ptr::null_mut(),
            )
        };
        if rc < 0 {
            return Err(os_error("timerfd_settime"));
        }
        Ok(())
    }

    fn clear_timer(&self) {
        let mut ticks = 0u64;
        // SAFETY: reads 8 bytes into `ticks`; non-blocking fd, EAGAIN is fine.
        unsafe {
            libc::read(
                self.timer.as_raw_fd(),
                (&mut ticks as *mut u64).cast(),
                core::mem::size_of::<u64>(),
            );
        }
    }
}

impl Inner {
    /// Makes the epoll set hold exactly the listeners of `subs` (rebuilt when it changed).
    fn register(&mut self, timer: RawFd, subs: &[&StateSubscriber]) -> Result<(), TransportError> {
        let wanted: Vec<(RawFd, u128)> = subs
            .iter()
            .map(|s| {
                // SAFETY: the descriptor is only registered, never closed or read here.
                let fd = unsafe { s.listener.file_descriptor().native_handle() };
                (fd, s.listener.id().value())
            })
            .collect();
        if wanted == self.registered {
            return Ok(());
        }
        // Rebuild from scratch: a closed listener's fd may have been reused by a new one.
        // SAFETY: see `new`.
        let epoll = unsafe { libc::epoll_create1(libc::EPOLL_CLOEXEC) };
        if epoll < 0 {
            return Err(os_error("epoll_create1"));
        }
        self.epoll = unsafe { OwnedFd::from_raw_fd(epoll) };
        self.registered.clear();
        add(&self.epoll, timer, TIMER_TOKEN)?;
        for (i, &(fd, _)) in wanted.iter().enumerate() {
            match add(&self.epoll, fd, i as u64) {
                Ok(()) => {}
                // The same subscriber passed twice.
                Err(_) if wanted[..i].iter().any(|&(f, _)| f == fd) => {}
                Err(e) => return Err(e),
            }
        }
        self.registered = wanted;
        Ok(())
    }
}

fn add(epoll: &OwnedFd, fd: RawFd, token: u64) -> Result<(), TransportError> {
    let mut ev = libc::epoll_event {
        events: libc::EPOLLIN as u32,
        u64: token,
    };
    // SAFETY: valid epoll fd and event struct.
    let rc = unsafe { libc::epoll_ctl(epoll.as_raw_fd(), libc::EPOLL_CTL_ADD, fd, &mut ev) };
    if rc < 0 {
        return Err(os_error("epoll_ctl(ADD)"));
    }
    Ok(())
}
