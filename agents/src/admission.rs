//! Which states from the network a gateway admits, whatever the transport: a state
//! of one of the run's steps, carrying that step's time, and (realtime) not ahead of
//! the run's clock, since no sender can be ahead of it. Anything else is refused and
//! counted, and never taken as the newest state of its sender (so one forged state
//! cannot make the real ones that follow look old).

use formation_runtime::RunGroup;
use formation_runtime::scenario::Scenario;
use formation_runtime::transport::{StateSample, monotonic_ns};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

/// Realtime: how far ahead of this host's tick a state may be, in steps, beyond the
/// time margin below (the senders' ticks are phased by depth within half a period).
const MARGIN_STEPS: u64 = 2;
/// Realtime: how far ahead of this host's tick a state may be, in wall-clock time:
/// the error of the clock offsets measured at join is well under a millisecond on a
/// LAN, so this leaves room for a host whose clock is off by far more.
const MARGIN_NS: f64 = 50e6;

/// Why a state is refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refusal {
    /// Beyond the run's last step.
    PastTheEnd,
    /// Its time is not its step's (`t0 + step dt`, computed as every agent does).
    WrongTime,
    /// Realtime: ahead of the run's clock.
    AheadOfTheClock,
}

/// The run's steps and, realtime, its clock.
#[derive(Debug, Clone)]
pub struct RunSteps {
    t0: f64,
    dt: f64,
    total: u64,
    clock: Option<RunClock>,
}

/// Realtime: the start instant (CLOCK_MONOTONIC ns, 0 until the run starts) and the
/// wall-clock period of a step.
#[derive(Debug, Clone)]
struct RunClock {
    start_ns: Arc<AtomicU64>,
    period_ns: f64,
}

impl RunSteps {
    /// The steps of `scenario` (deterministic: no clock).
    pub fn of<G: RunGroup>(scenario: &Scenario<G>) -> RunSteps {
        RunSteps {
            t0: scenario.t0,
            dt: scenario.dt,
            total: scenario.steps_total,
            clock: None,
        }
    }

    /// Realtime, paced at `speed`: the clock starts when [`RunSteps::start`] is
    /// called (before, only step 0 and the margin are admitted).
    pub fn paced(mut self, speed: f64) -> RunSteps {
        self.clock = Some(RunClock {
            start_ns: Arc::new(AtomicU64::new(0)),
            period_ns: self.dt / speed * 1e9,
        });
        self
    }

    /// Realtime: the run started at `start_ns` (CLOCK_MONOTONIC) on this host.
    pub fn start(&self, start_ns: u64) {
        if let Some(clock) = &self.clock {
            clock.start_ns.store(start_ns.max(1), Ordering::Relaxed);
        }
    }

    /// One past the run's last step.
    pub fn end(&self) -> u64 {
        self.total + 1
    }

    /// Whether `m` is a state of this run, now.
    pub fn admit<M: StateSample>(&self, m: &M) -> Result<(), Refusal> {
        self.admit_at(m, monotonic_ns())
    }

    fn admit_at<M: StateSample>(&self, m: &M, now_ns: u64) -> Result<(), Refusal> {
        let step = m.step();
        if step > self.total {
            return Err(Refusal::PastTheEnd);
        }
        if m.t().to_bits() != (self.t0 + step as f64 * self.dt).to_bits() {
            return Err(Refusal::WrongTime);
        }
        if let Some(clock) = &self.clock {
            let start = clock.start_ns.load(Ordering::Relaxed);
            let since = if start == 0 {
                0.0
            } else {
                now_ns.saturating_sub(start) as f64
            };
            let tick = ((since + MARGIN_NS) / clock.period_ns).floor() as u64;
            if step > tick + MARGIN_STEPS {
                return Err(Refusal::AheadOfTheClock);
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use formation_runtime::lie::{Se2, Twist};
    use formation_runtime::transport::StateMsg;

    fn steps() -> RunSteps {
        RunSteps {
            t0: 0.5,
            dt: 0.01,
            total: 1000,
            clock: None,
        }
    }

    fn at(step: u64, t: f64) -> StateMsg {
        StateMsg::new(step, t, Se2::new(1.0, 2.0, 0.3), Twist::ZERO)
    }

    #[test]
    fn a_state_of_the_run_is_of_its_steps_at_its_step_time() {
        let s = steps();
        assert_eq!(s.admit(&at(0, 0.5)), Ok(()));
        assert_eq!(s.admit(&at(1000, 0.5 + 1000.0 * 0.01)), Ok(()));
        assert_eq!(
            s.admit(&at(1001, 0.5 + 1001.0 * 0.01)),
            Err(Refusal::PastTheEnd)
        );
        assert_eq!(s.admit(&at(5000, 50.5)), Err(Refusal::PastTheEnd));
        // One ulp off is another time: every agent computes t0 + step dt the same way.
        let t: f64 = 0.5 + 7.0 * 0.01;
        assert_eq!(
            s.admit(&at(7, f64::from_bits(t.to_bits() + 1))),
            Err(Refusal::WrongTime)
        );
        assert_eq!(s.admit(&at(7, 9.0)), Err(Refusal::WrongTime));
    }

    #[test]
    fn realtime_admits_nothing_ahead_of_the_clock() {
        // 10 ms steps at speed 1; the run started at 1 s on the monotonic clock.
        let s = steps().paced(1.0);
        let t = |k: u64| 0.5 + k as f64 * 0.01;
        // Before the start: the first steps within the margin only.
        assert_eq!(s.admit_at(&at(0, t(0)), 0), Ok(()));
        assert_eq!(
            s.admit_at(&at(100, t(100)), 0),
            Err(Refusal::AheadOfTheClock)
        );
        s.start(1_000_000_000);
        // 0.2 s in: tick 20; margin 50 ms = 5 steps, plus 2.
        let now = 1_200_000_000;
        assert_eq!(s.admit_at(&at(20, t(20)), now), Ok(()));
        assert_eq!(s.admit_at(&at(27, t(27)), now), Ok(()));
        assert_eq!(
            s.admit_at(&at(28, t(28)), now),
            Err(Refusal::AheadOfTheClock)
        );
        assert_eq!(
            s.admit_at(&at(900, t(900)), now),
            Err(Refusal::AheadOfTheClock)
        );
        // Faster runs have shorter steps: at speed 4, 0.2 s is tick 80.
        let fast = steps().paced(4.0);
        fast.start(1_000_000_000);
        assert_eq!(fast.admit_at(&at(80, t(80)), now), Ok(()));
        assert_eq!(
            fast.admit_at(&at(103, t(103)), now),
            Err(Refusal::AheadOfTheClock)
        );
    }
}
