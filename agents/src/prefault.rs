//! Memory a loop will fill, first touched before the loop starts: a run's first
//! steps then take no page faults for it (at 600 steps the faults of a vehicle's
//! buffers were a fifth of its loop's CPU; BENCHMARKS.md, "The deterministic
//! pipeline against its floor").

use std::mem::MaybeUninit;

/// An empty vector with room for `capacity` items, its memory already written
/// (zeroed), so that pushing up to `capacity` items neither reallocates nor faults.
pub fn vec<T: Copy>(capacity: usize) -> Vec<T> {
    let mut v = Vec::with_capacity(capacity);
    v.spare_capacity_mut().fill(MaybeUninit::zeroed());
    // The writes are the point: keep them though nothing reads them.
    std::hint::black_box(v.spare_capacity_mut());
    v
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_prefaulted_vector_is_empty_with_its_room() {
        let v = super::vec::<[u64; 13]>(2048);
        assert!(v.is_empty());
        assert!(v.capacity() >= 2048);
    }
}
