//! Standard normal samples by the ziggurat method of Marsaglia and Tsang, "The
//! Ziggurat Method for Generating Random Variables", Journal of Statistical Software
//! 5(8), 2000, in the form of Doornik, "An Improved Ziggurat Method to Generate Normal
//! Random Samples", 2005 (128 layers, one signed uniform per try, its layer from bits
//! the uniform does not use).
//!
//! The density `exp(-x^2 / 2)` is covered by 128 layers of equal area `V`: a sample is
//! a layer's point taken at random, returned at once when it falls in the layer's
//! part under the curve's next layer (98.8 % of tries: a multiplication and a
//! comparison), else tested against the curve itself (the layer's wedge) or, from
//! the base layer, drawn from the tail beyond `R` (Marsaglia's method, two
//! logarithms). The layers are computed once, with the same arithmetic in every
//! process.

use super::unit_of as unit;
use std::sync::OnceLock;

/// Layers of the ziggurat.
const LAYERS: usize = 128;
/// Where the tail begins: the right edge of the base layer's rectangle.
const R: f64 = 3.442_619_855_899;
/// The area of each layer (of the curve `exp(-x^2 / 2)`, tail included in the base).
const V: f64 = 9.912_563_035_262_17e-3;

/// The layers: `x[i]` the right edge of layer `i` (`x[0] = V / f(R)`, the base's
/// width as a rectangle of area `V`; `x[1] = R`; `x[128] = 0`), `ratio[i] =
/// x[i + 1] / x[i]`, `f[i] = f(x[i])`.
struct Layers {
    x: [f64; LAYERS + 1],
    ratio: [f64; LAYERS],
    f: [f64; LAYERS + 1],
}

fn density(x: f64) -> f64 {
    (-0.5 * x * x).exp()
}

fn layers() -> &'static Layers {
    static LAYERS_ONCE: OnceLock<Layers> = OnceLock::new();
    LAYERS_ONCE.get_or_init(|| {
        let mut x = [0.0; LAYERS + 1];
        x[0] = V / density(R);
        x[1] = R;
        for i in 1..LAYERS - 1 {
            x[i + 1] = (-2.0 * (V / x[i] + density(x[i])).ln()).sqrt();
        }
        x[LAYERS] = 0.0;
        let ratio = std::array::from_fn(|i| x[i + 1] / x[i]);
        let f = std::array::from_fn(|i| density(x[i]));
        Layers { x, ratio, f }
    })
}

/// Uniform in `(0, 1]` from the top 53 bits (never 0: a logarithm's argument).
fn unit_open(bits: u64) -> f64 {
    ((bits >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// The ziggurat's layers, for drawing many samples without looking them up each time.
#[derive(Clone, Copy)]
pub struct Ziggurat(&'static Layers);

impl Ziggurat {
    #[inline]
    pub fn get() -> Ziggurat {
        Ziggurat(layers())
    }

    /// One standard normal sample from the words `draw()` gives, one 64-bit word per
    /// try (and one or two more for a wedge or a tail).
    #[inline]
    pub fn normal(self, mut draw: impl FnMut() -> u64) -> f64 {
        let z = self.0;
        loop {
            let bits = draw();
            let i = (bits & (LAYERS as u64 - 1)) as usize;
            // Signed uniform in [-1, 1) from the top 53 bits (the layer took the low 7).
            let u = 2.0 * unit(bits) - 1.0;
            if u.abs() < z.ratio[i] {
                return u * z.x[i];
            }
            if i == 0 {
                return tail(u.is_sign_negative(), &mut draw);
            }
            let x = u * z.x[i];
            let y = z.f[i + 1] + unit(draw()) * (z.f[i] - z.f[i + 1]);
            if y < density(x) {
                return x;
            }
        }
    }
}

/// A sample of the normal's tail beyond `R` (on the negative side if `negative`):
/// Marsaglia's method, `a = -ln(u1) / R`, `b = -ln(u2)`, accepted when `2b > a^2`.
fn tail(negative: bool, draw: &mut impl FnMut() -> u64) -> f64 {
    loop {
        let a = -unit_open(draw()).ln() / R;
        let b = -unit_open(draw()).ln();
        if 2.0 * b > a * a {
            let x = R + a;
            return if negative { -x } else { x };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    #[test]
    fn the_layers_close_at_the_top_with_equal_areas() {
        let z = layers();
        // The recursion's last layer must end where the curve reaches 1, at x = 0:
        // its area V is then the strip between f(x[127]) and 1 (to the 13 digits R
        // is given with: within 1e-10).
        let top = z.x[LAYERS - 1] * (1.0 - z.f[LAYERS - 1]);
        assert!(
            (top - V).abs() < 1e-10,
            "top layer's area {top} against {V}"
        );
        for i in 1..LAYERS - 1 {
            let area = z.x[i] * (z.f[i + 1] - z.f[i]);
            assert!((area - V).abs() < 1e-12, "layer {i}: {area}");
            assert!(z.x[i + 1] < z.x[i]);
        }
    }

    /// The normal distribution function from the Maclaurin series of `erf` (the
    /// tests' own reference: rounding leaves it within 1e-9 for |x| <= 6).
    fn phi(x: f64) -> f64 {
        let t = x / std::f64::consts::SQRT_2;
        let mut term = t;
        let mut sum = t;
        for n in 1..200 {
            term *= -t * t / n as f64;
            sum += term / (2 * n + 1) as f64;
        }
        0.5 * (1.0 + sum * 2.0 / std::f64::consts::PI.sqrt())
    }

    #[test]
    fn a_million_samples_follow_the_normal_distribution_function() {
        let mut rng = SplitMix64::new(2024);
        let n = 1_000_000;
        let mut xs: Vec<f64> = (0..n)
            .map(|_| Ziggurat::get().normal(|| rng.next_u64()))
            .collect();
        xs.sort_by(f64::total_cmp);
        // Kolmogorov-Smirnov: sup |F_n - Phi| under 1.63 / sqrt(n) (1 % level).
        let d = xs
            .iter()
            .enumerate()
            .map(|(k, &x)| {
                let p = phi(x);
                (p - k as f64 / n as f64)
                    .abs()
                    .max(((k + 1) as f64 / n as f64 - p).abs())
            })
            .fold(0.0, f64::max);
        assert!(d < 1.63 / (n as f64).sqrt(), "KS distance {d}");
    }

    #[test]
    fn the_tail_and_the_wedges_are_drawn_as_often_as_the_curve_says() {
        let mut rng = SplitMix64::new(7);
        let n = 4_000_000;
        let (mut beyond_r, mut beyond_4) = (0u64, 0u64);
        for _ in 0..n {
            let x = Ziggurat::get().normal(|| rng.next_u64()).abs();
            beyond_r += u64::from(x > R);
            beyond_4 += u64::from(x > 4.0);
        }
        // P(|X| > R) = 5.76e-4 and P(|X| > 4) = 6.33e-5: within five standard errors.
        for (count, p) in [
            (beyond_r, 2.0 * (1.0 - phi(R))),
            (beyond_4, 2.0 * (1.0 - phi(4.0))),
        ] {
            let expected = p * n as f64;
            assert!(
                (count as f64 - expected).abs() < 5.0 * expected.sqrt(),
                "{count} beyond, {expected:.0} expected"
            );
        }
    }

    #[test]
    fn the_same_words_give_the_same_sample() {
        let words = [0x1234_u64, 0xFFFF_FFFF_FFFF_FF80, 5, 6, 7, 8, 9, 10];
        let mut a = words.iter().copied();
        let mut b = words.iter().copied();
        assert_eq!(
            Ziggurat::get().normal(|| a.next().unwrap_or(0)).to_bits(),
            Ziggurat::get().normal(|| b.next().unwrap_or(0)).to_bits()
        );
    }
}
