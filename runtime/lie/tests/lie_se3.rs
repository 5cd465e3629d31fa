//! SE(3) group laws checked against nalgebra's general matrix exponential, its
//! quaternions and the defining identities, on the identity, near-identity (Taylor
//! branches), near-pi and random inputs; and the `LieGroup` trait checked generically
//! on SE(2) and SE(3), with the geodesics of the identity metric.

use formation_lie::rng::SplitMix64;
use formation_lie::{LieGroup, Se2, Se3, Twist, Twist3};
use nalgebra::{Matrix3, Matrix4, Quaternion, Rotation3, UnitQuaternion, Vector3};
use proptest::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI};

fn mat4(m: [[f64; 4]; 4]) -> Matrix4<f64> {
    Matrix4::from_fn(|r, c| m[r][c])
}

fn mat3(m: [[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|r, c| m[r][c])
}

fn max_diff4(a: Matrix4<f64>, b: Matrix4<f64>) -> f64 {
    (a - b).abs().max()
}

fn max_diff3(a: Matrix3<f64>, b: Matrix3<f64>) -> f64 {
    (a - b).abs().max()
}

fn close(a: Twist3, b: Twist3, tol: f64) -> bool {
    (a - b).norm() <= tol
}

fn vec3(v: [f64; 3]) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}

fn scaled(axis: [f64; 3], s: f64) -> [f64; 3] {
    let n = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
    axis.map(|c| c * s / n)
}

/// Rotation axes: the coordinate axes and two oblique ones.
const AXES: [[f64; 3]; 5] = [
    [1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, 0.0, 1.0],
    [1.0, 2.0, -2.0],
    [-0.6, 0.1, 0.8],
];

/// Rotation angles of every regime: ~1e-8, the series switch at 0.1 and that of the
/// logarithm's near 2e-4, moderate, and near pi (all below pi, inside the injectivity
/// radius of exp).
const ANGLES: [f64; 11] = [
    1e-8,
    -2e-4,
    0.099_999_999,
    0.1,
    0.100_000_001,
    0.5,
    -2.0,
    3.0,
    PI - 1e-3,
    -(PI - 1e-6),
    PI - 1e-9,
];

fn special_twists() -> Vec<Twist3> {
    let mut out = vec![
        Twist3::ZERO,
        Twist3::new([1e-8, -2e-8, 3e-8], [1e-8, 2e-8, -1e-8]),
        Twist3::new([0.3, -0.2, 0.1], [0.0; 3]),
    ];
    for axis in AXES {
        for angle in ANGLES {
            let w = scaled(axis, angle);
            out.push(Twist3::new([1.5, -0.7, 0.4], w));
            out.push(Twist3::new([-3.0, 4.0, 2.0], w));
        }
    }
    out
}

#[test]
fn exp_matches_the_general_matrix_exponential_on_special_inputs() {
    for xi in special_twists() {
        let ours = mat4(Se3::exp(xi).matrix());
        let general = mat4(xi.hat()).exp();
        assert!(
            max_diff4(ours, general) < 1e-12,
            "xi = {xi:?}: {ours} vs {general}"
        );
    }
}

#[test]
fn exp_of_zero_is_the_identity_exactly() {
    assert_eq!(Se3::exp(Twist3::ZERO), Se3::IDENTITY);
    assert_eq!(Se3::IDENTITY.log(), Twist3::ZERO);
    assert_eq!(Se3::IDENTITY.matrix(), mat4_identity());
}

fn mat4_identity() -> [[f64; 4]; 4] {
    std::array::from_fn(|r| std::array::from_fn(|c| if r == c { 1.0 } else { 0.0 }))
}

#[test]
fn log_inverts_exp_on_special_inputs() {
    for xi in special_twists() {
        let back = Se3::exp(xi).log();
        assert!(
            close(back, xi, 1e-12),
            "xi = {xi:?}, log(exp(xi)) = {back:?}"
        );
    }
}

#[test]
fn tiny_rotations_keep_relative_precision() {
    let v = [2e-8, 3e-8, -1e-8];
    let w = [1e-8, -2e-8, 0.5e-8];
    let g = Se3::exp(Twist3::new(v, w));
    // q = (1, w / 2) and p = v + w x v / 2 to well below 1e-16 relative.
    let wv = [
        w[1] * v[2] - w[2] * v[1],
        w[2] * v[0] - w[0] * v[2],
        w[0] * v[1] - w[1] * v[0],
    ];
    for i in 0..3 {
        assert!(((g.q[i + 1] - 0.5 * w[i]) / w[i]).abs() < 1e-14, "{g:?}");
        let expected = v[i] + 0.5 * wv[i];
        assert!(((g.p[i] - expected) / expected).abs() < 1e-14, "{g:?}");
    }
    let back = g.log();
    for i in 0..3 {
        assert!(((back.w[i] - w[i]) / w[i]).abs() < 1e-14, "{back:?}");
        assert!(((back.v[i] - v[i]) / v[i]).abs() < 1e-14, "{back:?}");
    }
}

#[test]
fn rotation_log_is_accurate_near_a_half_turn() {
    // The angle from atan2 keeps absolute accuracy at pi; one from the acos of
    // (tr R - 1) / 2 is off by 4e-11 at pi - 1e-6, and by up to sqrt(2 eps) = 2e-8
    // closer to pi.
    for axis in AXES {
        for angle in [PI - 1e-3, PI - 1e-6, PI - 1e-9] {
            let w = scaled(axis, angle);
            let back = Se3::exp(Twist3::new([0.0; 3], w)).rotation_log();
            let err = (vec3(back) - vec3(w)).norm();
            assert!(
                err < 1e-14,
                "angle {angle}, axis {axis:?}: {back:?}, error {err:e}"
            );
        }
    }
}

/// Rotations at and either side of a half turn, with both signs of q_w.
fn half_turn_poses() -> Vec<Se3> {
    let mut out = Vec::new();
    for axis in AXES {
        for angle in [
            PI - 1e-3,
            PI - 1e-6,
            PI - 1e-12,
            PI,
            PI + 1e-12,
            PI + 1e-6,
            PI + 1e-3,
        ] {
            let u = scaled(axis, (0.5 * angle).sin());
            let g = Se3 {
                q: [(0.5 * angle).cos(), u[0], u[1], u[2]],
                p: [1.0, -2.0, 0.5],
            };
            out.push(g);
            out.push(Se3 {
                q: g.q.map(|e| -e),
                p: g.p,
            });
        }
    }
    out
}

#[test]
fn exp_of_log_is_the_identity_near_a_half_turn() {
    for g in half_turn_poses() {
        let xi = g.log();
        assert!(xi.is_finite(), "{g:?}: {xi:?}");
        let angle = vec3(xi.w).norm();
        assert!(angle <= PI + 1e-15 && angle > PI - 1e-3 - 1e-12, "{angle}");
        let back = Se3::exp(xi);
        assert!(
            max_diff4(mat4(back.matrix()), mat4(g.matrix())) < 1e-12,
            "{g:?}: log {xi:?}, back {back:?}"
        );
    }
}

#[test]
fn log_takes_q_and_minus_q_to_the_same_twist() {
    let mut rng = SplitMix64::new(7);
    for _ in 0..200 {
        let g = Se3::new(
            [
                rng.uniform(-5.0, 5.0),
                rng.uniform(-5.0, 5.0),
                rng.uniform(-5.0, 5.0),
            ],
            rng.uniform(-PI, PI),
            rng.uniform(-FRAC_PI_2, FRAC_PI_2),
            rng.uniform(-PI, PI),
        );
        let flipped = Se3 {
            q: g.q.map(|e| -e),
            p: g.p,
        };
        assert_eq!(g.matrix(), flipped.matrix());
        assert!(close(g.log(), flipped.log(), 1e-15), "{g:?}");
    }
}

fn rx(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

fn ry(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

fn rz(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

#[test]
fn from_rpy_is_rz_ry_rx_and_a_hamilton_quaternion() {
    let mut rng = SplitMix64::new(11);
    for _ in 0..500 {
        let (roll, pitch, yaw) = (
            rng.uniform(-PI, PI),
            rng.uniform(-PI, PI),
            rng.uniform(-PI, PI),
        );
        let g = Se3::from_rpy(roll, pitch, yaw);
        assert!(g.is_rigid(1e-15), "{g:?}");
        let r = rz(yaw) * ry(pitch) * rx(roll);
        assert!(max_diff3(mat3(g.rotation_matrix()), r) < 1e-14, "{g:?}");
        // nalgebra's quaternions are Hamilton's, and from_euler_angles is Rz Ry Rx.
        let n = UnitQuaternion::from_euler_angles(roll, pitch, yaw);
        let theirs = [n.w, n.i, n.j, n.k];
        let sign = if theirs[0] * g.q[0] < 0.0 { -1.0 } else { 1.0 };
        for (a, b) in g.q.iter().zip(theirs) {
            assert!((a - sign * b).abs() < 1e-15, "{g:?} vs {theirs:?}");
        }
        // R v is the active rotation of nalgebra's quaternion.
        let v = [
            rng.uniform(-3.0, 3.0),
            rng.uniform(-3.0, 3.0),
            rng.uniform(-3.0, 3.0),
        ];
        assert!((vec3(g.rotate(v)) - n * vec3(v)).norm() < 1e-14);
    }
}

#[test]
fn rpy_inverts_from_rpy_away_from_gimbal_lock() {
    let mut rng = SplitMix64::new(12);
    for _ in 0..500 {
        let angles = [
            rng.uniform(-PI, PI),
            rng.uniform(-FRAC_PI_2 + 1e-3, FRAC_PI_2 - 1e-3),
            rng.uniform(-PI, PI),
        ];
        let back = Se3::from_rpy(angles[0], angles[1], angles[2]).rpy();
        for (a, b) in angles.iter().zip(back) {
            assert!((a - b).abs() < 1e-9, "{angles:?} -> {back:?}");
        }
    }
    // At gimbal lock the angles read back still give the same rotation.
    for pitch in [FRAC_PI_2, -FRAC_PI_2] {
        let g = Se3::from_rpy(0.4, pitch, -0.7);
        let [r, p, y] = g.rpy();
        assert_eq!(y, 0.0);
        let again = Se3::from_rpy(r, p, y);
        let diff = max_diff3(mat3(g.rotation_matrix()), mat3(again.rotation_matrix()));
        assert!(diff < 1e-7, "pitch {pitch}: {diff}");
    }
}

#[test]
fn from_quaternion_normalises_and_renormalized_restores_rigidity() {
    let g = Se3::from_quaternion(1.0, 2.0, -3.0, 4.0);
    assert!(g.is_rigid(1e-15));
    assert_eq!(g.p, [0.0; 3]);
    let n = UnitQuaternion::from_quaternion(Quaternion::new(1.0, 2.0, -3.0, 4.0));
    let r = n.to_rotation_matrix().into_inner();
    assert!(max_diff3(mat3(g.rotation_matrix()), r) < 1e-15);
    assert_eq!(Se3::from_quaternion(3.0, 0.0, 0.0, 0.0), Se3::IDENTITY);

    let drifted = Se3 {
        q: g.q.map(|e| e * (1.0 + 1e-6)),
        p: [1.0, 2.0, 3.0],
    };
    assert!(!drifted.is_rigid(1e-9));
    assert!(drifted.is_rigid(2e-6));
    let fixed = drifted.renormalized();
    assert!(fixed.is_rigid(1e-15));
    assert_eq!(fixed.p, drifted.p);
    assert!((vec3(fixed.rotation_log()) - vec3(g.rotation_log())).norm() < 1e-15);
    let broken = Se3 {
        q: [f64::NAN, 0.0, 0.0, 0.0],
        p: [0.0; 3],
    };
    assert!(!broken.is_finite() && !broken.is_rigid(1.0));
}

#[test]
fn rotate_and_rotate_inv_are_r_and_r_transpose() {
    let mut rng = SplitMix64::new(3);
    for _ in 0..500 {
        let g = Se3::new(
            [
                rng.uniform(-5.0, 5.0),
                rng.uniform(-5.0, 5.0),
                rng.uniform(-5.0, 5.0),
            ],
            rng.uniform(-PI, PI),
            rng.uniform(-FRAC_PI_2, FRAC_PI_2),
            rng.uniform(-PI, PI),
        );
        let v = [
            rng.uniform(-3.0, 3.0),
            rng.uniform(-3.0, 3.0),
            rng.uniform(-3.0, 3.0),
        ];
        let r = mat3(g.rotation_matrix());
        assert!((vec3(g.rotate(v)) - r * vec3(v)).norm() < 1e-14);
        assert!((vec3(g.rotate_inv(v)) - r.transpose() * vec3(v)).norm() < 1e-14);
        assert!((vec3(g.rotate_inv(g.rotate(v))) - vec3(v)).norm() < 1e-14);
        // The homogeneous form holds R and p.
        let m = g.matrix();
        assert_eq!([m[0][3], m[1][3], m[2][3]], g.p);
        assert_eq!(m[3], [0.0, 0.0, 0.0, 1.0]);
        assert!((r.transpose() * r - Matrix3::identity()).abs().max() < 1e-14);
        assert!((r.determinant() - 1.0).abs() < 1e-14);
    }
}

fn planar(xi: Twist) -> Twist3 {
    Twist3::new([xi.vx, xi.vy, 0.0], [0.0, 0.0, xi.omega])
}

fn planar_pose(g: Se2) -> Se3 {
    Se3::new([g.x, g.y, 0.0], 0.0, 0.0, g.theta())
}

#[test]
fn planar_motions_agree_with_se2() {
    let mut rng = SplitMix64::new(5);
    for _ in 0..500 {
        let xi = Twist::new(
            rng.uniform(-5.0, 5.0),
            rng.uniform(-5.0, 5.0),
            rng.uniform(-3.1, 3.1),
        );
        let g2 = Se2::new(
            rng.uniform(-5.0, 5.0),
            rng.uniform(-5.0, 5.0),
            rng.uniform(-PI, PI),
        );
        let g3 = planar_pose(g2);
        let e2 = Se2::exp(xi);
        let e3 = Se3::exp(planar(xi));
        assert!(max_diff4(mat4(e3.matrix()), mat4(planar_pose(e2).matrix())) < 1e-12);
        assert!(close(g3.log(), planar(g2.log()), 1e-12));
        assert!(close(g3.adjoint(planar(xi)), planar(g2.adjoint(xi)), 1e-12));
        assert!(close(
            g3.adjoint_inv(planar(xi)),
            planar(g2.adjoint_inv(xi)),
            1e-12
        ));
        let h3 = planar_pose(e2);
        assert!(close(
            g3.geodesic_log(&h3),
            planar(g2.geodesic_log(&e2)),
            1e-11
        ));
        let left = rng.uniform(0.0, 1.0);
        let point = mat4(g3.geodesic_point(&h3, left).matrix());
        let planar_point = mat4(planar_pose(g2.geodesic_point(&e2, left)).matrix());
        assert!(max_diff4(point, planar_point) < 1e-11);
    }
}

// ----- The LieGroup trait, generically over SE(2) and SE(3) -----

/// The distance `|log(a^-1 b)|`.
fn distance<G: LieGroup>(a: &G, b: &G) -> f64 {
    G::norm(a.between(b).log())
}

/// Group axioms, exp/log, hat/vee and Ad on elements `exp(xi)`, written once for any
/// `LieGroup`; every tangent must have a rotation angle below pi.
fn check_lie_group_laws<G: LieGroup>(tangents: &[G::Tangent], tol: f64) {
    let id = G::identity();
    assert_eq!(G::exp(G::Tangent::default()).matrix(), id.matrix());
    assert_eq!(G::norm(id.log()), 0.0);
    let elements: Vec<G> = tangents.iter().map(|&xi| G::exp(xi)).collect();
    for (&xi, g) in tangents.iter().zip(&elements) {
        assert!(g.is_finite());
        assert_eq!(G::vee(&G::hat(xi)), xi);
        let scale = 1.0 + G::norm(xi);
        let back = g.log();
        assert!(G::norm(back - xi) <= tol * scale, "{xi:?}: {back:?}");
        assert!(distance(&G::exp(-xi), &g.inverse()) <= tol * scale);
        assert!(distance(&g.compose(&g.inverse()), &id) <= tol * scale);
        assert!(distance(&id.compose(g), g) <= tol * scale);
        assert!(distance(&g.compose(&id), g) <= tol * scale);
    }
    for (i, a) in elements.iter().enumerate() {
        let b = &elements[(i + 1) % elements.len()];
        let c = &elements[(i + 2) % elements.len()];
        let xi = tangents[(i + 3) % tangents.len()];
        let scale = 1.0 + G::norm(a.log()) + G::norm(b.log()) + G::norm(c.log());
        let left = a.compose(b).compose(c);
        let right = a.compose(&b.compose(c));
        assert!(distance(&left, &right) <= tol * scale, "{a:?} {b:?} {c:?}");
        assert!(distance(&a.between(b), &a.inverse().compose(b)) <= tol * scale);
        assert!(distance(&a.compose(&a.between(b)), b) <= tol * scale);
        // a exp(xi) a^-1 = exp(Ad_a xi).
        let conjugated = a.compose(&G::exp(xi)).compose(&a.inverse());
        let scale = scale + G::norm(xi);
        assert!(distance(&conjugated, &G::exp(a.adjoint(xi))) <= tol * scale);
        let inverse_adjoint = a.inverse().adjoint(xi);
        assert!(G::norm(a.adjoint_inv(xi) - inverse_adjoint) <= tol * scale);
        assert!(G::norm(a.adjoint_inv(a.adjoint(xi)) - xi) <= tol * scale);
        // The geodesic of the identity metric: its ends, and the log of a point part
        // of the way along it is that part of the whole log.
        assert!(distance(&a.geodesic_point(b, 1.0), a) <= tol * scale);
        assert!(distance(&a.geodesic_point(b, 0.0), b) <= tol * scale);
        let whole = a.geodesic_log(b);
        for left in [0.25, 0.5, 0.9] {
            let part = a.geodesic_log(&a.geodesic_point(b, left));
            assert!(
                G::norm(part - whole * (1.0 - left)) <= tol * scale,
                "{a:?} {b:?}"
            );
        }
        assert!(G::norm(a.geodesic_log(a)) <= tol * scale);
    }
    for &xi in tangents {
        let n = G::norm(xi);
        assert!((G::norm_squared(xi) - n * n).abs() <= tol * (1.0 + n * n));
        let g = G::exp(xi);
        assert!(distance(&g.renormalized(), &g) <= tol * (1.0 + n));
    }
}

#[test]
fn lie_group_laws_hold_generically_for_se2_and_se3() {
    assert_eq!(<Se2 as LieGroup>::DIM, Twist::ZERO.to_array().len());
    assert_eq!(<Se3 as LieGroup>::DIM, Twist3::ZERO.to_array().len());
    let mut rng = SplitMix64::new(2024);
    let se2: Vec<Twist> = (0..300)
        .map(|_| {
            Twist::new(
                rng.uniform(-5.0, 5.0),
                rng.uniform(-5.0, 5.0),
                rng.uniform(-3.1, 3.1),
            )
        })
        .collect();
    check_lie_group_laws::<Se2>(&se2, 1e-11);
    let se3: Vec<Twist3> = (0..300)
        .map(|_| {
            let v = [0; 3].map(|_| rng.uniform(-5.0, 5.0));
            let axis = [0; 3].map(|_| rng.uniform(-1.0, 1.0));
            Twist3::new(v, scaled(axis, rng.uniform(-3.1, 3.1)))
        })
        .collect();
    check_lie_group_laws::<Se3>(&se3, 1e-11);
    check_lie_group_laws::<Se3>(&special_twists(), 1e-11);
}

#[test]
fn the_trait_returns_the_inherent_results() {
    let g = Se3::new([1.0, -2.0, 0.5], 0.3, -0.7, 2.0);
    let h = Se3::new([0.2, 0.4, -1.5], -1.0, 0.2, -0.4);
    let xi = Twist3::new([0.8, -0.3, 0.2], [0.4, 0.9, -0.6]);
    assert_eq!(<Se3 as LieGroup>::identity(), Se3::IDENTITY);
    assert_eq!(LieGroup::compose(&g, &h), g.compose(&h));
    assert_eq!(LieGroup::inverse(&g), g.inverse());
    assert_eq!(LieGroup::between(&g, &h), g.between(&h));
    assert_eq!(<Se3 as LieGroup>::exp(xi), Se3::exp(xi));
    assert_eq!(LieGroup::log(&g), g.log());
    assert_eq!(LieGroup::adjoint(&g, xi), g.adjoint(xi));
    assert_eq!(<Se3 as LieGroup>::hat(xi), xi.hat());
    assert_eq!(<Se3 as LieGroup>::norm(xi), xi.norm());
    assert_eq!(<Se3 as LieGroup>::norm_squared(xi), xi.norm_squared());
    assert_eq!(LieGroup::matrix(&g), g.matrix());
    assert_eq!(LieGroup::adjoint_inv(&g, xi), g.adjoint_inv(xi));
    assert_eq!(LieGroup::renormalized(&g), g.renormalized());
    assert_eq!(LieGroup::geodesic_log(&g, &h), g.geodesic_log(&h));
    assert_eq!(
        LieGroup::geodesic_point(&g, &h, 0.3),
        g.geodesic_point(&h, 0.3)
    );
}

// ----- Random inputs -----

/// Twists with |v| components below 10 and any rotation axis, angle below 3.1.
fn twist() -> impl Strategy<Value = Twist3> {
    (
        prop::array::uniform3(-10.0..10.0f64),
        0.0..PI,
        -PI..PI,
        -3.1..3.1f64,
    )
        .prop_map(|(v, polar, azimuth, angle)| {
            let axis = [
                polar.sin() * azimuth.cos(),
                polar.sin() * azimuth.sin(),
                polar.cos(),
            ];
            Twist3::new(v, axis.map(|c| c * angle))
        })
}

/// Every attitude (roll and yaw over a full turn, pitch over a half turn).
fn pose() -> impl Strategy<Value = Se3> {
    (
        prop::array::uniform3(-10.0..10.0f64),
        -PI..PI,
        -FRAC_PI_2..FRAC_PI_2,
        -PI..PI,
    )
        .prop_map(|(p, roll, pitch, yaw)| Se3::new(p, roll, pitch, yaw))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn exp_matches_nalgebra(xi in twist()) {
        let ours = mat4(Se3::exp(xi).matrix());
        let general = mat4(xi.hat()).exp();
        prop_assert!(max_diff4(ours, general) < 1e-10 * (1.0 + xi.norm()));
    }

    #[test]
    fn log_of_exp_is_identity(xi in twist()) {
        prop_assert!(close(Se3::exp(xi).log(), xi, 1e-10 * (1.0 + xi.norm())));
    }

    #[test]
    fn exp_of_log_is_identity(g in pose()) {
        let xi = g.log();
        prop_assert!(vec3(xi.w).norm() <= PI + 1e-15);
        let back = Se3::exp(xi);
        prop_assert!(max_diff4(mat4(back.matrix()), mat4(g.matrix())) < 1e-10);
    }

    #[test]
    fn adjoint_is_conjugation(g in pose(), xi in twist()) {
        let c = mat4(g.matrix()) * mat4(xi.hat()) * mat4(g.inverse().matrix());
        let m: [[f64; 4]; 4] = std::array::from_fn(|r| std::array::from_fn(|k| c[(r, k)]));
        prop_assert!(close(g.adjoint(xi), Twist3::vee(&m), 1e-10));
        prop_assert!(close(g.adjoint_inv(xi), g.inverse().adjoint(xi), 1e-10));
        prop_assert!(close(g.adjoint_inv(g.adjoint(xi)), xi, 1e-9));
    }

    #[test]
    fn group_axioms(a in pose(), b in pose(), c in pose()) {
        let id = Matrix4::identity();
        prop_assert!(max_diff4(mat4((a * a.inverse()).matrix()), id) < 1e-12);
        prop_assert!(max_diff4(mat4((a.inverse() * a).matrix()), id) < 1e-12);
        prop_assert!(max_diff4(mat4((a * Se3::IDENTITY).matrix()), mat4(a.matrix())) < 1e-15);
        prop_assert!(max_diff4(mat4(((a * b) * c).matrix()), mat4((a * (b * c)).matrix())) < 1e-10);
        prop_assert!(max_diff4(mat4((a * b).matrix()), mat4(a.matrix()) * mat4(b.matrix())) < 1e-12);
        let inverse = mat4(a.matrix()).try_inverse().unwrap();
        prop_assert!(max_diff4(mat4(a.inverse().matrix()), inverse) < 1e-12);
        let between = inverse * mat4(b.matrix());
        prop_assert!(max_diff4(mat4(a.between(&b).matrix()), between) < 1e-11);
        prop_assert!((a * b).is_rigid(1e-14));
    }

    #[test]
    fn geodesic_is_the_chord_and_the_rotation_geodesic(a in pose(), b in pose(), left in 0.0..1.0f64) {
        // Through nalgebra's matrices: v = R_a^T (p_b - p_a), exp([w]_x) = R_a^T R_b.
        let (ra, rb) = (mat3(a.rotation_matrix()), mat3(b.rotation_matrix()));
        let xi = a.geodesic_log(&b);
        let chord = ra.transpose() * (vec3(b.p) - vec3(a.p));
        prop_assert!((vec3(xi.v) - chord).norm() < 1e-12 * (1.0 + chord.norm()));
        prop_assert!(vec3(xi.w).norm() <= PI + 1e-12);
        let turn = Rotation3::from_scaled_axis(vec3(xi.w)).into_inner();
        prop_assert!(max_diff3(turn, ra.transpose() * rb) < 1e-10);
        // The point with `left` of the way to go: p_b + left (p_a - p_b), R_b exp(-left [w]_x).
        let g = a.geodesic_point(&b, left);
        let p = vec3(b.p) + (vec3(a.p) - vec3(b.p)) * left;
        prop_assert!((vec3(g.p) - p).norm() < 1e-12 * (1.0 + p.norm()));
        let r = rb * Rotation3::from_scaled_axis(vec3(xi.w) * -left).into_inner();
        prop_assert!(max_diff3(mat3(g.rotation_matrix()), r) < 1e-10);
    }

    #[test]
    fn exp_is_a_one_parameter_subgroup(xi in twist(), s in 0.0..1.0f64) {
        let split = Se3::exp(xi * s) * Se3::exp(xi * (1.0 - s));
        let whole = mat4(Se3::exp(xi).matrix());
        prop_assert!(max_diff4(mat4(split.matrix()), whole) < 1e-10 * (1.0 + xi.norm()));
    }
}
