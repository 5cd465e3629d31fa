//! The observers' path inside one process (two nodes, two threads): an observer that
//! never reads never holds a lossless publisher back, and the services carry the
//! message type that run.json and docs/records-and-live-view.md ("Attaching to a
//! live run") state.

mod transport_common;

use std::sync::mpsc;
use std::time::Duration;

use formation_lie::{Se2, Twist};
use formation_transport::iceoryx2::prelude::*;
use formation_transport::{
    Delivery, ObserverSubscriber, RunNamespace, ServiceLimits, StateMsg, StatePublisher,
    StateSubscriber, TYPE_NAME,
};
use transport_common::WipeOnDrop;

const SAMPLES: u64 = 100;

/// Lossless limits with a stall timeout short enough that a publisher held back by
/// anyone fails the test quickly instead of waiting it out.
fn lossless_with_observers(observers: usize) -> ServiceLimits {
    ServiceLimits {
        buffer: 4,
        max_batch: 2,
        observers,
        delivery: Delivery::Lossless,
        stall_timeout: Duration::from_secs(2),
        ..ServiceLimits::default()
    }
}

fn opened<T>(mut attempt: impl FnMut() -> Option<T>) -> T {
    for _ in 0..5000 {
        if let Some(v) = attempt() {
            return v;
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    panic!("not open after 5 s");
}

#[test]
fn an_observer_that_never_reads_never_holds_a_lossless_publisher_back() {
    let guard = WipeOnDrop(RunNamespace::fresh());
    let ns = &guard.0;
    let lim = lossless_with_observers(1);
    {
        let node = ns.create_node("readers").expect("node");
        let sub = StateSubscriber::<StateMsg>::open(&node, "a", &lim).expect("sub");
        let (go_tx, go_rx) = mpsc::channel::<()>();
        let ns2 = ns.clone();
        let publisher = std::thread::spawn(move || {
            let node = ns2.create_node("pub").expect("node");
            let p = StatePublisher::create(&node, "a", &lim).expect("pub");
            go_rx.recv().expect("go");
            while p.subscribers() == 0 {
                std::thread::sleep(Duration::from_millis(1));
            }
            for i in 0..SAMPLES {
                let m = StateMsg::new(i, 0.0, Se2::IDENTITY, Twist::ZERO);
                // Fails after the stall timeout if any reader held it back.
                p.publish(&[m, m]).expect("publish");
            }
            assert!(p.take_observer_fault().is_none());
        });
        let observer = opened(|| ObserverSubscriber::<StateMsg>::open(&node, "a").ok());
        assert_eq!(observer.service_name(), "observe/a");
        // A reader connects to a publisher when it reads: once the publisher's port is
        // there, read once (nothing yet) so that the observer holds its end of the
        // connection before the publisher comes and goes (as `top`, reading every
        // 20 ms, does); a reader that never read while the publisher lived has no
        // connection to keep its last samples in.
        opened(|| (observer.publishers() > 0).then_some(()));
        assert_eq!(observer.drain(|_| {}).expect("drain"), 0);
        go_tx.send(()).expect("go");
        let mut got = Vec::new();
        while got.len() < 2 * SAMPLES as usize {
            sub.drain(|m| got.push(m.step)).expect("drain");
            std::thread::sleep(Duration::from_millis(1));
        }
        publisher.join().expect("the publisher failed");
        let every: Vec<u64> = (0..SAMPLES).flat_map(|i| [i, i]).collect();
        assert_eq!(got, every, "the run's own subscriber lost states");
        // The observer's queue filled up and kept the newest samples: a lossless
        // publisher waiting for it would have stalled after the 4th.
        let mut queued = Vec::new();
        let samples = observer.drain(|m| queued.push(m.step)).expect("drain");
        assert_eq!(samples, lim.buffer);
        let newest: Vec<u64> = (SAMPLES - lim.buffer as u64..SAMPLES)
            .flat_map(|i| [i, i])
            .collect();
        assert_eq!(queued, newest);
    }
    ns.wipe().expect("wipe");
    assert!(ns.leftovers().is_empty());
}

#[test]
fn observers_get_the_published_states_bit_for_bit_and_only_their_own_slots() {
    let guard = WipeOnDrop(RunNamespace::fresh());
    let ns = &guard.0;
    let lim = ServiceLimits {
        delivery: Delivery::Latest,
        max_batch: 1,
        ..lossless_with_observers(2)
    };
    {
        let node = ns.create_node("both").expect("node");
        let p = StatePublisher::create(&node, "a", &lim).expect("pub");
        let first = ObserverSubscriber::<StateMsg>::open(&node, "a").expect("first observer");
        let second = ObserverSubscriber::open(&node, "a").expect("second observer");
        let third = ObserverSubscriber::<StateMsg>::open(&node, "a");
        assert!(third.is_err(), "a third observer found a slot of two");
        // No observer counts as one of the run's subscribers.
        assert_eq!(p.subscribers(), 0);
        let pose = Se2::new(1.5, -2.25, 0.7);
        let twist = Twist {
            vx: 0.1,
            vy: -0.2,
            omega: 1e-300,
        };
        let sent = StateMsg::new(7, 0.07, pose, twist);
        p.publish(&[sent]).expect("publish");
        for observer in [&first, &second] {
            let mut got = Vec::new();
            observer.drain(|m| got.push(*m)).expect("drain");
            assert_eq!(got.len(), 1);
            assert_ne!(got[0].sent_ns, 0, "stamped as on the state service");
            let unstamped = StateMsg {
                sent_ns: 0,
                ..got[0]
            };
            assert!(unstamped.bit_eq(&sent), "{:?} != {sent:?}", got[0]);
        }
    }
    ns.wipe().expect("wipe");
    assert!(ns.leftovers().is_empty());
}

/// The type as iceoryx2 records it in the services' static configs (what a client in
/// another language must declare): `FormationStateV2`, 104 bytes aligned to 8, in a
/// slice, under the unit header `()`.
#[test]
fn the_services_carry_the_documented_message_type() {
    let guard = WipeOnDrop(RunNamespace::fresh());
    let ns = &guard.0;
    let lim = lossless_with_observers(1);
    {
        let node = ns.create_node("pub").expect("node");
        let _p = StatePublisher::<StateMsg>::create(&node, "a", &lim).expect("pub");
        for name in ["state/a", "observe/a"] {
            let service = node
                .service_builder(&ServiceName::new(name).expect("name"))
                .publish_subscribe::<[StateMsg]>()
                .open()
                .expect("open");
            let types = service.static_config().message_type_details();
            assert_eq!(types.payload.type_name().to_string(), TYPE_NAME, "{name}");
            assert_eq!(types.payload.size(), 104, "{name}");
            assert_eq!(types.payload.alignment(), 8, "{name}");
            assert_eq!(types.user_header.type_name().to_string(), "()", "{name}");
            assert_eq!(types.user_header.size(), 0, "{name}");
        }
    }
    ns.wipe().expect("wipe");
    assert!(ns.leftovers().is_empty());
}
