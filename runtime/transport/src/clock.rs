//! The clock stamped into every sample: CLOCK_MONOTONIC in nanoseconds.

use rustix::time::{ClockId, clock_gettime};

/// Nanoseconds of `CLOCK_MONOTONIC` (system-wide, so comparable between processes of one boot).
pub fn monotonic_ns() -> u64 {
    // CLOCK_MONOTONIC cannot fail on Linux (rustix reads it through the vDSO).
    let ts = clock_gettime(ClockId::Monotonic);
    (ts.tv_sec as u64) * 1_000_000_000 + ts.tv_nsec as u64
}

/// CLOCK_REALTIME in ns since the epoch: the clock hosts share (through NTP or PTP),
/// on which instants and send stamps cross hosts.
pub fn realtime_ns() -> u64 {
    let ts = clock_gettime(ClockId::Realtime);
    (ts.tv_sec as u64) * 1_000_000_000 + ts.tv_nsec as u64
}

/// CLOCK_REALTIME minus CLOCK_MONOTONIC now (ns): adding it turns a monotonic
/// instant of this host into a realtime one.
pub fn realtime_minus_monotonic_ns() -> i64 {
    let a = monotonic_ns();
    let r = realtime_ns();
    let b = monotonic_ns();
    r as i64 - (a / 2 + b / 2) as i64
}
