//! Memory a loop will fill, first touched before the loop starts: a run's first
//! steps then take no page faults for it (at 600 steps the faults of a vehicle's
//! buffers were a fifth of its loop's CPU; BENCHMARKS.md, "The deterministic
//! pipeline against its floor").

use crate::Mode;
use formation_runtime::transport::Appends;
use std::mem::MaybeUninit;

/// An empty vector with room for `capacity` items, its memory already written
/// (zeroed), so that pushing up to `capacity` items neither reallocates nor faults.
/// Ask for no more than the loop can fill (see [`states_of_run`]): every page asked
/// for is touched.
pub fn vec<T: Copy>(capacity: usize) -> Vec<T> {
    let mut v = Vec::with_capacity(capacity);
    v.spare_capacity_mut().fill(MaybeUninit::zeroed());
    // The writes are the point: keep them though nothing reads them.
    std::hint::black_box(v.spare_capacity_mut());
    v
}

/// At most `room` states, and no more than a run of `steps_total` steps has
/// (`steps_total + 1`): a short run's buffers are no larger than it.
pub fn states_of_run(room: usize, steps_total: u64) -> usize {
    usize::try_from(steps_total.saturating_add(1)).map_or(room, |states| room.min(states))
}

/// Samples a publisher of `max_batch` states per sample sends in a run of
/// `steps_total` steps, at most (each step's state in a sample of its own in realtime,
/// batches of up to `max_batch` in deterministic runs).
pub fn samples_of_run(max_batch: usize, steps_total: u64) -> usize {
    states_of_run(usize::MAX, steps_total).div_ceil(max_batch.max(1))
}

/// States of an agent's journal mapped and first touched before its loop: the whole
/// run up to [`JOURNAL_STATES`] (a longer run's later pages fault as it goes).
pub fn journal_states(steps_total: u64) -> u64 {
    states_of_run(JOURNAL_STATES, steps_total) as u64
}

/// How an agent's journal is appended to: mapped (no system call per append) where
/// its pages are present before the loop or come slowly, `pwrite`s where a loop
/// would fault page after page. A realtime run's journal gains a page every 39 ticks
/// (SE(2)), and a deterministic run of at most [`JOURNAL_STATES`] states has all of
/// its pages made present before the start: mapped. A longer deterministic run writes
/// thousands of pages as fast as it can, and a mapped page's first store costs more
/// than a `write`'s fresh page (at 100,000 steps 2,575 faults and 511 against 303 ns a
/// step per vehicle; BENCHMARKS.md, "The journal mapped").
pub fn journal_appends(mode: Mode, steps_total: u64) -> Appends {
    match mode {
        Mode::Realtime => Appends::Mapped,
        Mode::Deterministic if steps_total < JOURNAL_STATES as u64 => Appends::Mapped,
        Mode::Deterministic => Appends::Written,
    }
}

/// At most this many states of a journal are touched before the start (104 KiB of
/// an SE(2) run: a few pages per agent, so that a start-up of a thousand agents does
/// not write a hundred megabytes of page cache first).
pub const JOURNAL_STATES: usize = 1024;

#[cfg(test)]
mod tests {
    #[test]
    fn a_prefaulted_vector_is_empty_with_its_room() {
        let v = super::vec::<[u64; 13]>(2048);
        assert!(v.is_empty());
        assert!(v.capacity() >= 2048);
    }

    #[test]
    fn a_journal_is_mapped_where_its_pages_come_before_the_start_or_slowly() {
        use super::{Appends, JOURNAL_STATES, Mode, journal_appends};
        let short = JOURNAL_STATES as u64 - 1;
        assert_eq!(journal_appends(Mode::Deterministic, 600), Appends::Mapped);
        assert_eq!(journal_appends(Mode::Deterministic, short), Appends::Mapped);
        assert_eq!(
            journal_appends(Mode::Deterministic, short + 1),
            Appends::Written
        );
        assert_eq!(journal_appends(Mode::Realtime, 100_000), Appends::Mapped);
    }

    #[test]
    fn a_short_run_asks_for_its_states_only() {
        assert_eq!(super::states_of_run(2048, 600), 601);
        assert_eq!(super::states_of_run(2048, 100_000), 2048);
        assert_eq!(super::states_of_run(512, u64::MAX), 512);
    }
}
