//! The one pseudo-random generator of the project: splitmix64, seedable and
//! reproducible, for generated scenarios and drawn faults (not for cryptography).

/// The splitmix64 generator of Steele, Lea and Flood, "Fast splittable pseudorandom
/// number generators", OOPSLA 2014 (the constants of Vigna's reference C version,
/// <https://prng.di.unimi.it/splitmix64.c>). The same seed always gives the same
/// sequence.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> SplitMix64 {
        SplitMix64(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1), from the top 53 bits.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// `next_u64() % n` as a usize (n >= 1; 0 without a draw when n is 0).
    pub fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.next_u64() % n as u64) as usize
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_reference_sequence() {
        // First outputs for seed 0 of the reference C implementation.
        let mut rng = SplitMix64::new(0);
        assert_eq!(rng.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(rng.next_u64(), 0x6E78_9E6A_A1B9_65F4);
    }

    #[test]
    fn derived_draws_stay_in_range_and_repeat() {
        let mut a = SplitMix64::new(42);
        let mut b = SplitMix64::new(42);
        for _ in 0..1000 {
            let u = a.uniform(-0.3, 0.3);
            assert!((-0.3..0.3).contains(&u), "{u}");
            assert_eq!(u.to_bits(), b.uniform(-0.3, 0.3).to_bits());
            let k = a.below(7);
            assert!(k < 7);
            assert_eq!(k, b.below(7));
        }
        let mut c = SplitMix64::new(42);
        let before = c.clone().next_u64();
        assert_eq!(c.below(0), 0);
        assert_eq!(c.next_u64(), before, "below(0) draws nothing");
    }
}
