//! Memory a loop will fill, first touched before the loop starts: a run's first
//! steps then take no page faults for it (at 600 steps the faults of a vehicle's
//! buffers were a fifth of its loop's CPU; BENCHMARKS.md, "The deterministic
//! pipeline against its floor").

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

#[cfg(test)]
mod tests {
    #[test]
    fn a_prefaulted_vector_is_empty_with_its_room() {
        let v = super::vec::<[u64; 13]>(2048);
        assert!(v.is_empty());
        assert!(v.capacity() >= 2048);
    }

    #[test]
    fn a_short_run_asks_for_its_states_only() {
        assert_eq!(super::states_of_run(2048, 600), 601);
        assert_eq!(super::states_of_run(2048, 100_000), 2048);
        assert_eq!(super::states_of_run(512, u64::MAX), 512);
    }
}
