//! The scalar functions behind exp and log on SE(2) and SE(3), with Taylor branches
//! near zero.

/// Below this |omega| the series are used; their truncation error is then below 1e-17.
const SMALL: f64 = 1e-4;

/// `sin(w) / w`.
#[inline]
pub(crate) fn sinc(w: f64) -> f64 {
    if w.abs() < SMALL {
        let w2 = w * w;
        1.0 - w2 / 6.0 * (1.0 - w2 / 20.0)
    } else {
        w.sin() / w
    }
}

/// `(1 - cos w) / w`, computed as `2 sin^2(w/2) / w` to avoid cancellation.
#[inline]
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
#[inline]
pub(crate) fn half_cot(w: f64) -> f64 {
    if w.abs() < SMALL {
        let w2 = w * w;
        1.0 - w2 / 12.0 * (1.0 + w2 / 60.0)
    } else {
        let h = 0.5 * w;
        h * h.cos() / h.sin()
    }
}

/// Below this rotation angle the SO(3) coefficients use their series. Two of them,
/// `(t - sin t) / t^3` and `(1 - (t/2) cot(t/2)) / t^2`, lose about `eps / t^2` of
/// relative precision to cancellation in closed form (7e-14 at the switch); the
/// series, kept to `t^8`, truncate below 1e-18 relative there.
pub(crate) const SMALL_SO3: f64 = 0.1;

/// The coefficients of exp on SE(3) for the rotation angle `t >= 0`, given
/// `(s, c) = (sin(t/2), cos(t/2))`: `(sin(t/2) / t, (1 - cos t) / t^2, (t - sin t) / t^3)`.
///
/// The first scales the rotation vector into the quaternion's vector part; the other
/// two are the `W` and `W^2` coefficients of the left Jacobian
/// `V = I + (1 - cos t) / t^2 W + (t - sin t) / t^3 W^2`.
pub(crate) fn so3_exp_coefficients(t: f64, s: f64, c: f64) -> (f64, f64, f64) {
    if t < SMALL_SO3 {
        let t2 = t * t;
        let half_sinc = 1.0 / 2.0
            - t2 * (1.0 / 48.0 - t2 * (1.0 / 3840.0 - t2 * (1.0 / 645120.0 - t2 / 185794560.0)));
        let a = 1.0 / 2.0
            - t2 * (1.0 / 24.0 - t2 * (1.0 / 720.0 - t2 * (1.0 / 40320.0 - t2 / 3628800.0)));
        let b = 1.0 / 6.0
            - t2 * (1.0 / 120.0 - t2 * (1.0 / 5040.0 - t2 * (1.0 / 362880.0 - t2 / 39916800.0)));
        (half_sinc, a, b)
    } else {
        // One division; 1 - cos t = 2 sin^2(t/2) and sin t = 2 sin(t/2) cos(t/2), so no
        // second sin_cos.
        let inv = 1.0 / t;
        let k = s * inv;
        (k, 2.0 * k * k, (t - 2.0 * s * c) * (inv * inv * inv))
    }
}

/// `(1 - (t/2) cot(t/2)) / t^2`, the `W^2` coefficient of the inverse left Jacobian
/// `V^-1 = I - W / 2 + (1 - (t/2) cot(t/2)) / t^2 W^2`, for `t` in `[0, pi]` given
/// `cot_half = cot(t/2)` (used only from [`SMALL_SO3`] on).
///
/// The logarithm passes `cot(t/2) = q_w / |q_v|`, so the coefficient needs no
/// trigonometric call; it is finite up to and at `t = pi` (where the cotangent is 0
/// and the coefficient `1 / pi^2`).
pub(crate) fn so3_log_coefficient(t: f64, cot_half: f64) -> f64 {
    if t < SMALL_SO3 {
        let t2 = t * t;
        1.0 / 12.0
            + t2 * (1.0 / 720.0 + t2 * (1.0 / 30240.0 + t2 * (1.0 / 1209600.0 + t2 / 47900160.0)))
    } else {
        (1.0 - 0.5 * t * cot_half) / (t * t)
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

    #[test]
    fn so3_branches_agree_at_the_switch() {
        // The last angle of the series and the first of the closed forms.
        let inside = f64::from_bits(SMALL_SO3.to_bits() - 1);
        let outside = SMALL_SO3;
        let (s, c) = (0.5 * outside).sin_cos();
        let (k0, a0, b0) = so3_exp_coefficients(inside, s, c);
        let (k1, a1, b1) = so3_exp_coefficients(outside, s, c);
        // The closed forms carry about eps / t^2 = 2e-14 of cancellation in b and c.
        assert!((k0 - k1).abs() < 1e-15, "{k0} {k1}");
        assert!((a0 - a1).abs() < 1e-15, "{a0} {a1}");
        assert!(((b0 - b1) / b1).abs() < 2e-13, "{b0} {b1}");
        let (c0, c1) = (
            so3_log_coefficient(inside, c / s),
            so3_log_coefficient(outside, c / s),
        );
        assert!(((c0 - c1) / c1).abs() < 2e-13, "{c0} {c1}");
    }

    #[test]
    fn so3_coefficients_match_their_closed_forms_away_from_zero() {
        for t in [0.3f64, 1.0, 2.5, std::f64::consts::PI] {
            let (s, c) = (0.5 * t).sin_cos();
            let (k, a, b) = so3_exp_coefficients(t, s, c);
            assert!((k - (0.5 * t).sin() / t).abs() < 1e-15);
            assert!((a - (1.0 - t.cos()) / (t * t)).abs() < 1e-14);
            assert!((b - (t - t.sin()) / (t * t * t)).abs() < 1e-14);
            let h = 0.5 * t;
            let expected = (1.0 - h * h.cos() / h.sin()) / (t * t);
            assert!((so3_log_coefficient(t, c / s) - expected).abs() < 1e-14);
        }
        let pi = std::f64::consts::PI;
        let (s, c) = (0.5 * pi).sin_cos();
        assert!((so3_log_coefficient(pi, c / s) - 1.0 / (pi * pi)).abs() < 1e-15);
        // The series at zero.
        assert_eq!(so3_exp_coefficients(0.0, 0.0, 1.0), (0.5, 0.5, 1.0 / 6.0));
        assert_eq!(so3_log_coefficient(0.0, f64::INFINITY), 1.0 / 12.0);
    }
}
