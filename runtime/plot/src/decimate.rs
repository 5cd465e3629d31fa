//! Which steps a line is drawn through: evenly spaced, bounded in number, always with
//! the first step, the last step and the steps the figure needs (tf).

/// The most points a line ever gets.
pub const MAX_POINTS: usize = 2000;
/// The fewest points a line gets when many lines share a panel.
pub const MIN_POINTS: usize = 60;

/// Points per line when `lines` lines share a panel allowed about `panel_points` points in all.
pub fn budget(lines: usize, panel_points: usize) -> usize {
    (panel_points / lines.max(1)).clamp(MIN_POINTS, MAX_POINTS)
}

/// Steps `0 .. len` to draw: about `max_points` evenly spaced ones, plus the first,
/// the last and every in-range step of `keep`, sorted and without repeats (at most
/// `max_points.max(2) + keep.len()` in all).
pub fn steps(len: usize, max_points: usize, keep: &[usize]) -> Vec<usize> {
    if len == 0 {
        return Vec::new();
    }
    let last = len - 1;
    let mut out: Vec<usize> = if len <= max_points.max(2) {
        (0..len).collect()
    } else {
        let m = max_points.max(2) as u128;
        (0..m)
            .map(|i| (i * last as u128 / (m - 1)) as usize)
            .collect()
    };
    out.extend(keep.iter().copied().filter(|&s| s < len));
    out.push(0);
    out.push(last);
    out.sort_unstable();
    out.dedup();
    out
}

/// Steps spread evenly over `0 .. len` for `count` markers, without the first and
/// last step (those are drawn on their own); at most `count` of them.
pub fn marker_steps(len: usize, count: usize) -> Vec<usize> {
    if len < 3 || count == 0 {
        return Vec::new();
    }
    let last = len - 1;
    let mut out: Vec<usize> = (1..=count)
        .map(|i| (i as u128 * last as u128 / (count as u128 + 1)) as usize)
        .collect();
    out.retain(|&s| s > 0 && s < last);
    out.dedup();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_first_tf_and_last_and_bounds_the_count() {
        for (len, tf) in [
            (1_000_001, 500_000),
            (2_000_001, 1_234_567),
            (7_919, 3_001),
            (2_003, 1_001),
        ] {
            let s = steps(len, MAX_POINTS, &[tf]);
            assert_eq!(s.first(), Some(&0));
            assert_eq!(s.last(), Some(&(len - 1)));
            assert!(s.binary_search(&tf).is_ok(), "tf kept for len {len}");
            assert!(s.len() <= MAX_POINTS + 1, "{} points", s.len());
            assert!(s.len() >= MAX_POINTS - 1);
            assert!(s.windows(2).all(|w| w[0] < w[1]), "strictly increasing");
            let gaps: Vec<usize> = s.windows(2).map(|w| w[1] - w[0]).collect();
            let (lo, hi) = (gaps.iter().min(), gaps.iter().max());
            assert!(
                hi.zip(lo)
                    .is_some_and(|(h, l)| *h <= 2 * (len / MAX_POINTS) + 2 && *l >= 1)
            );
        }
    }

    #[test]
    fn short_runs_keep_every_step() {
        assert_eq!(steps(5, 2000, &[2, 99]), vec![0, 1, 2, 3, 4]);
        assert_eq!(steps(1, 2000, &[0]), vec![0]);
        assert!(steps(0, 2000, &[0]).is_empty());
        assert_eq!(
            steps(10, 0, &[]),
            vec![0, 9],
            "a budget below two still has both ends"
        );
    }

    #[test]
    fn budgets_shrink_with_many_lines_within_bounds() {
        assert_eq!(budget(3, 200_000), MAX_POINTS);
        assert_eq!(budget(1025, 200_000), 195);
        assert_eq!(budget(1_000_000, 1000), MIN_POINTS);
        assert_eq!(budget(0, 10), MIN_POINTS);
    }

    #[test]
    fn markers_are_interior_and_evenly_spread() {
        assert_eq!(marker_steps(101, 4), vec![20, 40, 60, 80]);
        assert_eq!(marker_steps(3, 10), vec![1]);
        assert!(marker_steps(2, 10).is_empty());
        assert!(marker_steps(100, 0).is_empty());
    }
}
