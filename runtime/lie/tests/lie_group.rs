//! SE(2) group laws checked against nalgebra's general matrix exponential and the
//! defining identities, on the identity, near-identity (Taylor branch), near-pi and
//! random inputs.

use formation_lie::{LieGroup, Se2, Twist, wrap_angle};
use nalgebra::Matrix3;
use proptest::prelude::*;
use std::f64::consts::PI;

fn mat(m: [[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|r, c| m[r][c])
}

fn max_diff(a: Matrix3<f64>, b: Matrix3<f64>) -> f64 {
    (a - b).abs().max()
}

fn close(a: Twist, b: Twist, tol: f64) -> bool {
    (a - b).norm() <= tol
}

/// Twists of every regime: zero, ~1e-8 (Taylor branch), the series switch, near pi.
fn special_twists() -> Vec<Twist> {
    let mut v = vec![
        Twist::ZERO,
        Twist::new(1e-8, -2e-8, 1e-8),
        Twist::new(0.3, -0.2, 1e-9),
    ];
    for w in [
        1e-4,
        -1e-4,
        0.99e-4,
        1.01e-4,
        0.5,
        -2.0,
        PI - 1e-9,
        -(PI - 1e-7),
        3.1,
    ] {
        v.push(Twist::new(1.5, -0.7, w));
        v.push(Twist::new(-3.0, 4.0, w));
    }
    v
}

#[test]
fn exp_matches_the_general_matrix_exponential_on_special_inputs() {
    for xi in special_twists() {
        let ours = mat(Se2::exp(xi).matrix());
        let general = mat(xi.hat()).exp();
        assert!(
            max_diff(ours, general) < 1e-12,
            "xi = {xi:?}: {ours} vs {general}"
        );
    }
}

#[test]
fn log_inverts_exp_on_special_inputs() {
    for xi in special_twists() {
        let back = Se2::exp(xi).log();
        assert!(
            close(back, xi, 1e-12),
            "xi = {xi:?}, log(exp(xi)) = {back:?}"
        );
    }
}

#[test]
fn tiny_rotations_keep_relative_precision() {
    let xi = Twist::new(2e-8, 3e-8, 1e-8);
    let g = Se2::exp(xi);
    // x = sinc(w) vx - versinc(w) vy = 2e-8 - 0.5e-8 * 3e-8 to first order.
    assert!(((g.x - (2e-8 - 0.5e-8 * 3e-8)) / 2e-8).abs() < 1e-14);
    let back = g.log();
    assert!(((back.omega - 1e-8) / 1e-8).abs() < 1e-14);
    assert!(((back.vx - 2e-8) / 2e-8).abs() < 1e-14);
    assert!(((back.vy - 3e-8) / 3e-8).abs() < 1e-14);
}

#[test]
fn log_at_a_half_turn_is_finite_and_inverts() {
    for theta in [PI, -PI, PI - 1e-12] {
        let g = Se2::new(1.0, -2.0, theta);
        let xi = g.log();
        assert!(xi.is_finite());
        assert!(xi.omega.abs() <= PI && xi.omega.abs() > PI - 1e-9);
        let back = Se2::exp(xi);
        assert!(max_diff(mat(back.matrix()), mat(g.matrix())) < 1e-12);
    }
}

fn bits(g: Se2) -> [u64; 4] {
    [g.cos, g.sin, g.x, g.y].map(f64::to_bits)
}

fn twist_bits(xi: Twist) -> [u64; 3] {
    xi.to_array().map(f64::to_bits)
}

#[test]
fn the_lie_group_trait_gives_the_inherent_bits() {
    // Trajectories are compared bit for bit: the trait must not change a result.
    assert_eq!(<Se2 as LieGroup>::DIM, 3);
    assert_eq!(bits(<Se2 as LieGroup>::identity()), bits(Se2::IDENTITY));
    let twists = special_twists();
    for (i, &xi) in twists.iter().enumerate() {
        let g = Se2::exp(xi);
        let h = Se2::new(-0.4, 2.1, -2.3 + i as f64);
        let eta = twists[(i + 1) % twists.len()];
        assert_eq!(bits(<Se2 as LieGroup>::exp(xi)), bits(g));
        assert_eq!(twist_bits(LieGroup::log(&g)), twist_bits(g.log()));
        assert_eq!(
            twist_bits(LieGroup::adjoint(&g, eta)),
            twist_bits(g.adjoint(eta))
        );
        assert_eq!(bits(LieGroup::compose(&g, &h)), bits(g.compose(&h)));
        assert_eq!(bits(LieGroup::inverse(&g)), bits(g.inverse()));
        assert_eq!(bits(LieGroup::between(&g, &h)), bits(g.between(&h)));
        assert_eq!(<Se2 as LieGroup>::hat(xi), xi.hat());
        assert_eq!(
            twist_bits(<Se2 as LieGroup>::vee(&xi.hat())),
            twist_bits(xi)
        );
        assert_eq!(LieGroup::matrix(&g), g.matrix());
        assert_eq!(<Se2 as LieGroup>::norm(xi).to_bits(), xi.norm().to_bits());
        assert!(LieGroup::is_finite(&g));
        assert_eq!(
            twist_bits(LieGroup::adjoint_inv(&g, eta)),
            twist_bits(g.adjoint_inv(eta))
        );
        assert_eq!(
            <Se2 as LieGroup>::norm_squared(xi).to_bits(),
            xi.norm_squared().to_bits()
        );
        assert_eq!(bits(LieGroup::renormalized(&g)), bits(g.renormalized()));
        assert_eq!(
            twist_bits(LieGroup::geodesic_log(&g, &h)),
            twist_bits(g.geodesic_log(&h))
        );
        assert_eq!(
            bits(LieGroup::geodesic_point(&g, &h, 0.3)),
            bits(g.geodesic_point(&h, 0.3))
        );
    }
}

#[test]
fn wrap_angle_lands_in_the_half_open_interval() {
    assert_eq!(wrap_angle(-PI), PI);
    assert!((wrap_angle(3.0 * PI + 0.25) - (-PI + 0.25)).abs() < 1e-12);
    assert!((wrap_angle(0.5) - 0.5).abs() < 1e-15);
}

fn twist() -> impl Strategy<Value = Twist> {
    (-10.0..10.0f64, -10.0..10.0f64, -3.1..3.1f64).prop_map(|(a, b, c)| Twist::new(a, b, c))
}

fn pose() -> impl Strategy<Value = Se2> {
    (-10.0..10.0f64, -10.0..10.0f64, -PI..PI).prop_map(|(x, y, t)| Se2::new(x, y, t))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn exp_matches_nalgebra(xi in twist()) {
        let ours = mat(Se2::exp(xi).matrix());
        let general = mat(xi.hat()).exp();
        prop_assert!(max_diff(ours, general) < 1e-10 * (1.0 + xi.norm()));
    }

    #[test]
    fn log_of_exp_is_identity(xi in twist()) {
        prop_assert!(close(Se2::exp(xi).log(), xi, 1e-10 * (1.0 + xi.norm())));
    }

    #[test]
    fn exp_of_log_is_identity(g in pose()) {
        let back = Se2::exp(g.log());
        prop_assert!(max_diff(mat(back.matrix()), mat(g.matrix())) < 1e-10);
    }

    #[test]
    fn adjoint_is_conjugation(g in pose(), xi in twist()) {
        let c = mat(g.matrix()) * mat(xi.hat()) * mat(g.inverse().matrix());
        let m = [[c[(0, 0)], c[(0, 1)], c[(0, 2)]], [c[(1, 0)], c[(1, 1)], c[(1, 2)]], [0.0; 3]];
        prop_assert!(close(g.adjoint(xi), Twist::vee(&m), 1e-10));
        prop_assert!(close(g.adjoint_inv(xi), g.inverse().adjoint(xi), 1e-10));
        prop_assert!(close(g.adjoint_inv(g.adjoint(xi)), xi, 1e-9));
    }

    #[test]
    fn group_axioms(a in pose(), b in pose(), c in pose()) {
        let id = mat(Se2::IDENTITY.matrix());
        prop_assert!(max_diff(mat((a * a.inverse()).matrix()), id) < 1e-12);
        prop_assert!(max_diff(mat(((a * b) * c).matrix()), mat((a * (b * c)).matrix())) < 1e-10);
        prop_assert!(max_diff(mat((a * b).matrix()), mat(a.matrix()) * mat(b.matrix())) < 1e-12);
        let between = mat(a.inverse().matrix()) * mat(b.matrix());
        prop_assert!(max_diff(mat(a.between(&b).matrix()), between) < 1e-12);
    }

    #[test]
    fn exp_is_a_one_parameter_subgroup(xi in twist(), s in 0.0..1.0f64) {
        let split = Se2::exp(xi * s) * Se2::exp(xi * (1.0 - s));
        let whole = mat(Se2::exp(xi).matrix());
        prop_assert!(max_diff(mat(split.matrix()), whole) < 1e-10 * (1.0 + xi.norm()));
    }
}
