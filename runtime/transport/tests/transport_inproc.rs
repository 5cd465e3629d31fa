//! Transport inside one process (two nodes, two threads): quick checks of delivery semantics.

mod transport_common;

use std::time::Duration;

use formation_lie::{Se2, Twist};
use formation_transport::{
    Delivery, RunNamespace, ServiceLimits, StateMsg, StatePublisher, StateSubscriber,
};
use transport_common::WipeOnDrop;

#[test]
fn lossless_blocks_publisher_thread() {
    let guard = WipeOnDrop(RunNamespace::fresh());
    let ns = &guard.0;
    let lim = ServiceLimits {
        buffer: 4,
        max_batch: 2,
        delivery: Delivery::Lossless,
        ..ServiceLimits::default()
    };
    {
        let node = ns.create_node("sub").expect("node");
        let sub = StateSubscriber::<StateMsg>::open(&node, "a", &lim).expect("sub");
        let ns2 = ns.clone();
        let t = std::thread::spawn(move || {
            let node = ns2.create_node("pub").expect("node");
            let p = StatePublisher::create(&node, "a", &lim).expect("pub");
            while p.subscribers() == 0 {
                std::thread::sleep(Duration::from_millis(1));
            }
            for i in 0..100u64 {
                let m = StateMsg::new(i, 0.0, Se2::IDENTITY, Twist::ZERO);
                let n = p.publish(&[m]).expect("publish");
                if i < 10 {
                    eprintln!("publish {i} delivered to {n}");
                }
            }
        });
        let mut got = Vec::new();
        let mut spins = 0;
        while got.len() < 100 && spins < 2000 {
            sub.drain(|m| got.push(m.step)).expect("drain");
            std::thread::sleep(Duration::from_millis(2));
            spins += 1;
        }
        t.join().expect("join");
        sub.drain(|m| got.push(m.step)).expect("drain");
        assert_eq!(got, (0..100).collect::<Vec<_>>());
    }
    ns.wipe().expect("wipe");
    assert!(ns.leftovers().is_empty());
}

/// The waiter keeps its timer armed across a wait that an event ended: waiting again
/// for the same deadline still ends at that deadline, and an expiry left over from an
/// earlier deadline never ends a later wait early. (Lower bounds only: no timing.)
#[test]
fn waiter_deadlines_survive_early_wakes_and_stale_expiries() {
    use formation_transport::{Waiter, monotonic_ns};
    let guard = WipeOnDrop(RunNamespace::fresh());
    let ns = &guard.0;
    let lim = ServiceLimits {
        delivery: Delivery::Latest,
        max_batch: 1,
        ..ServiceLimits::default()
    };
    {
        let node = ns.create_node("both").expect("node");
        let p = StatePublisher::create(&node, "a", &lim).expect("pub");
        let sub = StateSubscriber::<StateMsg>::open(&node, "a", &lim).expect("sub");
        while !sub.connect().expect("connect") || p.subscribers() == 0 {
            std::thread::sleep(Duration::from_millis(1));
        }
        let waiter = Waiter::new().expect("waiter");
        let msg = StateMsg::new(0, 0.0, Se2::IDENTITY, Twist::ZERO);
        let ms = 1_000_000;
        // An event before the deadline ends the wait; the same deadline again is kept.
        let deadline = monotonic_ns() + 40 * ms;
        p.publish(&[msg]).expect("publish");
        assert!(waiter.wait_until(&[&sub], deadline).expect("wait"));
        sub.drain(|_| {}).expect("drain");
        assert!(!waiter.wait_until(&[&sub], deadline).expect("wait"));
        assert!(monotonic_ns() >= deadline, "woke before the deadline");
        // A timer armed for a short deadline, left to expire unseen, then a later one.
        let short = monotonic_ns() + 5 * ms;
        p.publish(&[msg]).expect("publish");
        assert!(waiter.wait_until(&[&sub], short).expect("wait"));
        sub.drain(|_| {}).expect("drain");
        std::thread::sleep(Duration::from_millis(20));
        let later = monotonic_ns() + 30 * ms;
        assert!(!waiter.wait_until(&[&sub], later).expect("wait"));
        assert!(monotonic_ns() >= later, "a stale expiry ended a later wait");
        // And a relative wait after all that.
        let before = monotonic_ns();
        assert!(
            !waiter
                .wait(&[&sub], Duration::from_millis(10))
                .expect("wait")
        );
        assert!(monotonic_ns() >= before + 10 * ms);
    }
    ns.wipe().expect("wipe");
}
