//! The state message alone: layout, round trip of pose and twist, and the sample checks.

use formation_lie::{Se2, Twist};
use formation_transport::{
    LAYOUT, RunNamespace, SampleFault, ServiceLimits, StateMsg, TransportError, monotonic_ns,
};

#[test]
fn round_trip_and_size() {
    assert_eq!(core::mem::size_of::<StateMsg>(), 104);
    let pose = Se2::new(1.5, -2.25, 0.7);
    let twist = Twist::new(0.1, -0.2, 0.3);
    let m = StateMsg::new(42, 0.42, pose, twist);
    assert_eq!(m.layout, LAYOUT);
    assert_eq!(m.step, 42);
    assert_eq!(m.pose(), pose);
    assert_eq!(m.twist(), twist);
    assert_eq!(m.sent_ns, 0);
    m.check().expect("valid");
    StateMsg::default().check().expect("default is valid");
}

#[test]
fn check_rejects_nan_non_rigid_and_wrong_layout() {
    let good = StateMsg::new(1, 0.1, Se2::new(0.0, 0.0, 1.0), Twist::ZERO);
    for field in 0..8 {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut m = good;
            match field {
                0 => m.t = bad,
                1 => m.cos = bad,
                2 => m.sin = bad,
                3 => m.x = bad,
                4 => m.y = bad,
                5 => m.vx = bad,
                6 => m.vy = bad,
                _ => m.omega = bad,
            }
            assert_eq!(
                m.check(),
                Err(SampleFault::NonFinite),
                "field {field} = {bad}"
            );
        }
    }
    let mut m = good;
    m.cos *= 1.0 + 1e-6;
    assert!(matches!(m.check(), Err(SampleFault::NotRigid { .. })));
    let mut m = good;
    m.cos = 0.0;
    m.sin = 0.0;
    assert!(matches!(m.check(), Err(SampleFault::NotRigid { .. })));
    let mut m = good;
    m.layout = LAYOUT ^ 1;
    assert!(matches!(m.check(), Err(SampleFault::WrongLayout { .. })));
    let m = StateMsg { layout: 0, ..good };
    assert!(matches!(
        m.check(),
        Err(SampleFault::WrongLayout { found: 0, .. })
    ));
}

#[test]
fn bit_eq_sees_negative_zero_and_nan_bits() {
    let a = StateMsg::new(1, 0.0, Se2::IDENTITY, Twist::ZERO);
    let b = StateMsg { t: -0.0, ..a };
    assert_eq!(a, b, "PartialEq says equal");
    assert!(!a.bit_eq(&b), "bits differ");
    let n = StateMsg { x: f64::NAN, ..a };
    assert!(n.bit_eq(&n));
}

#[test]
fn run_ids_are_validated() {
    for bad in ["", "ABC", "a-b", "a_b", "abcdefghijklm", "é"] {
        assert!(
            matches!(
                RunNamespace::new(bad),
                Err(TransportError::InvalidRunId { .. })
            ),
            "{bad:?} accepted"
        );
    }
    let ns = RunNamespace::new("abc123").expect("valid id");
    assert_eq!(ns.id(), "abc123");
    assert_eq!(ns.prefix(), "fmabc123_");
    assert!(ns.root().ends_with("abc123"));
    let a = RunNamespace::fresh();
    let b = RunNamespace::fresh();
    assert_ne!(a.id(), b.id());
    assert!(RunNamespace::new(a.id()).is_ok());
    assert!(a.leftovers().is_empty());
}

#[test]
fn limits_are_validated_and_clock_moves() {
    ServiceLimits::default().validate().expect("defaults valid");
    let zero = ServiceLimits {
        buffer: 0,
        ..ServiceLimits::default()
    };
    assert!(zero.validate().is_err());
    let t0 = monotonic_ns();
    let t1 = monotonic_ns();
    assert!(t0 > 0 && t1 >= t0);
}
