//! One wake-up for all of a publisher's children: a futex word per agent in a file of
//! the run's own folder (`<root>/wake`, on tmpfs, owner-only like the rest of the
//! run), mapped shared by every process of the run.
//!
//! iceoryx2's event path wakes each listener with a datagram of its own, so a
//! publisher with k children pays k `sendto`s per state and its last child waits for
//! all of them. On the board the publisher bumps its word and wakes every process
//! waiting on it with one `FUTEX_WAKE`; a child that waits on the board has no
//! iceoryx2 listener at all ([`StateSubscriber::open_unheard`](super::StateSubscriber::open_unheard)),
//! so the publisher's notifier no longer writes to it either. The word is a sequence
//! number, never a flag: a child reads it before it looks for samples and sleeps only
//! while it is unchanged, so a sample sent in between is never slept through.
//!
//! The file is created by the first process that opens the board, grown (never
//! shrunk) to the slots asked for, and removed with the run's folder by
//! [`RunNamespace::wipe`](super::RunNamespace::wipe), also after a crash.

use std::num::NonZeroU32;
use std::os::fd::OwnedFd;
use std::path::PathBuf;
use std::ptr::NonNull;
use std::sync::Arc;
use std::sync::atomic::{AtomicU32, Ordering};

use rustix::fs::{Mode, OFlags};
use rustix::io::Errno;
use rustix::mm::{MapFlags, ProtFlags};
use rustix::thread::futex;

use super::{RunNamespace, TransportError, monotonic_ns};

/// The file of a run's board, in its root folder.
const WAKE_BOARD_FILE: &str = "wake";

/// One agent's word, alone on its cache line (a bump of one publisher never makes
/// another's children reload theirs).
#[repr(C, align(64))]
struct Slot {
    /// Bumped after every publish.
    seq: AtomicU32,
    /// Processes inside a wait on `seq` (the publisher skips the system call at 0). A
    /// process killed while waiting leaves it one too high: a wake-up too many, never
    /// one too few.
    waiters: AtomicU32,
}

const SLOT: usize = std::mem::size_of::<Slot>();
const _: () = assert!(SLOT == 64);

/// The shared mapping of a run's board.
#[derive(Debug)]
struct Mapping {
    base: NonNull<Slot>,
    slots: usize,
    _file: OwnedFd,
}

// SAFETY: the mapping is only ever accessed through atomics (`Slot`'s fields), which
// are safe to share between threads; the pointer itself is never written after
// `open` and is unmapped only in `drop`, when no reference to it is left.
unsafe impl Send for Mapping {}
// SAFETY: as above: every access is atomic.
unsafe impl Sync for Mapping {}

impl Drop for Mapping {
    fn drop(&mut self) {
        // SAFETY: `base` and `slots * SLOT` are exactly what `mmap` returned and was
        // asked for in `open`; every `WakeWord` holds an `Arc` of this mapping, so none
        // is left to use it.
        let _ = unsafe { rustix::mm::munmap(self.base.as_ptr().cast(), self.slots * SLOT) };
    }
}

/// A run's board of futex words, one per agent slot (see the module's doc).
#[derive(Debug, Clone)]
pub struct WakeBoard {
    map: Arc<Mapping>,
}

impl WakeBoard {
    /// Opens the board of run `ns` with at least `slots` words (creating the file, or
    /// growing it, if needed). The run's folder is created if it does not exist yet.
    pub fn open(ns: &RunNamespace, slots: usize) -> Result<Self, TransportError> {
        let path = Self::path(ns);
        let fail = |what: &'static str| {
            let path = path.clone();
            move |e: Errno| TransportError::WakeBoard {
                path,
                what,
                source: e.into(),
            }
        };
        if slots == 0 {
            return Err(fail("no slots asked for")(Errno::INVAL));
        }
        ns.ensure_root()?;
        let file = rustix::fs::open(
            &path,
            OFlags::RDWR | OFlags::CREATE | OFlags::CLOEXEC | OFlags::NOFOLLOW,
            Mode::RUSR | Mode::WUSR,
        )
        .map_err(fail("open"))?;
        let stat = rustix::fs::fstat(&file).map_err(fail("fstat"))?;
        let regular = rustix::fs::FileType::from_raw_mode(stat.st_mode).is_file();
        if !regular || stat.st_uid != rustix::process::geteuid().as_raw() {
            return Err(fail("not a regular file of this user")(Errno::PERM));
        }
        let len = slots * SLOT;
        if (stat.st_size as u64) < len as u64 {
            // Zero-filled: a new slot's sequence starts at 0, with no waiter.
            rustix::fs::ftruncate(&file, len as u64).map_err(fail("ftruncate"))?;
        }
        // SAFETY: a fresh shared mapping of `len` bytes of a file at least that long
        // (grown above; the run's files are never shrunk), at an address of the
        // kernel's choice: it aliases no Rust object. Its memory is only accessed as
        // `Slot`s, whose fields are atomics valid for any bit pattern.
        let base = unsafe {
            rustix::mm::mmap(
                std::ptr::null_mut(),
                len,
                ProtFlags::READ | ProtFlags::WRITE,
                MapFlags::SHARED,
                &file,
                0,
            )
        }
        .map_err(fail("mmap"))?;
        let base = NonNull::new(base.cast::<Slot>()).ok_or_else(|| fail("mmap")(Errno::FAULT))?;
        Ok(WakeBoard {
            map: Arc::new(Mapping {
                base,
                slots,
                _file: file,
            }),
        })
    }

    /// Slots of this mapping.
    pub fn slots(&self) -> usize {
        self.map.slots
    }

    /// The word of slot `slot` ([`TransportError::WakeSlot`] past the board's end).
    pub fn word(&self, slot: usize) -> Result<WakeWord, TransportError> {
        if slot >= self.map.slots {
            return Err(TransportError::WakeSlot {
                slot,
                slots: self.map.slots,
            });
        }
        Ok(WakeWord {
            map: self.map.clone(),
            slot,
        })
    }

    /// Where a run's board lives.
    pub fn path(ns: &RunNamespace) -> PathBuf {
        ns.root().join(WAKE_BOARD_FILE)
    }
}

/// One agent's futex word on a [`WakeBoard`]: its publisher rings it, its children
/// wait on it.
#[derive(Debug, Clone)]
pub struct WakeWord {
    map: Arc<Mapping>,
    slot: usize,
}

impl WakeWord {
    fn slot(&self) -> &Slot {
        // SAFETY: `slot < slots` (checked in `WakeBoard::word`), so the address is
        // inside the mapping, which lives as long as the `Arc` this word holds; `Slot`
        // is `align(64)` and the mapping page-aligned.
        unsafe { &*self.map.base.as_ptr().add(self.slot) }
    }

    /// After a publish: bumps the word and wakes every process waiting on it, with
    /// one system call (none when no one waits).
    pub fn ring(&self) -> Result<(), TransportError> {
        let slot = self.slot();
        slot.seq.fetch_add(1, Ordering::SeqCst);
        if slot.waiters.load(Ordering::SeqCst) != 0 {
            futex::wake(&slot.seq, futex::Flags::empty(), i32::MAX as u32).map_err(|e| {
                TransportError::Wait {
                    what: "futex(FUTEX_WAKE)",
                    source: e.into(),
                }
            })?;
        }
        Ok(())
    }

    /// Before a child looks for samples: what the word says now. Look, then call
    /// [`Listening::wait_until`] if nothing was there.
    pub fn listen(&self) -> Listening<'_> {
        let slot = self.slot();
        slot.waiters.fetch_add(1, Ordering::SeqCst);
        Listening {
            slot,
            seen: slot.seq.load(Ordering::SeqCst),
        }
    }

    /// How many times the word was rung (wraps).
    pub fn rung(&self) -> u32 {
        self.slot().seq.load(Ordering::SeqCst)
    }
}

/// A child between reading its parent's word and sleeping on it (see
/// [`WakeWord::listen`]); counts as a waiter until dropped.
pub struct Listening<'a> {
    slot: &'a Slot,
    seen: u32,
}

impl Listening<'_> {
    /// Sleeps until the word is rung after it was read (`Ok(true)`; at once if it was
    /// already) or until the absolute `CLOCK_MONOTONIC` deadline (`Ok(false)`).
    pub fn wait_until(&self, deadline_ns: u64) -> Result<bool, TransportError> {
        let at = futex::Timespec {
            tv_sec: (deadline_ns / 1_000_000_000) as i64,
            tv_nsec: (deadline_ns % 1_000_000_000) as i64,
        };
        loop {
            if self.slot.seq.load(Ordering::SeqCst) != self.seen {
                return Ok(true);
            }
            if monotonic_ns() >= deadline_ns {
                return Ok(false);
            }
            // FUTEX_WAIT_BITSET: an absolute timeout on CLOCK_MONOTONIC.
            match futex::wait_bitset(
                &self.slot.seq,
                futex::Flags::empty(),
                self.seen,
                Some(&at),
                NonZeroU32::MAX,
            ) {
                Ok(()) | Err(Errno::AGAIN) | Err(Errno::INTR) => {}
                Err(Errno::TIMEDOUT) => {
                    return Ok(self.slot.seq.load(Ordering::SeqCst) != self.seen);
                }
                Err(e) => {
                    return Err(TransportError::Wait {
                        what: "futex(FUTEX_WAIT_BITSET)",
                        source: e.into(),
                    });
                }
            }
        }
    }
}

impl Drop for Listening<'_> {
    fn drop(&mut self) {
        self.slot.waiters.fetch_sub(1, Ordering::SeqCst);
    }
}
