//! Reading a journal's slots from its file: which are written, and the records in them.

use super::{StateSample, TransportError, io_error, record};
use std::fs::File;
use std::os::unix::fs::FileExt;
use std::path::Path;

/// Whether slot `i` of `file` is written: its first word is in the file and not zero.
fn is_written(file: &File, size: u64, i: u64) -> std::io::Result<bool> {
    let mut word = [0u8; 8];
    match file.read_exact_at(&mut word, i * size) {
        Ok(()) => Ok(u64::from_ne_bytes(word) != 0),
        Err(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => Ok(false),
        Err(e) => Err(e),
    }
}

/// The journal's records (its written slots from slot 0): the first slot not written
/// in `known..=slots`, where slots below `known` are known to be written and the file
/// has `slots` whole slots. A writer fills slots in order, so the written ones are a
/// prefix and a binary search finds its end in `log2(slots - known)` reads.
pub fn records(file: &File, size: u64, known: u64, slots: u64) -> std::io::Result<u64> {
    let (mut lo, mut hi) = (known.min(slots), slots);
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if is_written(file, size, mid)? {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    Ok(lo)
}

/// Whole slots in `file` now.
pub fn slots_in<M: StateSample>(file: &File, path: &Path) -> Result<u64, TransportError> {
    let bytes = file
        .metadata()
        .map_err(|e| io_error(path, "stat", e))?
        .len();
    Ok(bytes / record::<M>())
}

/// `count` records from slot `from`.
pub fn read_records<M: StateSample>(
    file: &File,
    path: &Path,
    from: u64,
    count: usize,
) -> Result<Vec<M>, TransportError> {
    let mut out = vec![M::default(); count];
    let size = record::<M>();
    // SAFETY: `out` holds `count` initialised samples, that is `count * size` bytes,
    // borrowed mutably only through `bytes` until it is dropped below; u8 has
    // alignment 1. A StateSample has no padding and only u64/f64 fields (the trait's
    // contract), for which every bit pattern is valid, so any bytes written keep it
    // valid.
    let bytes = unsafe {
        std::slice::from_raw_parts_mut(out.as_mut_ptr().cast::<u8>(), count * size as usize)
    };
    file.read_exact_at(bytes, from * size)
        .map_err(|e| io_error(path, "read", e))?;
    Ok(out)
}
