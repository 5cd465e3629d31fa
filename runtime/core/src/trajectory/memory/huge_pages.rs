//! Huge pages for a run's big records: the kernel's transparent huge pages, asked for
//! with `madvise(MADV_HUGEPAGE)` on the buffer before it is first written.
//!
//! A record is written once from end to end as a run goes (agents x steps), so each
//! of its 4 KiB pages costs a page fault on first touch; a 2 MiB page costs one fault
//! for 512 of them (`formation bench plant`'s record floor, a record allocated and
//! written once, is what this shortens: BENCHMARKS.md, "Vehicles with bodies"). Where the kernel gives no huge pages (`transparent_hugepage` set to
//! `never`, a kernel without them) the advice fails and nothing changes: it is advice
//! only, and never changes what the memory holds.

/// Records smaller than this are left as they are (a huge page would be mostly
/// empty).
const AT_LEAST: usize = 4 << 20;

/// Asks for huge pages under the spare capacity of `v` (from its start to its
/// capacity), if it is large enough; any error is ignored (the advice is optional).
pub fn advise<T>(v: &mut Vec<T>) {
    let bytes = v.capacity().saturating_mul(size_of::<T>());
    if bytes < AT_LEAST {
        return;
    }
    let page = rustix::param::page_size();
    let start = v.as_mut_ptr() as usize;
    let aligned = start.next_multiple_of(page);
    let len = (start + bytes).saturating_sub(aligned) / page * page;
    // SAFETY: `[aligned, aligned + len)` lies within the vector's own allocation (its
    // capacity, rounded inwards to whole pages), which nothing else references;
    // MADV_HUGEPAGE changes only how the kernel backs those pages, never their
    // contents, so no Rust invariant depends on the call.
    let _ = unsafe {
        rustix::mm::madvise(
            aligned as *mut core::ffi::c_void,
            len,
            rustix::mm::Advice::LinuxHugepage,
        )
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The `THPeligible` line of the mapping of `/proc/self/smaps` that holds `addr`.
    fn eligible(addr: usize) -> Option<bool> {
        let smaps = std::fs::read_to_string("/proc/self/smaps").ok()?;
        let mut inside = false;
        for line in smaps.lines() {
            if let Some((lo, hi)) = mapping_range(line) {
                inside = (lo..hi).contains(&addr);
            } else if let Some(v) = line.strip_prefix("THPeligible:").filter(|_| inside) {
                return Some(v.trim() == "1");
            }
        }
        None
    }

    /// The address range of a mapping's first line (`lo-hi perms ...`).
    fn mapping_range(line: &str) -> Option<(usize, usize)> {
        let (lo, hi) = line.split_once(' ')?.0.split_once('-')?;
        Some((
            usize::from_str_radix(lo, 16).ok()?,
            usize::from_str_radix(hi, 16).ok()?,
        ))
    }

    #[test]
    fn a_big_record_is_eligible_for_huge_pages_and_holds_what_is_written() {
        let len = (16 << 20) / size_of::<u64>();
        let mut v: Vec<u64> = Vec::with_capacity(len);
        advise(&mut v);
        v.extend(0..len as u64);
        assert!(v.iter().enumerate().all(|(i, &x)| x == i as u64));
        let thp = std::fs::read_to_string("/sys/kernel/mm/transparent_hugepage/enabled");
        // A process may have them switched off for itself (prctl PR_SET_THP_DISABLE).
        let off_here = std::fs::read_to_string("/proc/self/status")
            .is_ok_and(|s| s.lines().any(|l| l.replace(' ', "") == "THP_enabled:\t0"));
        match thp {
            // Only where the kernel offers them to a region that asks: `[madvise]` or
            // `[always]` (then every region is eligible, asked or not).
            Ok(mode) if !mode.contains("[never]") && !off_here => {
                let middle = v.as_ptr() as usize + len * size_of::<u64>() / 2;
                assert_eq!(eligible(middle), Some(true), "transparent_hugepage: {mode}");
            }
            _ => eprintln!("no transparent huge pages here: only the contents are checked"),
        }
    }
}
