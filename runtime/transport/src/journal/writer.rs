//! The writing end: an agent's own journal, mapped into its memory, appended to by
//! plain stores.
//!
//! An append is a copy into the page cache through a shared mapping of the file, not
//! a `write`: no system call per batch, and no inode update per batch (on ext4 a
//! `write` stamps the file's modification time, which journals the inode, once per
//! clock tick: at 100 Hz, every tick). Each
//! record's first word is stored last (release order), so a record torn by a kill is
//! an unwritten slot. The file's modification time, which the supervisor reads as
//! a deterministic agent's last sign of life, is set at most every [`TOUCH_EVERY_NS`]
//! (a realtime agent's journal leaves it alone: [`JournalWriter::without_file_time`]).
//! Where the file system cannot map a file for writing, the writer appends by `pwrite`
//! instead, in the same format.

use super::slots::{read_records, records, slots_in};
use super::{StateSample, TransportError, io_error, record};
use crate::clock::monotonic_ns;
use std::fs::{File, OpenOptions};
use std::marker::PhantomData;
use std::os::unix::fs::{FileExt, OpenOptionsExt};
use std::path::{Path, PathBuf};
use std::ptr::NonNull;
use std::sync::atomic::{AtomicU64, Ordering};

use rustix::mm::{MapFlags, ProtFlags};

/// Slots mapped ahead of a fresh journal (416 KiB of an SE(2) run, sparse); the
/// room doubles whenever an append needs more.
const ROOM_SLOTS: u64 = 4096;
/// How often, at most, an append sets the file's modification time.
pub const TOUCH_EVERY_NS: u64 = 50_000_000;

/// A shared, writable mapping of the journal file's first `bytes` bytes.
#[derive(Debug)]
struct Mapping {
    base: NonNull<u8>,
    bytes: usize,
}

impl Mapping {
    fn new(file: &File, path: &Path, bytes: usize) -> Result<Mapping, TransportError> {
        // SAFETY: a fresh shared mapping of `bytes` bytes of a file at least that long
        // (the writer sets its length first), at an address of the kernel's choice: it
        // aliases no Rust object. Its memory is only reached through the writer's raw
        // pointers, as bytes and as atomics, valid for any bit pattern. (Another
        // process truncating the file under the mapping would make a store fault:
        // the journal folder and file are its owner's only.)
        let base = unsafe {
            rustix::mm::mmap(
                std::ptr::null_mut(),
                bytes,
                ProtFlags::READ | ProtFlags::WRITE,
                MapFlags::SHARED,
                file,
                0,
            )
        }
        .map_err(|e| io_error(path, "map", e.into()))?;
        let base = NonNull::new(base.cast::<u8>())
            .ok_or_else(|| io_error(path, "map", std::io::Error::other("null mapping")))?;
        Ok(Mapping { base, bytes })
    }
}

impl Drop for Mapping {
    fn drop(&mut self) {
        // SAFETY: `base` and `bytes` are exactly what `mmap` returned and was asked
        // for; the mapping is owned by this value alone and no pointer into it
        // outlives it (the writer takes its pointers afresh for each call).
        let _ = unsafe { rustix::mm::munmap(self.base.as_ptr().cast(), self.bytes) };
    }
}

// SAFETY: the mapping is plain shared memory owned by this value; it is reached only
// through `&mut JournalWriter` (stores) or `&JournalWriter` (reads of slots already
// written), so Rust's borrow rules order every access.
unsafe impl Send for Mapping {}
// SAFETY: as above.
unsafe impl Sync for Mapping {}

/// How a journal is appended to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Appends {
    /// Stores into a shared mapping of the file (where the file system cannot map
    /// it, `pwrite`s): no system call per append. Each page's first store is a page
    /// fault, dearer than a `write`'s fresh page, so this is for journals whose pages
    /// are made present before the loop ([`JournalWriter::reserve`]) or that grow
    /// slowly (a realtime run: a page every 39 ticks of an SE(2) run).
    Mapped,
    /// `pwrite`s: the journal is exactly its records at all times.
    Written,
}

/// Where the appends go: a mapping of the file with room ahead, or, where the file
/// system cannot map a file for writing (some network and FUSE mounts), the file
/// itself by `pwrite`, exactly its records.
#[derive(Debug)]
enum Store {
    Mapped {
        map: Mapping,
        /// Slots mapped.
        room: u64,
        /// Slots below this one are on pages made present and writable.
        present: u64,
    },
    Written,
}

/// Appends an agent's states, in step order from step 0.
#[derive(Debug)]
pub struct JournalWriter<M: StateSample> {
    path: PathBuf,
    file: File,
    store: Store,
    /// Records written (the next step to append).
    len: u64,
    /// When the file's modification time was last set.
    touched_ns: u64,
    /// Appends set the file's modification time (see [`JournalWriter::without_file_time`]).
    stamps_time: bool,
    _states: PhantomData<M>,
}

impl<M: StateSample> JournalWriter<M> {
    /// Opens (creating, owner-only) the journal, dropping a torn last record and any
    /// room a killed writer left; appended to as `how` says.
    pub fn open(path: &Path, how: Appends) -> Result<Self, TransportError> {
        let file = OpenOptions::new()
            .create(true)
            .read(true)
            .write(true)
            .mode(0o600)
            .custom_flags(libc::O_NOFOLLOW | libc::O_CLOEXEC)
            .open(path)
            .map_err(|e| io_error(path, "open", e))?;
        let meta = file.metadata().map_err(|e| io_error(path, "stat", e))?;
        if !meta.file_type().is_file() {
            return Err(io_error(
                path,
                "open",
                std::io::Error::other("not a regular file"),
            ));
        }
        let size = record::<M>();
        let len = records(&file, size, 0, slots_in::<M>(&file, path)?)
            .map_err(|e| io_error(path, "read", e))?;
        file.set_len(len * size)
            .map_err(|e| io_error(path, "truncate", e))?;
        let room = len.saturating_mul(2).max(ROOM_SLOTS);
        let store = match how {
            Appends::Mapped => match Self::mapped(&file, path, room) {
                Ok(map) => Store::Mapped {
                    map,
                    room,
                    present: len,
                },
                Err(_) => {
                    // Not mappable here: back to exactly the records, written.
                    file.set_len(len * size)
                        .map_err(|e| io_error(path, "truncate", e))?;
                    Store::Written
                }
            },
            Appends::Written => Store::Written,
        };
        Ok(JournalWriter {
            path: path.to_path_buf(),
            file,
            store,
            len,
            // Opening set the time (the truncation): the first appends need not.
            touched_ns: monotonic_ns(),
            stamps_time: true,
            _states: PhantomData,
        })
    }

    /// This journal's appends leave the file's modification time alone (a mapped
    /// journal's appends do not set it; a `pwrite` still does): for a realtime agent,
    /// whose last sign of life the supervisor takes from its last state's tick
    /// instead, and which then makes no system call to append.
    pub fn without_file_time(mut self) -> Self {
        self.stamps_time = false;
        self
    }

    /// The file grown to `room` slots and mapped whole.
    fn mapped(file: &File, path: &Path, room: u64) -> Result<Mapping, TransportError> {
        let bytes = room
            .checked_mul(record::<M>())
            .and_then(|b| usize::try_from(b).ok())
            .ok_or_else(|| io_error(path, "grow", std::io::Error::other("room too large")))?;
        file.set_len(bytes as u64)
            .map_err(|e| io_error(path, "grow", e))?;
        Mapping::new(file, path, bytes)
    }

    /// At least `slots` slots mapped (nothing to do for a written journal).
    fn make_room(&mut self, slots: u64) -> Result<(), TransportError> {
        let Store::Mapped { map, room, present } = &mut self.store else {
            return Ok(());
        };
        if slots <= *room {
            return Ok(());
        }
        let grown = slots.max(room.saturating_mul(2));
        *map = Self::mapped(&self.file, &self.path, grown)?;
        *room = grown;
        // A new mapping: none of its pages is present yet.
        *present = self.len;
        Ok(())
    }

    /// Slot `i`'s first byte in the mapping (`i` <= room), if the journal is mapped.
    fn slot(&self, i: u64) -> Option<*mut u8> {
        let Store::Mapped { map, room, .. } = &self.store else {
            return None;
        };
        debug_assert!(i <= *room);
        // SAFETY: `i * size` is at most the mapping's length (`i <= room`), so the
        // result is within the mapping or one past its end.
        Some(unsafe { map.base.as_ptr().add((i * record::<M>()) as usize) })
    }

    /// Number of states recorded (the next step to append).
    pub fn len(&self) -> u64 {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Whether appends are stores into a mapping of the file (else `pwrite`s).
    pub fn is_mapped(&self) -> bool {
        matches!(self.store, Store::Mapped { .. })
    }

    /// `count` states from slot `from` (`from + count <= len`).
    fn read(&self, from: u64, count: u64) -> Result<Vec<M>, TransportError> {
        debug_assert!(from + count <= self.len);
        let Some(first) = self.slot(from) else {
            return read_records(&self.file, &self.path, from, count as usize);
        };
        let size = record::<M>() as usize;
        Ok((0..count as usize)
            .map(|k| {
                // SAFETY: slot `from + k` is within the mapping (`< len <= room`),
                // 8-aligned (the mapping is page-aligned and a sample's size is a
                // multiple of 8) and written by this writer; a StateSample is valid
                // for any bit pattern.
                unsafe { first.add(k * size).cast::<M>().read() }
            })
            .collect())
    }

    /// The last state recorded.
    pub fn last(&self) -> Result<Option<M>, TransportError> {
        match self.len.checked_sub(1) {
            Some(i) => Ok(self.read(i, 1)?.pop()),
            None => Ok(None),
        }
    }

    /// Every state recorded, from step 0.
    pub fn all(&self) -> Result<Vec<M>, TransportError> {
        self.read(0, self.len)
    }

    /// Maps room for the next `states` appends and makes its pages present, so that
    /// they neither remap nor fault (a loop's journal, made before its start).
    pub fn reserve(&mut self, states: u64) -> Result<(), TransportError> {
        self.make_present(self.len.saturating_add(states))
    }

    /// Slots below `end` mapped and on present, writable pages.
    fn make_present(&mut self, end: u64) -> Result<(), TransportError> {
        self.make_room(end)?;
        let from = match &self.store {
            Store::Mapped { present, .. } if *present < end => *present,
            _ => return Ok(()),
        };
        let (Some(start), Some(stop)) = (self.slot(from), self.slot(end)) else {
            return Ok(());
        };
        let page = rustix::param::page_size();
        let (start, stop) = (start as usize / page * page, stop as usize);
        // SAFETY: the range is within the mapping (from the page of slot `from` to
        // slot `end <= room`); populating changes no byte of it, it only makes its
        // pages present and writable as a store would.
        let populated = unsafe {
            rustix::mm::madvise(
                start as *mut std::ffi::c_void,
                stop - start,
                rustix::mm::Advice::LinuxPopulateWrite,
            )
        };
        if populated.is_err() {
            // A kernel before 5.14: a store to each page instead.
            let mut at = start.max(self.slot(self.len).map_or(start, |p| p as usize));
            while at < stop {
                // SAFETY: `at` is within the mapping (below slot `end <= room`) and
                // in a slot not yet written (at or past slot `len`): zeros, as `open`
                // truncated the file to its records before growing it, so storing a
                // zero changes nothing a reader could see, but as a store (volatile:
                // not elided, and not turned into a load as an atomic add of zero may
                // be) it makes the page present and writable.
                unsafe { std::ptr::write_volatile(at as *mut u8, 0) };
                at = (at / page + 1) * page;
            }
        }
        if let Store::Mapped { present, .. } = &mut self.store {
            *present = end;
        }
        Ok(())
    }

    /// Appends `batch`, which must continue the journal's steps.
    pub fn append(&mut self, batch: &[M]) -> Result<(), TransportError> {
        let Some(first) = batch.first() else {
            return Ok(());
        };
        if first.step() != self.len {
            return Err(TransportError::JournalGap {
                path: self.path.clone(),
                step: first.step(),
                records: self.len,
            });
        }
        if let Some(m) = batch.iter().find(|m| layout_word(*m) == 0) {
            return Err(TransportError::JournalUnmarked {
                path: self.path.clone(),
                step: m.step(),
            });
        }
        let n = batch.len() as u64;
        self.make_room(self.len + n)?;
        match self.slot(self.len) {
            Some(to) => store(to, batch),
            None => self
                .file
                .write_all_at(as_bytes(batch), self.len * record::<M>())
                .map_err(|e| io_error(&self.path, "append", e))?,
        }
        self.len += n;
        self.touch()
    }

    /// Sets the file's modification time if it was last set [`TOUCH_EVERY_NS`] ago.
    fn touch(&mut self) -> Result<(), TransportError> {
        if !self.stamps_time {
            return Ok(());
        }
        let now = monotonic_ns();
        if now.saturating_sub(self.touched_ns) < TOUCH_EVERY_NS {
            return Ok(());
        }
        self.touched_ns = now;
        self.file
            .set_modified(std::time::SystemTime::now())
            .map_err(|e| io_error(&self.path, "set its time", e))
    }
}

/// Stores `batch` into the mapped slots from `to` on: every record's words but its
/// first, then the first words in order (release), so that a reader that sees a
/// slot written sees the whole record, and a kill leaves no torn record readable.
fn store<M: StateSample>(to: *mut u8, batch: &[M]) {
    let size = record::<M>() as usize;
    for (k, m) in batch.iter().enumerate() {
        let from = (m as *const M).cast::<u8>();
        // SAFETY: the caller made room for `batch.len()` slots from `to`, none yet
        // written; `from` is the sample's `size` bytes (initialised: no padding, the
        // StateSample contract). The two do not overlap (one is the caller's memory,
        // the other the mapping). The first word is left for the store below.
        unsafe { std::ptr::copy_nonoverlapping(from.add(8), to.add(k * size + 8), size - 8) };
    }
    for (k, m) in batch.iter().enumerate() {
        // SAFETY: the 8-aligned first word of a slot within the room made (as above),
        // reached by no other reference while the writer is borrowed mutably.
        // Release: a reader that sees the word sees the record's other words.
        unsafe { AtomicU64::from_ptr(to.add(k * size).cast::<u64>()) }
            .store(layout_word(m), Ordering::Release);
    }
}

fn as_bytes<M: StateSample>(batch: &[M]) -> &[u8] {
    // SAFETY: the pointer and length describe exactly the memory of `batch` (valid,
    // initialised, borrowed for the returned lifetime); u8 has alignment 1. A
    // StateSample is #[repr(C)] with only u64/f64 fields and no padding (the trait's
    // contract), so every byte is initialised.
    unsafe { std::slice::from_raw_parts(batch.as_ptr().cast::<u8>(), std::mem::size_of_val(batch)) }
}

impl<M: StateSample> Drop for JournalWriter<M> {
    /// Trims the room: a journal closed by its writer is exactly its records.
    fn drop(&mut self) {
        if self.is_mapped() {
            let _ = self.file.set_len(self.len * record::<M>());
        }
    }
}

/// A sample's first word, its layout word.
fn layout_word<M: StateSample>(m: &M) -> u64 {
    // SAFETY: a StateSample is #[repr(C)] of u64/f64 fields only, alignment 8 (the
    // trait's contract), so its first 8 bytes are an initialised, aligned u64.
    unsafe { (m as *const M).cast::<u64>().read() }
}
