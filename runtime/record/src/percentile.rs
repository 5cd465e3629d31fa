//! Percentiles by nearest rank, the one definition used by the monitor's per-edge
//! ages and by the benchmarks.

/// Nearest-rank percentile of `sorted` (ascending): the smallest value with at least
/// a fraction `q` of the samples at or below it; 0 (the default) when empty.
pub fn nearest_rank<T: Copy + Default>(sorted: &[T], q: f64) -> T {
    if sorted.is_empty() {
        return T::default();
    }
    let n = sorted.len();
    let rank = ((q * n as f64).ceil() as usize).clamp(1, n);
    sorted[rank - 1]
}

/// [`nearest_rank`] of an unsorted list (sorted in place); 0 when empty.
pub fn percentile(values: &mut [u64], q: f64) -> u64 {
    values.sort_unstable();
    nearest_rank(values, q)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_picks_the_smallest_value_covering_q() {
        let sorted: Vec<u64> = (1..=1000).collect();
        let at = |q| nearest_rank(&sorted, q);
        assert_eq!(
            (at(0.0), at(0.5), at(0.9), at(0.99), at(0.999), at(1.0)),
            (1, 500, 900, 990, 999, 1000)
        );
        assert_eq!(nearest_rank(&[7], 0.5), 7);
        assert_eq!(nearest_rank::<u64>(&[], 0.5), 0);
        assert_eq!(nearest_rank(&[0.5, 1.5], 0.5), 0.5);
        // Four samples: p50 is the 2nd, p51 already the 3rd.
        assert_eq!(nearest_rank(&[10, 20, 30, 40], 0.5), 20);
        assert_eq!(nearest_rank(&[10, 20, 30, 40], 0.51), 30);
    }

    #[test]
    fn percentile_sorts_first() {
        let mut values = vec![30, 10, 40, 20];
        assert_eq!(percentile(&mut values, 0.5), 20);
        assert_eq!(values, [10, 20, 30, 40]);
        assert_eq!(percentile(&mut [], 0.99), 0);
    }
}
