//! Where two `trajectory.csv` files first differ: the line, the step, the agent, the
//! column and both values (a realtime run against its replay).

use super::csv::HEADER;
use formation_core::bounded_read::{Bound, BoundedLines, ReadError};
use std::path::Path;

/// The first place two trajectory files differ.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Difference {
    /// 1-based line number, the same in both files.
    pub line: u64,
    /// The row's step and agent (as the first file has them; empty for the header or
    /// past the end).
    pub step: String,
    pub id: String,
    /// The column's name, or `end of file` where one file has fewer lines.
    pub column: String,
    pub first: String,
    pub second: String,
}

impl std::fmt::Display for Difference {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "line {}: step {}, {}, column {}: {} vs {}",
            self.line, self.step, self.id, self.column, self.first, self.second
        )
    }
}

/// Reads both files line by line (never whole, each within `bound`: see
/// [`trajectory_bound`](super::csv_read::trajectory_bound)) and returns their first
/// difference, or `None` if they are byte for byte the same.
pub fn first_difference(
    first: &Path,
    second: &Path,
    bound: Bound,
) -> Result<Option<Difference>, ReadError> {
    let (mut a, mut b) = (
        BoundedLines::open(first, bound)?,
        BoundedLines::open(second, bound)?,
    );
    let columns: Vec<&str> = HEADER.split(',').collect();
    let mut line = 0;
    loop {
        line += 1;
        let (la, lb) = (
            a.next_raw()?.unwrap_or_default(),
            b.next_raw()?.unwrap_or_default(),
        );
        let (na, nb) = (la.len(), lb.len());
        if na == 0 && nb == 0 {
            return Ok(None);
        }
        if la == lb {
            continue;
        }
        let text = |v: &[u8]| {
            String::from_utf8_lossy(v)
                .trim_end_matches('\n')
                .to_string()
        };
        let (ta, tb) = (text(&la), text(&lb));
        let (fa, fb): (Vec<&str>, Vec<&str>) = (ta.split(',').collect(), tb.split(',').collect());
        let at = |i: usize, f: &[&str]| f.get(i).copied().unwrap_or("").to_string();
        let (step, id) = if line == 1 {
            (String::new(), String::new())
        } else {
            (at(0, &fa), at(2, &fa))
        };
        let difference = |column: String, first: String, second: String| Difference {
            line,
            step: step.clone(),
            id: id.clone(),
            column,
            first,
            second,
        };
        if na == 0 || nb == 0 {
            let shown = |t: String, n: usize| if n == 0 { "(none)".to_string() } else { t };
            return Ok(Some(difference(
                "end of file".to_string(),
                shown(ta, na),
                shown(tb, nb),
            )));
        }
        let width = fa.len().max(fb.len());
        let i = (0..width)
            .find(|&i| fa.get(i) != fb.get(i))
            .unwrap_or(width.saturating_sub(1));
        let column = columns
            .get(i)
            .map_or(format!("{}", i + 1), |c| c.to_string());
        let column = if line == 1 {
            "header".to_string()
        } else {
            column
        };
        let (first, second) = if line == 1 || i >= fa.len().min(fb.len()) {
            (ta, tb)
        } else {
            (at(i, &fa), at(i, &fb))
        };
        return Ok(Some(difference(column, first, second)));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pair(a: &str, b: &str) -> Option<Difference> {
        let dir = tempfile::tempdir().expect("dir");
        let (pa, pb) = (dir.path().join("a.csv"), dir.path().join("b.csv"));
        std::fs::write(&pa, a).expect("a");
        std::fs::write(&pb, b).expect("b");
        first_difference(&pa, &pb, Bound::csv("the trajectory", 10)).expect("read")
    }

    const ROWS: &str = "step,t,id,x,y,theta,vx,vy,omega\n0,0,reference,0,0,1,1,0,-0.15\n\
                        0,0,v1,-4,4,0.3,0.1,0.2,0.3\n";

    #[test]
    fn identical_files_have_no_difference() {
        assert_eq!(pair(ROWS, ROWS), None);
    }

    #[test]
    fn the_first_differing_field_is_named_with_its_row() {
        let other = ROWS.replace("0.1,0.2,0.3", "0.1,0.25,0.3");
        let d = pair(ROWS, &other).expect("a difference");
        assert_eq!(
            (d.line, d.step.as_str(), d.id.as_str(), d.column.as_str()),
            (3, "0", "v1", "vy")
        );
        assert_eq!((d.first.as_str(), d.second.as_str()), ("0.2", "0.25"));
        assert_eq!(d.to_string(), "line 3: step 0, v1, column vy: 0.2 vs 0.25");
    }

    #[test]
    fn a_shorter_file_ends_first() {
        let short: String = ROWS.lines().take(2).map(|l| format!("{l}\n")).collect();
        let d = pair(ROWS, &short).expect("a difference");
        assert_eq!((d.line, d.column.as_str()), (3, "end of file"));
        assert_eq!(d.second, "(none)");
    }

    #[test]
    fn a_line_over_the_bound_is_an_error_naming_the_file_and_the_line() {
        let dir = tempfile::tempdir().expect("dir");
        let (pa, pb) = (dir.path().join("a.csv"), dir.path().join("b.csv"));
        std::fs::write(&pa, ROWS).expect("a");
        let long = format!("{ROWS}{}\n", "9".repeat(9000));
        std::fs::write(&pb, long).expect("b");
        let e = first_difference(&pa, &pb, Bound::csv("the trajectory", 10)).expect_err("long");
        assert!(
            e.to_string()
                .contains("b.csv:4: a line longer than the limit of 8192"),
            "{e}"
        );
    }
}
