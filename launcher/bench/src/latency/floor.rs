//! The floor: two processes ping-ponging one atomic word in a shared mapping, i.e. the cost
//! of moving one cache line from core to core and back.

use std::ffi::c_void;
use std::fs::OpenOptions;
use std::path::PathBuf;
use std::ptr::null_mut;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

use anyhow::{Context, bail};
use formation_runtime::transport::{RunNamespace, SHM_DIR, monotonic_ns};
use rustix::mm::{MapFlags, ProtFlags, mmap, munmap};

use super::peer::{Deadline, Peer};
use super::{Plan, ROUND_TRIP_TIMEOUT, Transport, Wait};

const LEN: usize = 4096;
const READY: u64 = 1;

/// `/dev/shm/<run prefix>floor`: carries the run's prefix, so the run's wipe removes it.
fn shm_path(ns: &RunNamespace) -> PathBuf {
    PathBuf::from(SHM_DIR).join(format!("{}floor", ns.prefix()))
}

/// A shared, writable mapping of the file; unmapped on drop.
struct Mapping {
    ptr: *mut c_void,
}

impl Mapping {
    fn open(path: &PathBuf, create: bool) -> anyhow::Result<Mapping> {
        let file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(create)
            .truncate(false)
            .open(path)
            .with_context(|| format!("opening {}", path.display()))?;
        if create {
            file.set_len(LEN as u64)?;
        }
        // SAFETY: a new mapping chosen by the kernel (null hint, no MAP_FIXED), so no
        // existing Rust object is aliased or replaced; it covers LEN bytes of a file
        // that has at least LEN bytes (set_len above, or the creating process did so
        // before the peer was spawned). The mapping outlives `file` (mmap keeps its
        // own reference) and is only reached through `word`, atomically.
        let ptr = unsafe {
            mmap(
                null_mut(),
                LEN,
                ProtFlags::READ | ProtFlags::WRITE,
                MapFlags::SHARED,
                &file,
                0,
            )
        }
        .context("mmap")?;
        Ok(Mapping { ptr })
    }

    fn word(&self) -> &AtomicU64 {
        // SAFETY: `ptr` is the start of a live LEN-byte (>= 8) mapping, page aligned and
        // so aligned for AtomicU64; it stays mapped until `self` is dropped, which the
        // returned borrow cannot outlive. Both processes only ever access the word
        // atomically, as AtomicU64 requires of shared memory.
        unsafe { &*(self.ptr as *const AtomicU64) }
    }
}

impl Drop for Mapping {
    fn drop(&mut self) {
        // SAFETY: unmaps exactly the LEN bytes `open` mapped at `ptr`; no borrow from
        // `word` can be alive, since they borrow `self`.
        let _ = unsafe { munmap(self.ptr, LEN) };
    }
}

fn await_value(word: &AtomicU64, value: u64) -> anyhow::Result<()> {
    let mut deadline = Deadline::after(ROUND_TRIP_TIMEOUT);
    while word.load(Ordering::Acquire) != value {
        std::hint::spin_loop();
        deadline.check("cache line")?;
    }
    Ok(())
}

pub fn ping(ns: &RunNamespace, wait: Wait, plan: &Plan) -> anyhow::Result<Vec<u64>> {
    if wait != Wait::Busy {
        bail!("the floor only spins");
    }
    let map = Mapping::open(&shm_path(ns), true)?;
    let word = map.word();
    word.store(0, Ordering::Release);
    let mut peer = Peer::spawn(ns, Transport::ShmFloor, wait, plan)?;
    super::peer::wait_ready(&mut peer, Duration::from_secs(20), "the peer", || {
        Ok(word.load(Ordering::Acquire) == READY)
    })?;
    let mut one_way = Vec::with_capacity(plan.samples);
    for i in 0..plan.count() as u64 {
        let v = 2 * i + 2;
        let t0 = monotonic_ns();
        word.store(v, Ordering::Release);
        await_value(word, v + 1)?;
        let t1 = monotonic_ns();
        if i as usize >= plan.warmup {
            one_way.push((t1 - t0) / 2);
        }
    }
    peer.finish(Duration::from_secs(20))?;
    Ok(one_way)
}

pub fn pong(ns: &RunNamespace, wait: Wait, plan: &Plan) -> anyhow::Result<()> {
    if wait != Wait::Busy {
        bail!("the floor only spins");
    }
    let map = Mapping::open(&shm_path(ns), false)?;
    let word = map.word();
    word.store(READY, Ordering::Release);
    for i in 0..plan.count() as u64 {
        let v = 2 * i + 2;
        await_value(word, v)?;
        word.store(v + 1, Ordering::Release);
    }
    Ok(())
}
