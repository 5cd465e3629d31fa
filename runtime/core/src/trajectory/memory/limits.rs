//! How much memory this process may still use, under each limit that applies: its
//! soft address-space limit (RLIMIT_AS) minus its current size (VmSize), its cgroup v2
//! `memory.max` minus `memory.current` (for its cgroup and every ancestor), and the
//! machine's `MemAvailable`. Children (the agents of `launch`) inherit the first two.

use std::path::Path;

/// What one limit leaves for the run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Limit {
    /// Which limit, in words for a message.
    pub what: &'static str,
    /// Bytes left under it.
    pub bytes: u64,
}

/// Every limit that applies to this process now (none that cannot be read).
pub fn limits() -> Vec<Limit> {
    let mut out = Vec::new();
    if let Some(bytes) = address_space_left() {
        out.push(Limit {
            what: "the address-space limit (RLIMIT_AS)",
            bytes,
        });
    }
    if let Some(bytes) = cgroup_left() {
        out.push(Limit {
            what: "the cgroup memory limit (memory.max)",
            bytes,
        });
    }
    let meminfo = std::fs::read_to_string("/proc/meminfo").unwrap_or_default();
    if let Some(bytes) = mem_available(&meminfo) {
        out.push(Limit {
            what: "the machine's available memory (MemAvailable)",
            bytes,
        });
    }
    out
}

fn address_space_left() -> Option<u64> {
    let soft = rustix::process::getrlimit(rustix::process::Resource::As).current?;
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let used = kib_field(&status, "VmSize:")?;
    Some(soft.saturating_sub(used))
}

fn cgroup_left() -> Option<u64> {
    let membership = std::fs::read_to_string("/proc/self/cgroup").ok()?;
    let path = cgroup_v2_path(&membership)?;
    let mut dir = Path::new("/sys/fs/cgroup").join(path.trim_start_matches('/'));
    let mut tightest: Option<u64> = None;
    loop {
        let read = |name: &str| std::fs::read_to_string(dir.join(name)).ok();
        if let (Some(max), Some(current)) = (read("memory.max"), read("memory.current")) {
            if let (Some(max), Ok(current)) = (memory_max(&max), current.trim().parse::<u64>()) {
                let left = max.saturating_sub(current);
                tightest = Some(tightest.map_or(left, |t| t.min(left)));
            }
        }
        if dir == Path::new("/sys/fs/cgroup") || !dir.pop() {
            break;
        }
    }
    tightest
}

/// The cgroup v2 path of `/proc/self/cgroup` (its `0::PATH` line).
pub(super) fn cgroup_v2_path(membership: &str) -> Option<&str> {
    membership.lines().find_map(|l| l.strip_prefix("0::"))
}

/// A `memory.max` value: bytes, or None for "max" (no limit).
pub(super) fn memory_max(text: &str) -> Option<u64> {
    text.trim().parse().ok()
}

/// `MemAvailable` of `/proc/meminfo`, in bytes.
pub(super) fn mem_available(meminfo: &str) -> Option<u64> {
    kib_field(meminfo, "MemAvailable:")
}

/// A `KEY: N kB` line of a /proc file, in bytes.
fn kib_field(text: &str, key: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with(key))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib.saturating_mul(1024))
}
