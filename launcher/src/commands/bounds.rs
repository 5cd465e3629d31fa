//! The documented ranges of the commands' numeric flags, as clap value parsers: a
//! value outside its range is a usage error (exit 2) naming the flag, the value and
//! the range, before anything runs. The ranges keep every derived time finite and
//! representable (`Duration` holds at most about 1.8e19 s; a wait of a day is longer
//! than any run here needs).

/// The longest wait a flag may ask for, in seconds: one day.
pub const MAX_WAIT_S: f64 = 86_400.0;
/// The slowest and fastest realtime speeds (scenario seconds per wall-clock second):
/// at 0.001 a 10 s scenario lasts 2.8 hours; beyond 1000 a 100 Hz run's ticks are
/// 10 us apart, below what the processes can keep.
pub const SPEED_RANGE: (f64, f64) = (1e-3, 1e3);

/// `--speed`: a number in [`SPEED_RANGE`].
pub fn speed(text: &str) -> Result<f64, String> {
    let (lo, hi) = SPEED_RANGE;
    let v = number(text)?;
    if (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(format!("expected a speed from {lo} to {hi}"))
    }
}

/// A wait in seconds: more than 0, at most [`MAX_WAIT_S`].
pub fn wait_seconds(text: &str) -> Result<f64, String> {
    let v = number(text)?;
    if v > 0.0 && v <= MAX_WAIT_S {
        Ok(v)
    } else {
        Err(format!(
            "expected a number of seconds above 0 and at most {MAX_WAIT_S} (a day)"
        ))
    }
}

fn number(text: &str) -> Result<f64, String> {
    let v: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("{text:?} is not a number"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("{text:?} is not a finite number"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_outside_their_range_are_refused() {
        assert_eq!(speed("1"), Ok(1.0));
        assert_eq!(speed("0.001"), Ok(0.001));
        for bad in ["0", "-1", "1e-300", "1e4", "nan", "inf", "fast"] {
            assert!(speed(bad).is_err(), "{bad}");
        }
        assert_eq!(wait_seconds("30"), Ok(30.0));
        assert_eq!(wait_seconds("86400"), Ok(86_400.0));
        for bad in ["0", "-5", "1e20", "86401", "NaN", "soon"] {
            assert!(wait_seconds(bad).is_err(), "{bad}");
        }
    }
}
