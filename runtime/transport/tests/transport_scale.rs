//! Scale: one process holding 1024 publishers and a monitor-like 1024 subscribers + one
//! Waiter over all listeners; also measures the file descriptors each port costs.

mod transport_common;

use std::time::{Duration, Instant};

use formation_lie::{Se2, Twist};
use formation_transport::{
    Delivery, RunNamespace, ServiceLimits, StateMsg, StatePublisher, StateSubscriber, Waiter,
    open_fds, raise_fd_limit,
};
use transport_common::WipeOnDrop;

const AGENTS: usize = 1024;

#[test]
fn monitor_holds_1024_subscribers_and_waits_on_all() {
    let limit = raise_fd_limit().expect("fd limit");
    let guard = WipeOnDrop(RunNamespace::fresh());
    let ns = &guard.0;
    let lim = ServiceLimits {
        max_batch: 1,
        ..ServiceLimits::for_fanout(1, true, Delivery::Latest)
    };
    {
        let fds0 = open_fds();
        let t0 = Instant::now();
        let pub_node = ns.create_node("agents").expect("node");
        let pubs: Vec<StatePublisher<StateMsg>> = (0..AGENTS)
            .map(|i| StatePublisher::create(&pub_node, &format!("a{i}"), &lim).expect("pub"))
            .collect();
        let fds1 = open_fds();
        let t1 = Instant::now();
        let mon = ns.create_node("monitor").expect("node");
        let subs: Vec<StateSubscriber<StateMsg>> = (0..AGENTS)
            .map(|i| StateSubscriber::open(&mon, &format!("a{i}"), &lim).expect("sub"))
            .collect();
        let fds2 = open_fds();
        let t2 = Instant::now();
        assert!(subs.iter().all(StateSubscriber::is_connected));
        assert!(pubs.iter().all(|p| p.subscribers() == 1));
        let refs: Vec<&StateSubscriber<StateMsg>> = subs.iter().collect();
        let waiter = Waiter::new().expect("waiter");
        // Drain the start-up events (publisher-created).
        while waiter.wait(&refs, Duration::ZERO).expect("wait") {
            for s in &refs {
                s.drain(|_| {}).expect("drain");
            }
        }
        assert!(!waiter.wait(&refs, Duration::from_millis(20)).expect("wait"));
        let m = StateMsg::new(7, 0.07, Se2::new(1.0, 2.0, 0.3), Twist::new(0.1, 0.0, 0.2));
        pubs[777].publish(&[m]).expect("publish");
        let w0 = Instant::now();
        assert!(waiter.wait(&refs, Duration::from_secs(5)).expect("wait"));
        let woke = w0.elapsed();
        let mut from = Vec::new();
        for (i, s) in subs.iter().enumerate() {
            s.drain(|msg| from.push((i, msg.step))).expect("drain");
        }
        assert_eq!(from, vec![(777, 7)]);
        let w1 = Instant::now();
        for _ in 0..100 {
            waiter.wait(&refs, Duration::ZERO).expect("wait");
        }
        let per_wait = w1.elapsed() / 100;
        let shm_kb: u64 = std::fs::read_dir("/dev/shm")
            .map(|d| {
                d.filter_map(Result::ok)
                    .filter(|e| e.file_name().to_string_lossy().starts_with(ns.prefix()))
                    .filter_map(|e| e.metadata().ok())
                    .map(|m| m.len() / 1024)
                    .sum()
            })
            .unwrap_or(0);
        eprintln!(
            "scale: fd limit {limit}; fds {fds0} -> {fds1} with {AGENTS} publishers ({:.2}/pub) -> {fds2} with {AGENTS} subscribers ({:.2}/sub); \
             create pubs {:?}, subs {:?}; wake {woke:?}; idle wait over {AGENTS} {per_wait:?}; shm files {} (apparent {shm_kb} KiB); data segment bound {} B/pub",
            (fds1 - fds0) as f64 / AGENTS as f64,
            (fds2 - fds1) as f64 / AGENTS as f64,
            t1 - t0,
            t2 - t1,
            ns.leftovers().len(),
            lim.data_segment_bytes(),
        );
    }
    ns.wipe().expect("wipe");
    assert!(ns.leftovers().is_empty());
}
