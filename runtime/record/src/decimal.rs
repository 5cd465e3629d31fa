//! Numbers as Rust's `Display` writes them (`format!("{}", v)`), byte for byte, at
//! about twice its speed: the run files' floats in their shortest round-trip form
//! without the `fmt` machinery, so that `trajectory.csv` is written at the speed of
//! memory and stays the same bytes as before.
//!
//! [`push_f64`] uses [`ryu`] for the shortest round-trip digits and then
//! re-lays them out the way `core::fmt` does for `{}`: always plain decimal
//! notation (never an exponent), no trailing `.0` for integral values,
//! `-0` for negative zero, `NaN` (never signed), `inf` and `-inf`.
//!
//! Both ryu and `core::fmt` emit the shortest digit string that parses back
//! to the same `f64`, choosing the candidate closest to the exact binary
//! value. They differ only on exact ties (e.g. bits `0x42ee771782290d54` =
//! 267974754781290.625): ryu rounds half to even (`.62`), `core::fmt` rounds
//! half up (`.63`). Such ties are detected exactly and handed to `write!`.
//! The tests in this file check agreement on tens of millions of values.

/// Appends exactly the bytes `format!("{}", v)` produces for the `f64` `v`.
#[inline]
pub fn push_f64(out: &mut Vec<u8>, v: f64) {
    if !v.is_finite() {
        out.extend_from_slice(if v.is_nan() {
            b"NaN"
        } else if v > 0.0 {
            b"inf"
        } else {
            b"-inf"
        });
        return;
    }
    let mut buf = ryu::Buffer::new();
    let s = buf.format_finite(v).as_bytes();
    if is_exact_tie(v, s) {
        // ryu breaks exact ties to even, `core::fmt` does not: defer to std.
        use std::io::Write;
        let _ = write!(out, "{v}");
        return;
    }
    push_ryu(out, s);
}

/// Lays out ryu's output `s` the way Display does (correct unless a tie).
#[inline]
fn push_ryu(out: &mut Vec<u8>, s: &[u8]) {
    // An exponent is among the last five bytes ("e-324"): a search of the whole
    // output would cost a `memchr` call per number.
    if s.iter().rev().take(5).any(|&b| b == b'e') {
        push_expanded(out, s);
    } else {
        // Plain form: "12.34", "0.001234" or "1234000.0" (and "0.0"/"-0.0").
        // Display prints the same, minus a trailing ".0".
        out.extend_from_slice(s.strip_suffix(b".0").unwrap_or(s));
    }
}

/// Significant digits (no leading/trailing zeros) of a ryu output `s`, and
/// the decimal-point position relative to them: `s == 0.DIGITS * 10^point`.
/// Also returns whether `s` is negative. `digits` is empty for zero.
fn decompose(s: &[u8], digits: &mut [u8; 32]) -> (bool, usize, usize, isize) {
    let (neg, s) = s.strip_prefix(b"-").map_or((false, s), |r| (true, r));
    let (mant, exp) = match s.iter().position(|&b| b == b'e') {
        Some(i) => (&s[..i], &s[i + 1..]),
        None => (s, &b""[..]),
    };
    let (exp_neg, exp) = exp.strip_prefix(b"-").map_or((false, exp), |r| (true, r));
    let e = exp.iter().fold(0, |a, &d| a * 10 + isize::from(d - b'0'));
    let (mut n, mut point) = (0, mant.len() as isize);
    for (i, &b) in mant.iter().enumerate() {
        if b == b'.' {
            point = i as isize;
        } else {
            digits[n] = b;
            n += 1;
        }
    }
    let start = digits[..n].iter().take_while(|&&d| d == b'0').count();
    while n > start && digits[n - 1] == b'0' {
        n -= 1;
    }
    (
        neg,
        start,
        n,
        point - start as isize + if exp_neg { -e } else { e },
    )
}

/// Is `|v|` exactly halfway between the digits ryu chose (`s`) and the next
/// decimal up at the same length? Then `core::fmt` may pick the other one.
/// Writing `|v| = m * 2^e2` with `m` odd and ryu's output as `D * 10^k`,
/// a tie means `m * 2^e2 == (2D + 1) * 5^k * 2^(k-1)`, i.e. `e2 == k - 1`
/// and `m == (2D + 1) * 5^k` (or `m * 5^-k == 2D + 1` when `k < 0`).
/// Since `m < 2^53` and `D < 10^17`, this needs `-26 <= e2 <= 22`.
#[inline]
fn is_exact_tie(v: f64, s: &[u8]) -> bool {
    let bits = v.to_bits();
    let (exp, frac) = ((bits >> 52) & 0x7ff, bits & ((1 << 52) - 1));
    let m = if exp == 0 { frac } else { frac | 1 << 52 };
    if m == 0 {
        return false;
    }
    let e2 = exp.max(1) as i64 - 1075 + i64::from(m.trailing_zeros());
    if !(-26..=22).contains(&e2) {
        return false;
    }
    let mut digits = [0u8; 32];
    let (_, start, n, point) = decompose(s, &mut digits);
    let k = point as i64 - (n - start) as i64;
    let d = digits[start..n]
        .iter()
        .fold(0u128, |a, &c| a * 10 + u128::from(c - b'0'));
    let m = u128::from(m >> m.trailing_zeros());
    match 5u128.checked_pow(k.unsigned_abs() as u32) {
        Some(p5) if e2 == k - 1 && k >= 0 => (2 * d + 1).checked_mul(p5) == Some(m),
        Some(p5) if e2 == k - 1 => m.checked_mul(p5) == Some(2 * d + 1),
        _ => false,
    }
}

/// Expands ryu's exponent form `[-]d[.ddd]e[-]x` into plain decimal notation.
#[cold]
fn push_expanded(out: &mut Vec<u8>, s: &[u8]) {
    let mut digits = [0u8; 32];
    let (neg, start, n, point) = decompose(s, &mut digits);
    let digits = &digits[start..n];
    if neg {
        out.push(b'-');
    }
    if digits.is_empty() {
        out.push(b'0');
    } else if point <= 0 {
        out.extend_from_slice(b"0.");
        out.resize(out.len() + point.unsigned_abs(), b'0');
        out.extend_from_slice(digits);
    } else if point as usize >= digits.len() {
        out.extend_from_slice(digits);
        out.resize(out.len() + (point as usize - digits.len()), b'0');
    } else {
        let (int, frac) = digits.split_at(point as usize);
        out.extend_from_slice(int);
        out.push(b'.');
        out.extend_from_slice(frac);
    }
}

/// Appends exactly the bytes `format!("{}", v)` produces for the `u64` `v`.
#[inline]
pub fn push_u64(out: &mut Vec<u8>, v: u64) {
    out.extend_from_slice(itoa::Buffer::new().format(v).as_bytes());
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(buf: &mut Vec<u8>, v: f64) {
        buf.clear();
        push_f64(buf, v);
        let want = format!("{v}");
        assert_eq!(
            buf.as_slice(),
            want.as_bytes(),
            "bits {:#018x}",
            v.to_bits()
        );
    }

    fn splitmix(state: &mut u64) -> u64 {
        *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = *state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    #[test]
    fn random_bit_patterns() {
        let (mut buf, mut s) = (Vec::new(), 0x1234_5678_9abc_def0);
        const N: u64 = 20_000_000;
        for _ in 0..N {
            check(&mut buf, f64::from_bits(splitmix(&mut s)));
        }
        eprintln!("random_bit_patterns: {N} values equal");
    }

    #[test]
    fn edge_cases() {
        let mut vals = vec![0.0, -0.0, f64::MIN_POSITIVE, f64::MAX, f64::MIN];
        vals.extend([f64::NAN, -f64::NAN, f64::INFINITY, f64::NEG_INFINITY]);
        vals.extend([f64::from_bits(1), f64::from_bits((1 << 52) - 1)]);
        vals.extend([0.1, 0.2, 0.3, 0.1 + 0.2, 1.0 / 3.0, 123456789.123]);
        vals.extend([1e15, 1e16, 1e17, 9007199254740993.0, 5e-324, 2e23]);
        vals.push(f64::from_bits(0x42ee_7717_8229_0d54)); // an exact tie
        for k in -324..=308 {
            let p: f64 = format!("1e{k}").parse().unwrap();
            let b = p.to_bits();
            vals.extend([b.wrapping_sub(1), b, b + 1].map(f64::from_bits));
        }
        vals.extend((0..100_000).map(f64::from));
        vals.extend((0..1024).map(|k| 2f64.powi(k)));
        let mut buf = Vec::new();
        let n = vals.len();
        for v in vals {
            check(&mut buf, v);
            check(&mut buf, -v);
        }
        eprintln!("edge_cases: {} values equal", 2 * n);
    }

    /// Values `m * 2^e` with `e` in the range where exact ties are possible.
    #[test]
    fn tie_candidates() {
        let (mut buf, mut s, mut ties, mut differ) = (Vec::new(), 99, 0, 0);
        for _ in 0..4_000_000 {
            let r = splitmix(&mut s);
            let (m, e) = ((r >> 11) >> (r % 53), (r % 64) as i32 - 32);
            let v = m as f64 * 2f64.powi(e);
            let r = ryu::Buffer::new().format(v).as_bytes().to_vec();
            if is_exact_tie(v, &r) {
                ties += 1;
                buf.clear();
                push_ryu(&mut buf, &r);
                differ += usize::from(buf != format!("{v}").into_bytes());
            }
            check(&mut buf, v);
            check(&mut buf, -v);
        }
        eprintln!(
            "tie_candidates: 8000000 values equal, {ties} exact ties, {differ} where ryu's digits differ"
        );
        assert!(ties > 0);
    }

    #[test]
    fn simulation_log_values() {
        let (mut buf, mut s) = (Vec::new(), 42);
        for i in 0..1_000_000u32 {
            let r = (splitmix(&mut s) >> 11) as f64 / (1u64 << 53) as f64;
            check(&mut buf, r * 200.0 - 100.0);
            check(&mut buf, f64::from(i) * 0.01);
        }
        eprintln!("simulation_log_values: 2000000 values equal");
    }

    #[test]
    fn integers() {
        let (mut buf, mut s) = (Vec::new(), 7);
        let edge = [0, 1, 9, 10, u64::MAX, u64::MAX - 1, 1 << 63];
        let rand = (0..1_000_000)
            .map(|_| splitmix(&mut s))
            .map(|v| v >> (v % 64));
        for v in edge.into_iter().chain(rand) {
            buf.clear();
            push_u64(&mut buf, v);
            assert_eq!(buf, v.to_string().into_bytes());
        }
    }
}
