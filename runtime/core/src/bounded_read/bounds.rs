//! How much of each kind of file is read back (README, "Files read back"). A bound
//! is far above what the largest run this project allows writes, and far below what
//! would exhaust a machine's memory: a file over it is not one of this project's.

const MIB: u64 = 1024 * 1024;

/// What a file holds (for the messages: "cannot read {what}", "... for {what}") and
/// the most bytes, and for a CSV the longest line, read from it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Bound {
    pub what: &'static str,
    pub max_bytes: u64,
    /// The longest line (without its end) of a file read line by line (`None`: no
    /// bound but `max_bytes`).
    pub max_line: Option<usize>,
}

impl Bound {
    /// A file read whole.
    pub const fn whole(what: &'static str, max_bytes: u64) -> Bound {
        Bound {
            what,
            max_bytes,
            max_line: None,
        }
    }

    /// A run's CSV file of `rows` rows after its header (`trajectory.csv`,
    /// `inputs.csv`: one row per agent per step), each line at most [`MAX_CSV_LINE`]
    /// bytes: scaled to the run, so that the largest run's file is read and a file
    /// of another size is refused at once.
    pub fn csv(what: &'static str, rows: u64) -> Bound {
        Bound {
            what,
            max_bytes: rows.saturating_add(1).saturating_mul(MAX_CSV_LINE as u64),
            max_line: Some(MAX_CSV_LINE),
        }
    }
}

/// A scenario file: 16 MiB (a generated 10,000-vehicle scenario is about 1.6 MB, and
/// 16 MiB describe about 100,000 vehicles).
pub const SCENARIO: Bound = Bound::whole("the scenario file", 16 * MIB);

/// The run plan a launcher hands its agents (the validated scenario as JSON, a few
/// times the TOML at most): 64 MiB.
pub const RUN_PLAN: Bound = Bound::whole("the run plan", 64 * MIB);

/// `report.json`: 256 MiB. A report takes about 450 bytes per vehicle after
/// `simulate` and under 2.5 KB after a launch (supervision, latencies, hosts): the
/// 100,000 vehicles of the largest scenario fit.
pub const REPORT: Bound = Bound::whole("the run's report", 256 * MIB);

/// `run.json` (one entry of a few hundred bytes per agent): 64 MiB.
pub const RUN_FILE: Bound = Bound::whole("the run file", 64 * MIB);

/// The supervisor's record (`supervision.json`, and its live copy under `journal/`):
/// one entry per agent and per fault, 64 MiB.
pub const SUPERVISION: Bound = Bound::whole("the supervisor's record", 64 * MIB);

/// A gateway's counts (`gateway.json`), a launcher's timings (`launch.json`) and an
/// agent's CPU record: a few numbers each, 1 MiB.
pub const SMALL_RECORD: Bound = Bound::whole("the record", MIB);

/// The longest line of a run's CSV file (without its end): 8 KiB. The longest number
/// Rust writes in shortest round-trip form is 327 bytes (a negative subnormal with
/// 17 digits, written without an exponent), an SE(3) row has 14 of them (t and 13
/// columns) besides its step and an id of at most 64 bytes: under 4,700 bytes.
pub const MAX_CSV_LINE: usize = 8 * 1024;

/// How much of the end of an agent's log is read to show why it failed: 64 KiB.
pub const LOG_TAIL: u64 = 64 * 1024;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_longest_number_rust_writes_fits_the_csv_line_bound_fourteen_times() {
        let longest = [
            -f64::MIN_POSITIVE,
            -5e-324,
            -2.225073858507201e-308,
            f64::MIN,
        ]
        .iter()
        .map(|v| v.to_string().len())
        .max()
        .unwrap_or(0);
        assert!(longest <= 327, "{longest}");
        assert!(20 + 64 + 14 * longest + 16 < MAX_CSV_LINE);
    }

    #[test]
    fn a_csv_bound_scales_with_its_rows_and_saturates() {
        assert_eq!(Bound::csv("x", 0).max_bytes, MAX_CSV_LINE as u64);
        assert_eq!(Bound::csv("x", 9).max_bytes, 10 * MAX_CSV_LINE as u64);
        assert_eq!(Bound::csv("x", u64::MAX).max_bytes, u64::MAX);
    }
}
