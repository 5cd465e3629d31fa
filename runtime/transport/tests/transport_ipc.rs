//! Transport between real processes over real shared memory: the test binary re-executes
//! itself as the publisher process (role chosen by an env var), the test subscribes.

mod transport_common;

use std::time::{Duration, Instant};

use formation_transport::{
    Delivery, RunNamespace, ServiceLimits, StateMsg, StatePublisher, StateSubscriber,
    TransportError, Waiter,
};
use transport_common::{
    ChildGuard, WipeOnDrop, env, env_usize, role, same_bits, shm_with_prefix, state, wait_for,
};

const ENTRY: &str = "child_entry";

fn limits(delivery: &str, buffer: usize, batch: usize) -> ServiceLimits {
    ServiceLimits {
        max_subscribers: 3,
        observers: 0,
        max_publishers: 2,
        max_nodes: 4,
        buffer,
        max_batch: batch,
        delivery: match delivery {
            "lossless" => Delivery::Lossless,
            _ => Delivery::Latest,
        },
        stall_timeout: Duration::from_secs(30),
    }
}

/// The child side. Without the role env var (a normal test run) it does nothing.
#[test]
fn child_entry() {
    let Some(role) = role() else { return };
    if role == "stuck-subscriber" {
        return stuck_subscriber();
    }
    if role == "half-creator" {
        return half_creator();
    }
    if role == "unsized-creator" {
        return unsized_creator();
    }
    if role == "cleaner" {
        let ns = RunNamespace::new(&env("FT_RUN")).expect("namespace");
        let cleaned = ns.remove_dead_nodes().expect("cleanup");
        println!("@@CLEANED {cleaned}");
        return;
    }
    assert_eq!(role, "publish", "unknown role");
    let ns = RunNamespace::new(&env("FT_RUN")).expect("namespace");
    let agent = env("FT_AGENT");
    let total = env_usize("FT_TOTAL") as u64;
    let batch = env_usize("FT_BATCH");
    let marker: f64 = env("FT_MARKER").parse().expect("marker");
    let lim = limits(&env("FT_DELIVERY"), env_usize("FT_BUFFER"), batch);
    let node = ns.create_node(&format!("pub-{agent}")).expect("node");
    let publisher = StatePublisher::create(&node, &agent, &lim).expect("publisher");
    println!("@@READY");
    // Start-up handshake: samples sent before a subscriber connects are lost.
    let subs = env_usize("FT_SUBS");
    assert!(
        wait_for(Duration::from_secs(20), || publisher.subscribers() >= subs),
        "subscribers never connected"
    );
    let mut step = 0u64;
    let mut buf = Vec::with_capacity(batch);
    while step < total {
        buf.clear();
        while buf.len() < batch && step < total {
            buf.push(state(step, marker));
            step += 1;
        }
        publisher.publish(&buf).expect("publish");
    }
    println!("@@DONE");
    // Stay until the subscribers are gone, so nothing is torn down under them.
    assert!(
        wait_for(Duration::from_secs(30), || publisher.subscribers() == 0),
        "subscribers never left"
    );
}

/// Child role: subscribes, connects, then never reads again (until killed).
fn stuck_subscriber() {
    let ns = RunNamespace::new(&env("FT_RUN")).expect("namespace");
    let lim = limits("lossless", env_usize("FT_BUFFER"), env_usize("FT_BATCH"));
    let node = ns.create_node("stuck").expect("node");
    let sub = StateSubscriber::<StateMsg>::open(&node, &env("FT_AGENT"), &lim).expect("subscriber");
    assert!(wait_for(Duration::from_secs(20), || sub
        .connect()
        .expect("connect")));
    println!("@@READY");
    std::thread::sleep(Duration::from_secs(120));
}

/// Child role: a process killed inside iceoryx2's service creation, at the point where it
/// has made its service tag and the service's static config (mode 0600, not yet written).
/// It leaves each service of `FT_HASHES` in that state and waits to be killed.
fn half_creator() {
    use iceoryx2::prelude::SemanticString;
    use std::os::unix::fs::OpenOptionsExt;
    let ns = RunNamespace::new(&env("FT_RUN")).expect("namespace");
    let node = ns.create_node("creator").expect("node");
    let global = &ns.config().global;
    let prefix = String::from_utf8_lossy(global.prefix.as_bytes()).into_owned();
    let node_dir = text_path(global.node_dir().as_bytes()).join(node.id().value().to_string());
    let service_dir = text_path(global.service_dir().as_bytes());
    std::fs::create_dir_all(&service_dir).expect("service folder");
    for hash in env("FT_HASHES").split(',') {
        std::fs::write(node_dir.join(format!("{prefix}{hash}.service_tag")), b"").expect("tag");
        std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .mode(0o600)
            .open(service_dir.join(format!("{prefix}{hash}.service")))
            .expect("static config being created");
    }
    println!("@@READY");
    std::thread::sleep(Duration::from_secs(120));
}

/// Child role: a process killed inside iceoryx2's creation of a service's dynamic config,
/// after `shm_open` and before `ftruncate`: it creates a0's service, empties the service's
/// dynamic config in /dev/shm to zero bytes (what such a creator leaves) and waits to be
/// killed.
fn unsized_creator() {
    let ns = RunNamespace::new(&env("FT_RUN")).expect("namespace");
    let node = ns.create_node("creator").expect("node");
    let lim = limits("lossless", 4, 3);
    let _sub = StateSubscriber::<StateMsg>::open(&node, "a0", &lim).expect("subscriber");
    let dynamic = dynamic_configs(&ns);
    assert!(!dynamic.is_empty(), "no dynamic config in /dev/shm");
    for path in &dynamic {
        std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .and_then(|f| f.set_len(0))
            .expect("emptying the dynamic config");
    }
    println!("@@READY");
    std::thread::sleep(Duration::from_secs(120));
}

/// This run's dynamic configs in /dev/shm.
fn dynamic_configs(ns: &RunNamespace) -> Vec<std::path::PathBuf> {
    shm_with_prefix(ns.prefix())
        .into_iter()
        .filter(|name| name.ends_with(".dynamic"))
        .map(|name| std::path::Path::new("/dev/shm").join(name))
        .collect()
}

fn text_path(bytes: &[u8]) -> std::path::PathBuf {
    std::path::PathBuf::from(String::from_utf8_lossy(bytes).into_owned())
}

/// The hashes (file names without prefix and suffix) of the static configs in `ns`.
fn service_hashes(ns: &RunNamespace) -> Vec<String> {
    use iceoryx2::prelude::SemanticString;
    let global = &ns.config().global;
    let prefix = String::from_utf8_lossy(global.prefix.as_bytes()).into_owned();
    let mut hashes: Vec<String> = std::fs::read_dir(text_path(global.service_dir().as_bytes()))
        .expect("service folder")
        .filter_map(Result::ok)
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            Some(
                name.strip_prefix(&prefix)?
                    .strip_suffix(".service")?
                    .to_string(),
            )
        })
        .collect();
    hashes.sort();
    hashes
}

fn spawn_publisher(
    ns: &RunNamespace,
    agent: &str,
    total: u64,
    batch: usize,
    delivery: &str,
    buffer: usize,
    marker: f64,
) -> ChildGuard {
    ChildGuard::spawn(
        ENTRY,
        "publish",
        &[
            ("FT_RUN", ns.id().to_string()),
            ("FT_AGENT", agent.to_string()),
            ("FT_TOTAL", total.to_string()),
            ("FT_BATCH", batch.to_string()),
            ("FT_DELIVERY", delivery.to_string()),
            ("FT_BUFFER", buffer.to_string()),
            ("FT_SUBS", "1".to_string()),
            ("FT_MARKER", marker.to_string()),
        ],
    )
}

/// Receives until `n` states arrived (or panics after `timeout`), sleeping `slow` per drain.
fn collect(
    sub: &StateSubscriber<StateMsg>,
    n: usize,
    slow: Duration,
    timeout: Duration,
) -> Vec<StateMsg> {
    let waiter = Waiter::new().expect("waiter");
    let mut got = Vec::with_capacity(n);
    let end = Instant::now() + timeout;
    while got.len() < n {
        assert!(
            Instant::now() < end,
            "only {} of {n} states arrived",
            got.len()
        );
        waiter
            .wait(&[sub], Duration::from_millis(100))
            .expect("wait");
        sub.drain(|m| got.push(*m)).expect("drain");
        if !slow.is_zero() {
            std::thread::sleep(slow);
        }
    }
    got
}

fn assert_stream(got: &[StateMsg], first: u64, marker: f64) {
    let mut last_sent = 0;
    for (k, m) in got.iter().enumerate() {
        let step = first + k as u64;
        assert_eq!(m.step, step, "out of order or missing at index {k}");
        assert!(
            same_bits(m, &state(step, marker)),
            "bits differ at step {step}"
        );
        m.check().expect("valid sample");
        assert!(
            m.sent_ns >= last_sent && m.sent_ns > 0,
            "sent_ns not monotonic"
        );
        last_sent = m.sent_ns;
    }
}

/// A publisher of a0 (lossless, `batch` a sample, `buffer` deep) in a child process
/// sends `total` states and `sub` receives every one, in order; then both end.
fn assert_carries(
    ns: &RunNamespace,
    sub: StateSubscriber<StateMsg>,
    total: u64,
    batch: usize,
    buffer: usize,
) {
    let mut child = spawn_publisher(ns, "a0", total, batch, "lossless", buffer, 0.0);
    let got = collect(
        &sub,
        total as usize,
        Duration::ZERO,
        Duration::from_secs(20),
    );
    assert_stream(&got, 0, 0.0);
    drop(sub);
    child.wait_success(Duration::from_secs(20));
}

fn finish(ns: &RunNamespace) {
    let removed = ns.wipe().expect("wipe");
    assert!(removed > 0, "nothing to wipe?");
    assert!(ns.leftovers().is_empty(), "leftovers: {:?}", ns.leftovers());
    assert!(shm_with_prefix(ns.prefix()).is_empty());
}

/// (a) 10_000 states in batches, lossless, slow subscriber with a 4-sample queue: the
/// publisher must block, never drop or overwrite; everything arrives in order, bit-identical.
#[test]
fn lossless_slow_subscriber_gets_every_state() {
    let guard = WipeOnDrop(RunNamespace::fresh());
    let ns = &guard.0;
    let lim = limits("lossless", 4, 7);
    {
        let node = ns.create_node("sub").expect("node");
        let sub = StateSubscriber::open(&node, "a0", &lim).expect("subscriber");
        let mut child = spawn_publisher(ns, "a0", 10_000, 7, "lossless", 4, 0.0);
        let got = collect(
            &sub,
            10_000,
            Duration::from_micros(500),
            Duration::from_secs(90),
        );
        assert_eq!(got.len(), 10_000);
        assert_stream(&got, 0, 0.0);
        child.expect_line("@@DONE", Duration::from_secs(10));
        assert_eq!(sub.publishers(), 1);
        drop(sub);
        child.wait_success(Duration::from_secs(20));
    }
    finish(ns);
}

/// Latest delivery never blocks: the publisher finishes 10_000 states while nobody reads;
/// the subscriber then finds only the newest `buffer` samples, still in order and intact.
#[test]
fn latest_overwrites_oldest_and_never_blocks() {
    let guard = WipeOnDrop(RunNamespace::fresh());
    let ns = &guard.0;
    let lim = limits("latest", 4, 10);
    {
        let node = ns.create_node("sub").expect("node");
        let sub = StateSubscriber::open(&node, "a0", &lim).expect("subscriber");
        let mut child = spawn_publisher(ns, "a0", 10_000, 10, "latest", 4, 0.0);
        // The handshake needs the subscriber side active until its port exists.
        assert!(wait_for(Duration::from_secs(20), || sub
            .connect()
            .expect("connect")));
        child.expect_line("@@DONE", Duration::from_secs(30));
        let mut got = Vec::new();
        sub.drain(|m| got.push(*m)).expect("drain");
        assert_eq!(got.len(), 40, "newest 4 samples of 10 states");
        assert_stream(&got, 9_960, 0.0);
        drop(sub);
        child.wait_success(Duration::from_secs(20));
    }
    finish(ns);
}

/// (b) Two runs with the same agent names do not see each other.
#[test]
fn namespaces_are_isolated() {
    let guard_a = WipeOnDrop(RunNamespace::fresh());
    let guard_b = WipeOnDrop(RunNamespace::fresh());
    let (ns_a, ns_b) = (&guard_a.0, &guard_b.0);
    assert_ne!(ns_a.id(), ns_b.id());
    let lim = limits("lossless", 16, 5);
    {
        let node_a = ns_a.create_node("a").expect("node a");
        let node_b = ns_b.create_node("b").expect("node b");
        let sub_a = StateSubscriber::open(&node_a, "x", &lim).expect("sub a");
        let sub_b = StateSubscriber::open(&node_b, "x", &lim).expect("sub b");
        let pub_a = StatePublisher::create(&node_a, "x", &lim).expect("pub a");
        let mut child = spawn_publisher(ns_b, "x", 50, 5, "lossless", 16, 2000.0);
        child.expect_line("@@READY", Duration::from_secs(20));
        assert!(sub_a.connect().expect("connect a"), "sub a sees pub a");
        assert!(wait_for(Duration::from_secs(20), || sub_b
            .connect()
            .expect("connect b")));
        assert_eq!(pub_a.subscribers(), 1, "run a sees a subscriber of run b");
        for chunk in (0..50).collect::<Vec<u64>>().chunks(5) {
            let batch: Vec<StateMsg> = chunk.iter().map(|&i| state(i, 1000.0)).collect();
            pub_a.publish(&batch).expect("publish a");
        }
        let got_a = collect(&sub_a, 50, Duration::ZERO, Duration::from_secs(20));
        let got_b = collect(&sub_b, 50, Duration::ZERO, Duration::from_secs(20));
        assert_stream(&got_a, 0, 1000.0);
        assert_stream(&got_b, 0, 2000.0);
        assert_eq!(sub_a.publishers(), 1);
        assert_eq!(sub_b.publishers(), 1);
        drop(sub_b);
        child.wait_success(Duration::from_secs(20));
        assert!(!ns_a.leftovers().is_empty() && !ns_b.leftovers().is_empty());
    }
    finish(ns_a);
    finish(ns_b);
}

/// (c) The publisher is SIGKILLed while blocked in a lossless send: dead-node cleanup
/// disconnects it, and wipe leaves nothing of the run behind.
#[test]
fn killed_publisher_is_cleaned_up_and_wiped() {
    let guard = WipeOnDrop(RunNamespace::fresh());
    let ns = &guard.0;
    let lim = limits("lossless", 4, 3);
    {
        let node = ns.create_node("sub").expect("node");
        let sub = StateSubscriber::open(&node, "a0", &lim).expect("subscriber");
        let mut child = spawn_publisher(ns, "a0", u64::MAX / 2, 3, "lossless", 4, 0.0);
        let got = collect(&sub, 300, Duration::ZERO, Duration::from_secs(30));
        assert_stream(&got[..300], 0, 0.0);
        // Stop reading: the queue fills and the child blocks in publish. Then kill it.
        std::thread::sleep(Duration::from_millis(200));
        child.kill();
        assert_eq!(sub.publishers(), 1, "a dead publisher counts until cleanup");
        let cleaned = ns.remove_dead_nodes().expect("remove dead nodes");
        assert_eq!(cleaned, 1);
        assert_eq!(sub.publishers(), 0);
        // Samples already queued stay readable and intact.
        let mut rest = Vec::new();
        sub.drain(|m| rest.push(*m)).expect("drain after kill");
        if let Some(first) = rest.first() {
            assert_stream(&rest, first.step, 0.0);
        }
        eprintln!(
            "kill test: {} states before, {} queued after the kill; leftovers before wipe: {}",
            got.len(),
            rest.len(),
            ns.leftovers().len()
        );
    }
    finish(ns);
}

/// (c2) An agent killed inside service creation (after iceoryx2 made the static config,
/// before it wrote it) leaves services that every later open reports as hanging in
/// creation; the dead-node cleanup removes them, never while their creator lives, and the
/// agent's services then work again.
#[test]
fn services_left_half_created_by_a_dead_process_are_removed() {
    let lim = limits("lossless", 4, 3);
    // The names of a0's services, from a namespace of their own (a hash depends on the
    // service name alone).
    let hashes = {
        let scratch = WipeOnDrop(RunNamespace::fresh());
        let node = scratch.0.create_node("probe").expect("node");
        let _sub = StateSubscriber::<StateMsg>::open(&node, "a0", &lim).expect("subscriber");
        service_hashes(&scratch.0)
    };
    assert!(!hashes.is_empty());
    let guard = WipeOnDrop(RunNamespace::fresh());
    let ns = &guard.0;
    {
        let mut creator = ChildGuard::spawn(
            ENTRY,
            "half-creator",
            &[
                ("FT_RUN", ns.id().to_string()),
                ("FT_HASHES", hashes.join(",")),
            ],
        );
        creator.expect_line("@@READY", Duration::from_secs(20));
        assert_eq!(service_hashes(ns), hashes);
        // While the creator lives its services are left alone.
        assert_eq!(ns.remove_dead_nodes().expect("cleanup"), 0);
        assert_eq!(service_hashes(ns), hashes);
        creator.kill();
        let node = ns.create_node("sub").expect("node");
        match StateSubscriber::<StateMsg>::open(&node, "a0", &lim) {
            Err(e) => assert!(
                e.is_hanging_in_creation(),
                "expected the open to hang in creation, got: {e}"
            ),
            Ok(_) => panic!("a service left half-created opened"),
        }
        // One dead node and every half-created service.
        assert_eq!(ns.remove_dead_nodes().expect("cleanup"), 1 + hashes.len());
        let sub = StateSubscriber::open(&node, "a0", &lim).expect("subscriber after cleanup");
        assert_carries(ns, sub, 30, 3, 4);
    }
    finish(ns);
}

/// (c3) An agent killed inside the creation of a service's dynamic config (made, not yet
/// sized) leaves a zero-byte file on which iceoryx2's own cleanup would wait for ever: the
/// dead-node cleanup still returns, removes it with the dead node's service, and the
/// service can be created again.
#[test]
fn a_dynamic_config_left_unsized_by_a_dead_process_does_not_hang_the_cleanup() {
    let lim = limits("lossless", 4, 3);
    let guard = WipeOnDrop(RunNamespace::fresh());
    let ns = &guard.0;
    {
        let mut creator =
            ChildGuard::spawn(ENTRY, "unsized-creator", &[("FT_RUN", ns.id().to_string())]);
        creator.expect_line("@@READY", Duration::from_secs(20));
        let emptied = dynamic_configs(ns);
        assert!(!emptied.is_empty());
        creator.kill();
        // In a process of its own: iceoryx2 lets one thread of a process clean up at a
        // time, and this cleanup is stuck for seconds before it goes on.
        let mut cleaner = ChildGuard::spawn(ENTRY, "cleaner", &[("FT_RUN", ns.id().to_string())]);
        let line = cleaner.expect_line("@@CLEANED", Duration::from_secs(60));
        cleaner.wait_success(Duration::from_secs(20));
        let cleaned: usize = line
            .trim()
            .rsplit(' ')
            .next()
            .and_then(|n| n.parse().ok())
            .expect("a count");
        assert!(cleaned >= 1, "cleaned {cleaned}");
        for path in &emptied {
            assert!(!path.exists(), "{} is still there", path.display());
        }
        let node = ns.create_node("sub").expect("node");
        let sub = StateSubscriber::open(&node, "a0", &lim).expect("subscriber after cleanup");
        assert_carries(ns, sub, 30, 3, 4);
    }
    finish(ns);
}

/// (d) After a clean run (all ports and nodes dropped) wipe removes what iceoryx2 leaves.
#[test]
fn clean_run_leaves_nothing_after_wipe() {
    let guard = WipeOnDrop(RunNamespace::fresh());
    let ns = &guard.0;
    let lim = limits("lossless", 16, 4);
    {
        let node = ns.create_node("sub").expect("node");
        let sub = StateSubscriber::open(&node, "a0", &lim).expect("subscriber");
        assert_carries(ns, sub, 100, 4, 16);
    }
    let left = ns.leftovers();
    eprintln!("clean run leaves before wipe: {left:?}");
    let shm = shm_with_prefix(ns.prefix());
    assert!(
        shm.iter().all(|n| n.ends_with(".global_mgmt")),
        "unexpected shm leftovers of a clean run: {shm:?}"
    );
    finish(ns);
}

/// A subscriber that stops reading blocks a lossless publisher only for `stall_timeout`,
/// then `publish` fails; once the (killed) subscriber is cleaned up, publishing goes on.
#[test]
fn stuck_subscriber_stalls_lossless_publisher_for_bounded_time() {
    let guard = WipeOnDrop(RunNamespace::fresh());
    let ns = &guard.0;
    let lim = ServiceLimits {
        stall_timeout: Duration::from_millis(300),
        ..limits("lossless", 4, 2)
    };
    {
        let node = ns.create_node("pub").expect("node");
        let publisher = StatePublisher::create(&node, "a0", &lim).expect("publisher");
        let mut child = ChildGuard::spawn(
            ENTRY,
            "stuck-subscriber",
            &[
                ("FT_RUN", ns.id().to_string()),
                ("FT_AGENT", "a0".to_string()),
                ("FT_BUFFER", "4".to_string()),
                ("FT_BATCH", "2".to_string()),
            ],
        );
        child.expect_line("@@READY", Duration::from_secs(20));
        publisher
            .await_subscribers(1, &[], Duration::from_secs(20))
            .expect("handshake");
        for i in 0..4 {
            assert_eq!(
                publisher.publish(&[state(i, 0.0)]).expect("queue has room"),
                1
            );
        }
        let t0 = Instant::now();
        let err = publisher
            .publish(&[state(4, 0.0)])
            .expect_err("must stall, then fail");
        let stalled = t0.elapsed();
        assert!(matches!(err, TransportError::Send { .. }), "{err}");
        assert!(
            stalled >= Duration::from_millis(300),
            "failed before the stall timeout"
        );
        eprintln!("stall: publish failed after {stalled:?}: {err}");
        child.kill();
        assert_eq!(ns.remove_dead_nodes().expect("cleanup"), 1);
        assert_eq!(publisher.subscribers(), 0);
        assert_eq!(
            publisher
                .publish(&[state(5, 0.0)])
                .expect("publish after cleanup"),
            0
        );
    }
    finish(ns);
}
