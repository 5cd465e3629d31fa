//! Scenario time as MCAP time: unsigned nanoseconds, `round(t * 1e9)`, for the
//! records' log and publish times and the messages' timestamps. A scenario whose
//! times fall outside `[0, 2^32)` seconds (a negative `t0`) cannot be recorded.

use super::McapError;
use foxglove::messages::Timestamp;

/// The largest scenario time a record holds: a timestamp's seconds are a `u32`.
const LIMIT_S: f64 = 4_294_967_296.0;

/// Refuses a scenario whose steps `t0 ..= t_end` do not all have an MCAP time.
pub fn check_span(t0: f64, t_end: f64) -> Result<(), McapError> {
    if (0.0..LIMIT_S).contains(&t0) && (0.0..LIMIT_S).contains(&t_end) {
        Ok(())
    } else {
        Err(McapError::TimeOutOfRange { t0, t_end })
    }
}

/// `round(t * 1e9)`; `t` must be within the span [`check_span`] accepted.
pub fn nanos(t: f64) -> u64 {
    // In range (checked up front), so the conversion neither saturates nor wraps.
    (t * 1e9).round() as u64
}

/// The timestamp of `nanos` nanoseconds.
pub fn timestamp(nanos: u64) -> Timestamp {
    let sec = u32::try_from(nanos / 1_000_000_000).unwrap_or(u32::MAX);
    Timestamp::new(sec, (nanos % 1_000_000_000) as u32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scenario_seconds_become_rounded_nanoseconds() {
        assert_eq!(nanos(0.0), 0);
        assert_eq!(nanos(0.1 + 0.2), 300_000_000);
        assert_eq!(nanos(2.0), 2_000_000_000);
        let t = timestamp(nanos(3.25));
        assert_eq!((t.sec(), t.nsec()), (3, 250_000_000));
    }

    #[test]
    fn negative_or_huge_times_are_refused() {
        assert!(check_span(0.0, 10.0).is_ok());
        let e = check_span(-1.0, 10.0).expect_err("negative t0");
        assert!(e.is_bad_input());
        assert!(e.to_string().contains("t0 = -1"), "{e}");
        assert!(check_span(0.0, 5e9).is_err());
    }
}
