//! The SE(3) state sample: its layout, its checks, and that a receiver of the other
//! group rejects it on every path (shared memory, the wire, a sample's layout word).

mod transport_common;

use formation_lie::{Se2, Se3, Twist, Twist3};
use formation_transport::{
    LAYOUT, LAYOUT3, RunNamespace, SampleFault, ServiceLimits, Spoil, StateMsg, StateMsg3,
    StatePublisher, StateSample, StateSubscriber, TransportError, decode, encode,
};
use transport_common::WipeOnDrop;

fn pose() -> Se3 {
    Se3::new([1.5, -2.25, 0.75], 0.3, -0.2, 2.9)
}

fn twist() -> Twist3 {
    Twist3 {
        v: [1.0, -0.5, 0.25],
        w: [0.1, -0.2, 0.3],
    }
}

#[test]
fn an_se3_sample_is_152_bytes_and_round_trips_its_pose_and_twist() {
    assert_eq!(core::mem::size_of::<StateMsg3>(), 152);
    assert_eq!(StateMsg3::WORDS * 8, 152);
    let m = StateMsg3::new(42, 0.42, pose(), twist());
    assert_eq!(m.layout, LAYOUT3);
    assert_eq!((m.step(), m.input_step(), m.sent_ns()), (42, 42, 0));
    assert_eq!(m.pose(), pose());
    assert_eq!(m.twist(), twist());
    m.check().expect("valid");
    StateMsg3::default().check().expect("default is valid");
    let back = StateMsg3::from_words(m.stamped(7).with_input(41, 9).words());
    assert_eq!(
        (back.sent_ns, back.input_step, back.input_age_ns),
        (7, 41, 9)
    );
    assert!(back.with_input(42, 0).stamped(0).bit_eq(&m));
}

#[test]
fn the_layout_word_names_the_group() {
    // Magic "FMST", then the group byte: 0 for SE(2) (as it always was), 3 for SE(3).
    assert_eq!(LAYOUT >> 32, LAYOUT3 >> 32);
    assert_eq!((LAYOUT >> 24) & 0xff, 0);
    assert_eq!((LAYOUT3 >> 24) & 0xff, 3);
    assert_eq!(LAYOUT3 & 0xffff, 152);
    assert_eq!(LAYOUT & 0xffff, 104);
}

#[test]
fn check_rejects_nan_a_non_unit_quaternion_and_another_layout() {
    let good = StateMsg3::new(1, 0.1, pose(), twist());
    for word in 2..16 {
        let mut w = good.words();
        w[word] = f64::NAN.to_bits();
        assert_eq!(
            StateMsg3::from_words(w).check(),
            Err(SampleFault::NonFinite),
            "word {word}"
        );
    }
    assert!(matches!(
        good.spoiled(Spoil::NotRigid).check(),
        Err(SampleFault::NotUnit { .. })
    ));
    // |q| = 1 + 1e-8: |q|^2 - 1 = 2e-8, above the 1e-9 tolerance.
    let k = 1.0 + 1e-8;
    let drifted = StateMsg3 {
        qw: good.qw * k,
        qx: good.qx * k,
        qy: good.qy * k,
        qz: good.qz * k,
        ..good
    };
    assert!(matches!(drifted.check(), Err(SampleFault::NotUnit { .. })));
    assert_eq!(
        good.spoiled(Spoil::NonFinite).check(),
        Err(SampleFault::NonFinite)
    );
    // An SE(2) sender's word in an SE(3) sample (and the other way round).
    let se2_word = StateMsg3 {
        layout: LAYOUT,
        ..good
    };
    assert_eq!(
        se2_word.check(),
        Err(SampleFault::WrongLayout {
            found: LAYOUT,
            expected: LAYOUT3
        })
    );
    let se3_word = StateMsg {
        layout: LAYOUT3,
        ..StateMsg::new(1, 0.1, Se2::new(1.0, 2.0, 0.5), Twist::ZERO)
    };
    assert!(matches!(
        se3_word.check(),
        Err(SampleFault::WrongLayout { .. })
    ));
}

#[test]
fn a_batch_of_the_other_group_is_refused_on_the_wire() {
    let tag = 0x1234;
    let se3: Vec<StateMsg3> = (0..4)
        .map(|i| StateMsg3::new(i, 0.01 * i as f64, pose(), twist()))
        .collect();
    let bytes = encode(tag, &se3);
    let mut back: Vec<StateMsg3> = Vec::new();
    decode(tag, &bytes, &mut back).expect("an SE(3) batch");
    assert!(back.iter().zip(&se3).all(|(a, b)| a.bit_eq(b)));
    // Four SE(3) states are 76 words: not a whole number of 13-word SE(2) states.
    let mut as_se2: Vec<StateMsg> = Vec::new();
    assert!(decode(tag, &bytes, &mut as_se2).is_err());
    // 19 SE(2) states are 247 words = 13 SE(3) states: the count is refused (the
    // header says 19), and were it not, every state's layout word would be.
    let se2: Vec<StateMsg> = (0..19)
        .map(|i| StateMsg::new(i, 0.0, Se2::new(1.0, 2.0, 0.5), Twist::ZERO))
        .collect();
    let mut as_se3: Vec<StateMsg3> = Vec::new();
    assert!(decode(tag, &encode(tag, &se2), &mut as_se3).is_err());
    assert!(as_se3.is_empty());
}

#[test]
fn an_se2_port_cannot_open_an_se3_agents_service_and_se3_ports_carry_its_states() {
    let ns = RunNamespace::fresh();
    let _wipe = WipeOnDrop(ns.clone());
    let node = ns.create_node("se3test").expect("node");
    let limits = ServiceLimits::default();
    let publisher = StatePublisher::<StateMsg3>::create(&node, "v1", &limits).expect("publisher");
    let subscriber = StateSubscriber::<StateMsg3>::open(&node, "v1", &limits).expect("subscriber");
    assert!(subscriber.connect().expect("connect"));
    assert_eq!(publisher.subscribers(), 1);
    // The other group's payload type: iceoryx2 refuses to open the service.
    match StateSubscriber::<StateMsg>::open(&node, "v1", &limits) {
        Err(TransportError::OpenService { service, .. }) => assert_eq!(service, "state/v1"),
        other => panic!("an SE(2) subscriber opened an SE(3) service: {other:?}"),
    }
    match StatePublisher::<StateMsg>::create(&node, "v1", &limits) {
        Err(TransportError::OpenService { .. }) => {}
        other => panic!("an SE(2) publisher opened an SE(3) service: {other:?}"),
    }
    let sent = StateMsg3::new(3, 0.03, pose(), twist());
    publisher.publish(&[sent]).expect("publish");
    let mut got = Vec::new();
    subscriber.drain(|m| got.push(*m)).expect("drain");
    assert_eq!(got.len(), 1);
    assert!(got[0].sent_ns > 0);
    assert!(got[0].stamped(0).bit_eq(&sent));
}
