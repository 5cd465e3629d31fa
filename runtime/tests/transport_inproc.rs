//! Transport inside one process (two nodes, two threads): quick checks of delivery semantics.

mod transport_common;

use std::time::Duration;

use formation_runtime::lie::{Se2, Twist};
use formation_runtime::transport::{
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
        let sub = StateSubscriber::open(&node, "a", &lim).expect("sub");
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
