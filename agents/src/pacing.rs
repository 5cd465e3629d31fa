//! Realtime pacing: step i of an agent at depth d starts at
//! `start + i * dt / speed + d * phase` on CLOCK_MONOTONIC.
//!
//! The small per-depth phase lets a parent's sample of step i arrive before its
//! children evaluate step i, so that in the usual case no extrapolation is needed.

use formation_runtime::RunGroup;
use formation_runtime::scenario::Scenario;
use formation_runtime::transport::monotonic_ns;
use rustix::io::Errno;
use rustix::thread::{ClockId, clock_nanosleep_absolute};
use rustix::time::Timespec;

use crate::config::AgentConfig;

/// Upper bound of the per-depth phase offset.
const MAX_PHASE_NS: u64 = 200_000;

#[derive(Debug, Clone, Copy)]
pub struct Pacer {
    start_ns: u64,
    period_ns: f64,
    offset_ns: u64,
}

impl Pacer {
    pub fn new<G: RunGroup>(
        config: &AgentConfig,
        scenario: &Scenario<G>,
        start_ns: u64,
        depth: usize,
    ) -> Pacer {
        let period_ns = scenario.dt / config.speed * 1e9;
        // Keep the whole tree's phases within half a period.
        let levels = (scenario.depth() + 1) as f64;
        let phase = (period_ns * 0.5 / levels).min(MAX_PHASE_NS as f64);
        Pacer {
            start_ns,
            period_ns,
            offset_ns: (phase * depth as f64) as u64,
        }
    }

    /// Wall-clock period of one step in ns.
    pub fn period_ns(&self) -> f64 {
        self.period_ns
    }

    /// CLOCK_MONOTONIC instant at which step `step` is evaluated.
    pub fn tick_ns(&self, step: u64) -> u64 {
        self.start_ns + (step as f64 * self.period_ns) as u64 + self.offset_ns
    }

    /// The newest step whose tick has passed at `now_ns`, if any.
    pub fn due_step(&self, now_ns: u64) -> Option<u64> {
        let since = now_ns.checked_sub(self.start_ns + self.offset_ns)?;
        Some((since as f64 / self.period_ns).floor() as u64)
    }

    /// Sleeps (absolute, on CLOCK_MONOTONIC) until step `step`'s tick.
    pub fn sleep_until_tick(&self, step: u64) {
        sleep_until(self.tick_ns(step));
    }
}

/// clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME) until `deadline_ns`.
pub fn sleep_until(deadline_ns: u64) {
    if monotonic_ns() >= deadline_ns {
        return;
    }
    let ts = Timespec {
        tv_sec: (deadline_ns / 1_000_000_000) as i64,
        tv_nsec: (deadline_ns % 1_000_000_000) as i64,
    };
    while let Err(Errno::INTR) = clock_nanosleep_absolute(ClockId::Monotonic, &ts) {}
}
