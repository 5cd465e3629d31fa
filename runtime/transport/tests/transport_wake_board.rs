//! The wake board: futex words shared through the run's file, each test with two
//! mappings of it (as two processes have) and real futex calls; waits checked by what
//! they return (rung or not), with lower bounds only, never an upper time.

mod transport_common;

use std::time::Duration;

use formation_lie::{Se2, Twist};
use formation_transport::{
    Delivery, ParentWait, RunNamespace, ServiceLimits, StateMsg, StatePublisher, StateSubscriber,
    TransportError, Waiter, WakeBoard, monotonic_ns,
};
use transport_common::WipeOnDrop;

const MS: u64 = 1_000_000;

#[test]
fn a_ring_wakes_a_waiter_of_another_mapping() {
    let guard = WipeOnDrop(RunNamespace::fresh());
    let ns = &guard.0;
    let child = WakeBoard::open(ns, 4).expect("board");
    let parent = WakeBoard::open(ns, 4).expect("board again");
    let word = child.word(2).expect("slot 2");
    let ringer = parent.word(2).expect("slot 2");
    let waiter = std::thread::spawn(move || {
        let listening = word.listen();
        // Far enough that only a ring ends it before then.
        let deadline = monotonic_ns() + 20_000 * MS;
        let rung = listening.wait_until(deadline);
        (rung, monotonic_ns() < deadline)
    });
    // Ring until the waiter has returned (a ring before it listens is not for it).
    while !waiter.is_finished() {
        ringer.ring().expect("ring");
        std::thread::sleep(Duration::from_millis(5));
    }
    let (rung, before_deadline) = waiter.join().expect("join");
    assert!(rung.expect("wait"), "rung");
    assert!(before_deadline, "woken by the ring, not by its deadline");
    drop((child, parent));
    ns.wipe().expect("wipe");
    assert!(ns.leftovers().is_empty(), "{:?}", ns.leftovers());
}

#[test]
fn a_ring_between_reading_and_sleeping_is_not_slept_through() {
    let guard = WipeOnDrop(RunNamespace::fresh());
    let ns = &guard.0;
    let board = WakeBoard::open(ns, 1).expect("board");
    let word = board.word(0).expect("slot 0");
    let other = WakeBoard::open(ns, 1)
        .expect("board")
        .word(0)
        .expect("slot");
    let before = word.rung();
    let listening = word.listen();
    other.ring().expect("ring");
    assert_eq!(
        word.rung(),
        before.wrapping_add(1),
        "one ring, seen by both mappings"
    );
    // Already rung since it was read: no sleep at all, whatever the deadline.
    assert!(listening.wait_until(u64::MAX).expect("wait"));
}

#[test]
fn an_unrung_wait_ends_at_its_deadline() {
    let guard = WipeOnDrop(RunNamespace::fresh());
    let ns = &guard.0;
    let board = WakeBoard::open(ns, 3).expect("board");
    let word = board.word(1).expect("slot 1");
    let deadline = monotonic_ns() + 30 * MS;
    assert!(
        !word.listen().wait_until(deadline).expect("wait"),
        "not rung"
    );
    assert!(monotonic_ns() >= deadline, "returned before its deadline");
    // Ringing another slot does not end a wait on this one.
    let other = board.word(2).expect("slot 2");
    other.ring().expect("ring");
    let deadline = monotonic_ns() + 10 * MS;
    assert!(!word.listen().wait_until(deadline).expect("wait"));
}

#[test]
fn the_board_grows_to_the_slots_asked_and_refuses_what_it_is_not() {
    let guard = WipeOnDrop(RunNamespace::fresh());
    let ns = &guard.0;
    let small = WakeBoard::open(ns, 2).expect("board of 2");
    small.word(1).expect("slot 1").ring().expect("ring");
    assert!(matches!(
        small.word(2),
        Err(TransportError::WakeSlot { slot: 2, slots: 2 })
    ));
    let large = WakeBoard::open(ns, 9).expect("board of 9");
    assert_eq!(large.slots(), 9);
    assert!(large.word(8).is_ok());
    // Grown, not cleared: the ring before is still there.
    assert_eq!(large.word(1).expect("slot 1").rung(), 1);
    assert!(matches!(
        WakeBoard::open(ns, 0),
        Err(TransportError::WakeBoard { .. })
    ));
    drop((small, large));
    ns.wipe().expect("wipe");

    // Not a regular file: a symbolic link is not followed, a folder is refused.
    let guard = WipeOnDrop(RunNamespace::fresh());
    let ns = &guard.0;
    let path = WakeBoard::path(ns);
    std::fs::create_dir_all(ns.root()).expect("root");
    let target = ns.root().join("elsewhere");
    std::fs::write(&target, [0u8; 64]).expect("target");
    std::os::unix::fs::symlink(&target, &path).expect("symlink");
    let e = WakeBoard::open(ns, 1).expect_err("a link is refused");
    assert!(e.to_string().contains("wake board"), "{e}");
    std::fs::remove_file(&path).expect("unlink");
    std::fs::create_dir(&path).expect("folder");
    let e = WakeBoard::open(ns, 1).expect_err("a folder is refused");
    assert!(e.to_string().contains(&path.display().to_string()), "{e}");
}

/// A subscriber opened without a listener: the waiter refuses it, and a parent wait on
/// the board sees a sample that was queued before it looked (level-triggered) and one
/// published while it sleeps (the subscriber in a thread of its own, as a child).
#[test]
fn parent_wait_on_the_board_is_level_triggered() {
    let guard = WipeOnDrop(RunNamespace::fresh());
    let ns = &guard.0;
    let lim = ServiceLimits {
        delivery: Delivery::Latest,
        max_batch: 1,
        ..ServiceLimits::default()
    };
    {
        let node = ns.create_node("parent").expect("node");
        let board = WakeBoard::open(ns, 1).expect("board");
        let p = StatePublisher::create(&node, "a", &lim)
            .expect("pub")
            .ringing(board.word(0).expect("slot"));
        let msg = |i| StateMsg::new(i, 0.0, Se2::IDENTITY, Twist::ZERO);
        let (to_parent, from_child) = std::sync::mpsc::channel();
        let (to_child, from_parent) = std::sync::mpsc::channel::<()>();
        let child_ns = ns.clone();
        let child = std::thread::spawn(move || {
            let node = child_ns.create_node("child").expect("node");
            let sub = StateSubscriber::<StateMsg>::open_unheard(&node, "a", &lim).expect("sub");
            while !sub.connect().expect("connect") {
                std::thread::sleep(Duration::from_millis(1));
            }
            let refused = Waiter::new().expect("waiter").wait(&[&sub], Duration::ZERO);
            assert!(matches!(refused, Err(TransportError::NoListener { .. })));
            let board = WakeBoard::open(&child_ns, 1).expect("board");
            let wait = ParentWait::Board(board.word(0).expect("slot"));
            to_parent.send(()).expect("connected");
            from_parent.recv().expect("step 0 published");
            assert!(
                wait.wait(&sub, Duration::from_secs(20)).expect("wait"),
                "queued"
            );
            assert!(
                wait.wait(&sub, Duration::from_secs(20)).expect("wait"),
                "still queued"
            );
            let mut got = Vec::new();
            sub.drain(|m| got.push(m.step)).expect("drain");
            assert_eq!(got, [0]);
            let deadline = monotonic_ns() + 20 * MS;
            assert!(!wait.wait_until(&sub, deadline).expect("wait"), "drained");
            assert!(monotonic_ns() >= deadline);
            to_parent.send(()).expect("sleeping next");
            // The parent publishes step 1 while this sleeps (or just before: queued).
            assert!(
                wait.wait(&sub, Duration::from_secs(20)).expect("wait"),
                "rung"
            );
            sub.drain(|m| got.push(m.step)).expect("drain");
            got
        });
        from_child.recv().expect("child connected");
        while p.subscribers() == 0 {
            std::thread::sleep(Duration::from_millis(1));
        }
        p.publish(&[msg(0)]).expect("publish");
        to_child.send(()).expect("tell the child");
        from_child.recv().expect("child about to sleep");
        std::thread::sleep(Duration::from_millis(20));
        p.publish(&[msg(1)]).expect("publish");
        assert_eq!(child.join().expect("child"), [0, 1]);
    }
    ns.wipe().expect("wipe");
    assert!(ns.leftovers().is_empty(), "{:?}", ns.leftovers());
}
