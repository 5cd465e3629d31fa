//! Ping-pong between two plain Zenoh peers over loopback TCP: the baseline of every
//! cross-host hop (multicast scouting off, explicit endpoints, reliable, blocking
//! congestion control, express). The pinging end listens on a free loopback port and
//! leaves the endpoint in the run's root folder for the peer, which connects to it
//! and echoes each sample from Zenoh's receive callback; the pinging end blocks on
//! a channel fed by its own subscriber's callback.

use std::path::PathBuf;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use anyhow::{Context, bail};
use formation_runtime::transport::{RunNamespace, monotonic_ns};
use zenoh::Wait as _;
use zenoh::qos::CongestionControl;

use super::cpu::{ProcessCpu, read_peer, write_peer};
use super::peer::Peer;
use super::{Measured, Plan, ROUND_TRIP_TIMEOUT, Transport, Wait};
use formation_agents::cpu::Usage;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

/// A state sample's size (`StateMsg`).
const MSG: usize = 104;

fn endpoint_file(ns: &RunNamespace) -> PathBuf {
    ns.root().join("zenoh.endpoint")
}

fn keys(ns: &RunNamespace) -> (String, String) {
    let base = format!("formation/bench/{}", ns.id());
    (format!("{base}/ping"), format!("{base}/pong"))
}

/// A peer session with scouting off and the given endpoints.
fn session(listen: &[String], connect: &[String]) -> anyhow::Result<zenoh::Session> {
    let list = |v: &[String]| serde_json::to_string(v).unwrap_or_else(|_| "[]".into());
    let mut config = zenoh::Config::default();
    for (key, value) in [
        ("mode", "\"peer\"".to_string()),
        ("scouting/multicast/enabled", "false".to_string()),
        ("listen/endpoints", list(listen)),
        ("connect/endpoints", list(connect)),
    ] {
        config
            .insert_json5(key, &value)
            .map_err(|e| anyhow::anyhow!("zenoh configuration {key}: {e}"))?;
    }
    zenoh::open(config)
        .wait()
        .map_err(|e| anyhow::anyhow!("opening a zenoh session: {e}"))
}

fn check(wait: Wait) -> anyhow::Result<()> {
    match wait {
        Wait::Blocking => Ok(()),
        _ => bail!("zenoh-raw supports only the blocking strategy"),
    }
}

pub fn ping(ns: &RunNamespace, wait: Wait, plan: &Plan) -> anyhow::Result<Measured> {
    check(wait)?;
    std::fs::create_dir_all(ns.root()).context("creating the run directory")?;
    let endpoint = format!(
        "tcp/127.0.0.1:{}",
        formation_launcher::hosts::ports::free_loopback_ports(1)?[0]
    );
    let session = session(std::slice::from_ref(&endpoint), &[])?;
    let (ping_key, pong_key) = keys(ns);
    let (tx, rx) = mpsc::channel::<u64>();
    let _echoes = session
        .declare_subscriber(&pong_key)
        .callback(move |sample| {
            let bytes = sample.payload().to_bytes();
            let tag = bytes
                .get(..8)
                .and_then(|b| b.try_into().ok())
                .map_or(u64::MAX, u64::from_le_bytes);
            let _ = tx.send(tag);
        })
        .wait()
        .map_err(|e| anyhow::anyhow!("subscribing to {pong_key}: {e}"))?;
    let publisher = session
        .declare_publisher(&ping_key)
        .congestion_control(CongestionControl::Block)
        .express(true)
        .wait()
        .map_err(|e| anyhow::anyhow!("publishing on {ping_key}: {e}"))?;
    std::fs::write(endpoint_file(ns), &endpoint).context("writing the endpoint file")?;
    let mut peer = Peer::spawn(ns, Transport::ZenohRaw, wait, plan)?;
    let mut msg = [0u8; MSG];
    // Until the route exists, probes (tag u64::MAX - 1) go unanswered or come back.
    let began = Instant::now();
    msg[..8].copy_from_slice(&(u64::MAX - 1).to_le_bytes());
    loop {
        publisher
            .put(msg.to_vec())
            .wait()
            .map_err(|e| anyhow::anyhow!("put: {e}"))?;
        if rx.recv_timeout(Duration::from_millis(50)).is_ok() {
            break;
        }
        peer.check_alive()?;
        if began.elapsed() > Duration::from_secs(20) {
            bail!("the zenoh peer never answered");
        }
    }
    while rx.try_recv().is_ok() {}
    let mut one_way = Vec::with_capacity(plan.samples);
    let before = Usage::now();
    let mut window = (0, 0);
    for i in 0..plan.count() as u64 {
        msg[..8].copy_from_slice(&i.to_le_bytes());
        let t0 = monotonic_ns();
        if i as usize == plan.warmup {
            window.0 = t0;
        }
        publisher
            .put(msg.to_vec())
            .wait()
            .map_err(|e| anyhow::anyhow!("put: {e}"))?;
        let back = rx
            .recv_timeout(ROUND_TRIP_TIMEOUT)
            .context("no echo within the round-trip timeout")?;
        let t1 = monotonic_ns();
        if back != i {
            bail!("expected the echo of {i}, got {back}");
        }
        if i as usize >= plan.warmup {
            one_way.push((t1 - t0) / 2);
        }
        window.1 = t1;
    }
    // For a scheduler trace of the measured round trips (benches/gateway_threads.sh).
    eprintln!(
        "bench latency zenoh-raw/blocking: {} measured round trips on CLOCK_MONOTONIC {:.6}..{:.6} s; pids: ping {}, pong {}",
        plan.samples,
        window.0 as f64 * 1e-9,
        window.1 as f64 * 1e-9,
        std::process::id(),
        peer.pid()
    );
    let ping_cpu = ProcessCpu::new("ping", Usage::now().since(&before), plan.count() as u64);
    // The peer exits after `count` echoes (probes are extra and not counted).
    peer.finish(Duration::from_secs(20))?;
    let _ = session.close().wait();
    Ok(Measured {
        one_way,
        cpu: vec![ping_cpu, read_peer(ns, "pong")?],
    })
}

pub fn pong(ns: &RunNamespace, wait: Wait, plan: &Plan) -> anyhow::Result<()> {
    check(wait)?;
    let endpoint = std::fs::read_to_string(endpoint_file(ns)).context("reading the endpoint")?;
    let session = session(&[], &[endpoint.trim().to_string()])?;
    let (ping_key, pong_key) = keys(ns);
    // Owned key: the publisher moves into Zenoh's callback.
    let publisher = session
        .declare_publisher(pong_key.clone())
        .congestion_control(CongestionControl::Block)
        .express(true)
        .wait()
        .map_err(|e| anyhow::anyhow!("publishing on {pong_key}: {e}"))?;
    let (tx, rx) = mpsc::channel::<()>();
    let count = plan.count() as u64;
    // Echoes of measured round trips (probes, tagged u64::MAX - 1, are not counted),
    // and the usage from the first of them.
    let echoed = Arc::new(AtomicU64::new(0));
    let first = Arc::new(std::sync::OnceLock::new());
    let (echoed_cb, first_cb) = (echoed.clone(), first.clone());
    let _echo = session
        .declare_subscriber(&ping_key)
        .callback(move |sample| {
            let bytes = sample.payload().to_bytes().into_owned();
            let tag = bytes
                .get(..8)
                .and_then(|b| b.try_into().ok())
                .map_or(0, u64::from_le_bytes);
            if tag == 0 {
                let _ = first_cb.set(Usage::now());
            }
            let _ = publisher.put(bytes).wait();
            if tag < count {
                echoed_cb.fetch_add(1, Ordering::Relaxed);
            }
            if tag == count - 1 {
                let _ = tx.send(());
            }
        })
        .wait()
        .map_err(|e| anyhow::anyhow!("subscribing to {ping_key}: {e}"))?;
    rx.recv_timeout(ROUND_TRIP_TIMEOUT * plan.count().max(1) as u32)
        .context("the last ping never came")?;
    let usage = Usage::now().since(first.get().unwrap_or(&Usage::default()));
    write_peer(ns, "pong", usage, echoed.load(Ordering::Relaxed))?;
    let _ = session.close().wait();
    Ok(())
}
