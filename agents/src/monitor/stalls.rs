//! Stall detection: an agent whose stream goes quiet while it has what it needs
//! (realtime: 5 dt without a sample; deterministic: its input is ahead of it and it
//! published nothing for the supervision's stall timeout).

use std::time::{Duration, Instant};

#[derive(Debug, Clone, Copy, Default)]
pub struct StallClock {
    last_progress: Option<Instant>,
    stalled_since: Option<Instant>,
    pub stalls: u32,
    pub stalled: Duration,
}

impl StallClock {
    /// The agent published something.
    pub fn progressed(&mut self, now: Instant) {
        if let Some(since) = self.stalled_since.take() {
            self.stalled += now - since;
        }
        self.last_progress = Some(now);
    }

    /// The agent could have published (it has input) but did not: is it past `limit`?
    pub fn idle(&mut self, now: Instant, limit: Duration) {
        let last = *self.last_progress.get_or_insert(now);
        if self.stalled_since.is_none() && now - last > limit {
            self.stalled_since = Some(last + limit);
            self.stalls += 1;
        }
    }

    /// Ends the run: an ongoing stall counts until `now`.
    pub fn finish(&mut self, now: Instant) {
        if let Some(since) = self.stalled_since.take() {
            self.stalled += now - since;
        }
    }
}
