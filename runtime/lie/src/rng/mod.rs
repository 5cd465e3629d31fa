//! The one pseudo-random generator of the project: splitmix64, seedable and
//! reproducible, for generated scenarios and drawn faults (not for cryptography).

pub mod ziggurat;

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
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1), from the top 53 bits.
    pub fn unit(&mut self) -> f64 {
        unit_of(self.next_u64())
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

/// Random bits as a pure function of `words` (a counter-based generator): each word is
/// mixed in with splitmix64's finaliser, so that the same words always give the same
/// bits whatever else was drawn before, in whichever process, in whatever order. Noise
/// that must not depend on scheduling (a vehicle's plant, drawn per step) comes from
/// here.
pub fn counter_bits(words: &[u64]) -> u64 {
    mix_in(COUNTER_START, words)
}

/// The words a run of [`counter_bits`] calls begin with, mixed in once:
/// `CounterPrefix::new(a).bits(b) == counter_bits(a ++ b)`, for draws that share
/// their first words (a vehicle's seed and id) and are taken often.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CounterPrefix(u64);

impl CounterPrefix {
    pub fn new(words: &[u64]) -> CounterPrefix {
        CounterPrefix(mix_in(COUNTER_START, words))
    }

    /// [`counter_bits`] of the prefix's words followed by `words`.
    #[inline]
    pub fn bits(self, words: &[u64]) -> u64 {
        mix_in(self.0, words)
    }

    /// [`counter_unit`] of the prefix's words followed by `words`.
    #[inline]
    pub fn unit(self, words: &[u64]) -> f64 {
        unit_of(self.bits(words))
    }
}

/// The state [`counter_bits`] starts from (the first word of SHA-512's initial hash).
const COUNTER_START: u64 = 0x6A09_E667_F3BC_C908;

#[inline]
fn mix_in(start: u64, words: &[u64]) -> u64 {
    words
        .iter()
        .fold(start, |h, &w| SplitMix64::new(h ^ w).next_u64())
}

#[inline]
pub(crate) fn unit_of(bits: u64) -> f64 {
    (bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Uniform in [0, 1) from [`counter_bits`] of `words`.
pub fn counter_unit(words: &[u64]) -> f64 {
    unit_of(counter_bits(words))
}

/// Standard normal samples into `out`, from the bits `key` (a [`counter_bits`] of the
/// sample's words): each by the ziggurat method ([`ziggurat::Ziggurat`]), drawing the
/// words `mix_in(key, [0])`, `mix_in(key, [1])`, ... in turn, so that the samples
/// depend on `key` alone.
#[inline]
pub fn counter_normals(key: u64, out: &mut [f64]) {
    let mut word = 0u64;
    let mut draw = || {
        let bits = mix_in(key, &[word]);
        word += 1;
        bits
    };
    let z = ziggurat::Ziggurat::get();
    for sample in out {
        *sample = z.normal(&mut draw);
    }
}

/// The 64-bit FNV-1a hash of `bytes`: a stable number for a name (a vehicle's id) to
/// feed [`counter_bits`].
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xCBF2_9CE4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01B3)
    })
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

    #[test]
    fn counter_bits_depend_on_the_words_alone() {
        let a = counter_bits(&[1, 2, 3]);
        let _ = counter_bits(&[9, 9]);
        assert_eq!(a, counter_bits(&[1, 2, 3]));
        assert_ne!(a, counter_bits(&[1, 2, 4]));
        assert_ne!(a, counter_bits(&[2, 1, 3]));
    }

    #[test]
    fn a_prefix_draws_what_its_words_and_the_rest_draw() {
        let prefix = CounterPrefix::new(&[11, 12]);
        for i in 0..100 {
            assert_eq!(prefix.bits(&[3, i]), counter_bits(&[11, 12, 3, i]));
            assert_eq!(
                prefix.unit(&[3, i]).to_bits(),
                counter_unit(&[11, 12, 3, i]).to_bits()
            );
        }
        assert_eq!(CounterPrefix::new(&[]).bits(&[5]), counter_bits(&[5]));
    }

    #[test]
    fn counter_normals_have_unit_moments_and_a_normal_tail() {
        let n = 200_000u64;
        let xs: Vec<f64> = (0..n / 2)
            .flat_map(|i| {
                let mut pair = [0.0; 2];
                counter_normals(counter_bits(&[7, 1, i]), &mut pair);
                pair
            })
            .collect();
        let n = xs.len();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((var.sqrt() - 1.0).abs() < 0.01, "std {}", var.sqrt());
        // About 4.55 % beyond two standard deviations.
        let tail = xs.iter().filter(|x| x.abs() > 2.0).count() as f64 / n as f64;
        assert!((tail - 0.0455).abs() < 0.003, "tail {tail}");
    }

    #[test]
    fn counter_normals_pair_up_into_uncorrelated_unit_normals() {
        let n = 100_000;
        let mut first = Vec::with_capacity(n);
        let mut second = Vec::with_capacity(n);
        for i in 0..n as u64 {
            let mut out = [0.0; 3];
            counter_normals(counter_bits(&[3, i]), &mut out);
            first.push(out[0]);
            second.push(out[1]);
        }
        let moments = |xs: &[f64]| {
            let mean = xs.iter().sum::<f64>() / xs.len() as f64;
            let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64;
            (mean, var.sqrt())
        };
        for xs in [&first, &second] {
            let (mean, std) = moments(xs);
            assert!(
                mean.abs() < 0.01 && (std - 1.0).abs() < 0.01,
                "{mean} {std}"
            );
        }
        let corr = first.iter().zip(&second).map(|(a, b)| a * b).sum::<f64>() / n as f64;
        assert!(corr.abs() < 0.01, "correlation {corr}");
    }

    #[test]
    fn fnv1a_matches_its_reference_values() {
        assert_eq!(fnv1a(b""), 0xCBF2_9CE4_8422_2325);
        assert_eq!(fnv1a(b"a"), 0xAF63_DC4C_8601_EC8C);
    }
}
