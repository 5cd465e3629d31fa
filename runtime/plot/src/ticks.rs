//! "Nice" tick positions (1, 2, 5 x 10^k on linear axes, decades on log axes) and their labels.

/// One tick: its data value, whether it is a major tick, and the label of a labelled one.
#[derive(Debug, Clone, PartialEq)]
pub struct Tick {
    pub value: f64,
    pub major: bool,
    pub label: Option<String>,
}

/// The 1, 2, 5 x 10^k nearest to `raw` (`raw` > 0 and finite), rounding up from
/// 1.5, 3 and 7 (Heckbert's "nice numbers"): within a factor 0.66 .. 1.67 of `raw`.
pub fn nice_step(raw: f64) -> f64 {
    if !(raw.is_finite() && raw > 0.0) {
        return 1.0;
    }
    let exp = raw.log10().floor();
    let base = 10f64.powf(exp);
    let f = raw / base;
    let nice = if f < 1.5 {
        1.0
    } else if f < 3.0 {
        2.0
    } else if f < 7.0 {
        5.0
    } else {
        10.0
    };
    nice * base
}

/// The step for about `target` ticks over [lo, hi].
pub fn step_for(lo: f64, hi: f64, target: usize) -> f64 {
    nice_step((hi - lo).abs() / target.max(1) as f64)
}

/// Labelled major ticks at the multiples of `step` inside [lo, hi].
pub fn linear_with_step(lo: f64, hi: f64, step: f64) -> Vec<Tick> {
    if !(lo.is_finite() && hi.is_finite() && step.is_finite() && step > 0.0) || hi < lo {
        return Vec::new();
    }
    let slack = 1e-9;
    let first = (lo / step - slack).ceil();
    let last = (hi / step + slack).floor();
    if !(first.is_finite() && last.is_finite()) || last - first > 200.0 {
        return Vec::new();
    }
    let values: Vec<f64> = (0..=(last - first).max(-1.0) as i64)
        .map(|i| (first + i as f64) * step)
        .collect();
    let labels = labels(&values, step);
    values
        .into_iter()
        .zip(labels)
        .map(|(value, label)| Tick {
            value,
            major: true,
            label: Some(label),
        })
        .collect()
}

/// About `target` labelled ticks over [lo, hi].
pub fn linear(lo: f64, hi: f64, target: usize) -> Vec<Tick> {
    linear_with_step(lo, hi, step_for(lo, hi, target))
}

/// Labels for tick values that are multiples of `step`, all in one notation:
/// fixed with as many decimals as the step needs, or scientific for very large or
/// very small steps.
pub fn labels(values: &[f64], step: f64) -> Vec<String> {
    let max_abs = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let step_exp = step.log10().floor();
    let scientific = step < 1e-3 || max_abs >= 1e5;
    values
        .iter()
        .map(|&v| {
            if v.abs() < step * 1e-6 {
                return "0".to_string();
            }
            if scientific {
                let digits = (max_abs.log10().floor() - step_exp).clamp(0.0, 6.0) as usize;
                compact_exponent(&format!("{v:.digits$e}"))
            } else {
                let decimals = (-step_exp).clamp(0.0, 6.0) as usize;
                format!("{v:.decimals$}")
            }
        })
        .collect()
}

/// Rust writes `1.5e-7`; keep it, but show `2e0` as `2`.
fn compact_exponent(s: &str) -> String {
    match s.strip_suffix("e0") {
        Some(mantissa) => mantissa.to_string(),
        None => s.to_string(),
    }
}

/// A value for a caption: up to four decimals without trailing zeros, scientific
/// when very large or very small.
pub fn short(v: f64) -> String {
    if !v.is_finite() {
        return "-".to_string();
    }
    if v != 0.0 && (v.abs() < 1e-3 || v.abs() >= 1e6) {
        let s = format!("{v:.3e}");
        let (mantissa, exp) = s.split_once('e').unwrap_or((&s, "0"));
        let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
        return format!("{mantissa}e{exp}");
    }
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// Decade ticks for a log axis over 10^lo_exp ..= 10^hi_exp: a labelled major tick
/// every `k` decades (k chosen so that at most `max_labels` are labelled), unlabelled
/// majors in between, and minor ticks 2..9 x 10^e when the axis spans few decades.
pub fn decades(lo_exp: i32, hi_exp: i32, max_labels: usize) -> Vec<Tick> {
    let (lo, hi) = (lo_exp.min(hi_exp), lo_exp.max(hi_exp));
    let n = (hi - lo) as usize + 1;
    let every = n.div_ceil(max_labels.max(1)).max(1) as i32;
    let mut ticks = Vec::new();
    for e in lo..=hi {
        let labelled = (e - lo) % every == 0 || (e == hi && every == 1);
        ticks.push(Tick {
            value: 10f64.powi(e),
            major: true,
            label: labelled.then(|| decade_label(e)),
        });
        if n <= 6 && e < hi {
            for m in 2..=9 {
                ticks.push(Tick {
                    value: m as f64 * 10f64.powi(e),
                    major: false,
                    label: None,
                });
            }
        }
    }
    ticks
}

/// `10^{e}` in the SVG writer's markup (`1` and `10` for e = 0, 1).
pub fn decade_label(e: i32) -> String {
    match e {
        0 => "1".to_string(),
        1 => "10".to_string(),
        e => format!("10^{{{e}}}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn is_nice(step: f64) -> bool {
        let m = step / 10f64.powf(step.log10().floor());
        [1.0, 2.0, 5.0, 10.0].iter().any(|n| (m - n).abs() < 1e-9)
    }

    #[test]
    fn steps_are_one_two_five_near_the_request() {
        for raw in [
            1e-13, 0.003, 0.07, 0.15, 0.9999, 1.0, 1.2, 3.0, 7.5, 42.0, 1e9,
        ] {
            let s = nice_step(raw);
            assert!(is_nice(s), "{raw} -> {s}");
            assert!(s >= raw * 0.66 && s <= raw * 1.67, "{raw} -> {s}");
        }
        assert_eq!(nice_step(f64::NAN), 1.0);
    }

    #[test]
    fn linear_ticks_lie_inside_and_are_evenly_spaced() {
        for (lo, hi) in [
            (0.0, 1.0),
            (-3.7, 12.2),
            (1e-14, 3e-14),
            (-1e7, 1e7),
            (4.99, 5.01),
        ] {
            let ticks = linear(lo, hi, 6);
            assert!(ticks.len() >= 2, "{lo}..{hi}: {ticks:?}");
            assert!(ticks.len() <= 13, "{lo}..{hi}: {ticks:?}");
            let span = hi - lo;
            for t in &ticks {
                assert!(t.value >= lo - span * 1e-6 && t.value <= hi + span * 1e-6);
            }
            let labels: Vec<_> = ticks.iter().filter_map(|t| t.label.clone()).collect();
            let mut unique = labels.clone();
            unique.dedup();
            assert_eq!(unique.len(), labels.len(), "labels must differ: {labels:?}");
        }
    }

    #[test]
    fn labels_use_the_step_precision() {
        let l: Vec<_> = linear(-1.0, 1.0, 4)
            .into_iter()
            .filter_map(|t| t.label)
            .collect();
        assert_eq!(l, ["-1.0", "-0.5", "0", "0.5", "1.0"]);
        let l: Vec<_> = linear(0.0, 40.0, 4)
            .into_iter()
            .filter_map(|t| t.label)
            .collect();
        assert_eq!(l, ["0", "10", "20", "30", "40"]);
        let l: Vec<_> = linear(0.0, 4e-9, 4)
            .into_iter()
            .filter_map(|t| t.label)
            .collect();
        assert_eq!(l, ["0", "1e-9", "2e-9", "3e-9", "4e-9"]);
    }

    #[test]
    fn short_values_are_trimmed() {
        assert_eq!(short(5.0), "5");
        assert_eq!(short(0.6), "0.6");
        assert_eq!(short(1e-9), "1e-9");
        assert_eq!(short(2.5e-7), "2.5e-7");
        assert_eq!(short(3e7), "3e7");
        assert_eq!(short(-0.00001), "-1e-5");
        assert_eq!(short(f64::NAN), "-");
    }

    #[test]
    fn decade_ticks_thin_their_labels() {
        let ticks = decades(-16, 2, 8);
        let labelled = ticks.iter().filter(|t| t.label.is_some()).count();
        assert!((2..=8).contains(&labelled), "{labelled}");
        assert_eq!(ticks.iter().filter(|t| t.major).count(), 19);
        assert!(
            ticks.iter().all(|t| t.major),
            "no minor ticks over 19 decades"
        );
        let few = decades(-3, 0, 8);
        assert_eq!(few.iter().filter(|t| !t.major).count(), 3 * 8);
        assert_eq!(
            few.last().and_then(|t| t.label.clone()).as_deref(),
            Some("1")
        );
        assert_eq!(decade_label(-3), "10^{-3}");
    }
}
