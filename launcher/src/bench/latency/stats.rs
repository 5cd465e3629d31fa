//! Percentiles of the one-way latencies (nearest rank).

/// Summary of one row, in nanoseconds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Percentiles {
    pub samples: usize,
    pub p50: u64,
    pub p90: u64,
    pub p99: u64,
    pub p999: u64,
    pub max: u64,
}

impl Percentiles {
    pub fn of(mut values: Vec<u64>) -> Percentiles {
        values.sort_unstable();
        Percentiles {
            samples: values.len(),
            p50: rank(&values, 0.50),
            p90: rank(&values, 0.90),
            p99: rank(&values, 0.99),
            p999: rank(&values, 0.999),
            max: values.last().copied().unwrap_or(0),
        }
    }
}

/// Nearest-rank percentile of sorted `values`: the smallest value with at least `q` of the
/// samples at or below it.
fn rank(values: &[u64], q: f64) -> u64 {
    if values.is_empty() {
        return 0;
    }
    let n = values.len();
    let k = ((q * n as f64).ceil() as usize).clamp(1, n);
    values[k - 1]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank() {
        let p = Percentiles::of((1..=1000).rev().collect());
        assert_eq!(
            (p.p50, p.p90, p.p99, p.p999, p.max),
            (500, 900, 990, 999, 1000)
        );
        assert_eq!(p.samples, 1000);
        let one = Percentiles::of(vec![7]);
        assert_eq!((one.p50, one.p999, one.max), (7, 7, 7));
        assert_eq!(Percentiles::of(vec![]).max, 0);
    }
}
