//! The scalar functions behind exp and log on SE(2), with Taylor branches near zero.

/// Below this |omega| the series are used; their truncation error is then below 1e-17.
const SMALL: f64 = 1e-4;

/// `sin(w) / w`.
pub(crate) fn sinc(w: f64) -> f64 {
    if w.abs() < SMALL {
        let w2 = w * w;
        1.0 - w2 / 6.0 * (1.0 - w2 / 20.0)
    } else {
        w.sin() / w
    }
}

/// `(1 - cos w) / w`, computed as `2 sin^2(w/2) / w` to avoid cancellation.
pub(crate) fn versinc(w: f64) -> f64 {
    if w.abs() < SMALL {
        let w2 = w * w;
        w / 2.0 * (1.0 - w2 / 12.0 * (1.0 - w2 / 30.0))
    } else {
        let h = (0.5 * w).sin();
        2.0 * h * h / w
    }
}

/// `(w/2) cot(w/2)`, the diagonal of the inverse of the left Jacobian; finite on `[-pi, pi]`.
pub(crate) fn half_cot(w: f64) -> f64 {
    if w.abs() < SMALL {
        let w2 = w * w;
        1.0 - w2 / 12.0 * (1.0 + w2 / 60.0)
    } else {
        let h = 0.5 * w;
        h * h.cos() / h.sin()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn branches_agree_at_the_switch() {
        for w in [SMALL * (1.0 - 1e-9), -SMALL * (1.0 - 1e-9)] {
            let w_out = w * (1.0 + 2e-9);
            assert!((sinc(w) - w_out.sin() / w_out).abs() < 1e-15);
            assert!((versinc(w) - (1.0 - w_out.cos()) / w_out).abs() < 1e-12);
            let h = 0.5 * w_out;
            assert!((half_cot(w) - h / h.tan()).abs() < 1e-15);
        }
    }
}
