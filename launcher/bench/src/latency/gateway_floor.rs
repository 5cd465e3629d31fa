//! `gateway-floor`: the path of `formation-zenoh` with each gateway agent replaced by
//! the least a gateway process can be, to show what this machine and the dependencies
//! alone cost for a cross-host edge carried by one gateway process per host.
//!
//! A relay per host (`formation bench-peer --transport gateway-floor --relay`, in that
//! host's iceoryx2 namespace) wakes on iceoryx2's event for the local state it sends,
//! drains it and puts the batch on Zenoh from its main thread; what arrives from Zenoh
//! its receive callback publishes into iceoryx2 at once (an `ipc_threadsafe` publisher,
//! with its notification), as the realtime gateway does. Nothing else: no checks, no
//! stamps on this host's clock, no journal, no control pipe, no liveliness. The batch
//! is framed with this project's wire format (a header and a copy, tens of nanoseconds),
//! the Zenoh session and its QoS are the gateway's (peer mode, scouting off, loopback
//! TCP, express, congestion control `Drop`). The ends are `formation-zenoh`'s: this
//! process pings on h0, the peer of that row echoes on h1.

use formation_runtime::lie::Se2;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use anyhow::{Context, bail};
use formation_agents::Mode;
use formation_agents::cpu::Usage;
use formation_agents::gateway::MirrorService;
use formation_agents::gateway::security::Security;
use formation_agents::gateway::session::{self, SessionSpec};
use formation_agents::topology::limits_of;
use formation_runtime::scenario::{Parent, Scenario};
use formation_runtime::transport::{
    RunNamespace, ServiceLimits, StateMsg, StatePublisher, StateSubscriber, Waiter, decode, encode,
};
use serde::{Deserialize, Serialize};
use zenoh::Wait as _;
use zenoh::qos::CongestionControl;

use super::cpu::{ProcessCpu, read_peer, write_peer};
use super::formation_zenoh::{SETUP_TIMEOUT, endpoint, is_last, measure, parsed, with_far_host};
use super::peer::{Peer, wait_ready};
use super::{Measured, Plan, ROUND_TRIP_TIMEOUT, Transport, Wait};

/// The wire tag of the floor's batches (the gateways use the run's identity).
const TAG: u64 = 0x464d_464c_4f4f_5231;

/// What a relay carries, left in its namespace's root folder by the pinging end.
#[derive(Debug, Serialize, Deserialize)]
struct RelaySpec {
    /// `relay-h0` or `relay-h1`: the name of its CPU reading.
    name: String,
    listen: Vec<String>,
    connect: Vec<String>,
    /// Key expression prefix; an agent's states travel on `<key>/<agent>`.
    key: String,
    /// The local agent whose states it puts on Zenoh.
    outward: String,
    /// The remote agent whose states it publishes here.
    inward: String,
}

fn spec_file(ns: &RunNamespace) -> std::path::PathBuf {
    ns.root().join("relay.json")
}

/// The service limits of an agent of the two-host scenario (`reference` or `v1`).
fn limits(s: &Scenario<Se2>, agent: &str) -> ServiceLimits {
    let parent = match agent {
        "reference" => Parent::Reference,
        _ => Parent::Vehicle(0),
    };
    limits_of(s, parent, Mode::Realtime)
}

pub fn ping(ns: &RunNamespace, wait: Wait, plan: &Plan) -> anyhow::Result<Measured> {
    if wait != Wait::Event {
        bail!("gateway-floor supports only the event strategy (as formation-zenoh)");
    }
    let s = parsed()?;
    with_far_host(|far| ping_across(ns, far, &s, wait, plan))
}

fn ping_across(
    near: &RunNamespace,
    far: &RunNamespace,
    s: &Scenario<Se2>,
    wait: Wait,
    plan: &Plan,
) -> anyhow::Result<Measured> {
    let node = near.create_node("ping")?;
    let tx = StatePublisher::create(&node, "reference", &limits(s, "reference"))?;
    let rx = StateSubscriber::open(&node, "v1", &limits(s, "v1"))?;
    let listen = endpoint(formation_launcher::hosts::ports::free_loopback_ports(1)?[0]);
    let key = format!("formation/bench-floor/{}", near.id());
    let specs = [
        (
            near,
            RelaySpec {
                name: "relay-h0".into(),
                listen: vec![listen.clone()],
                connect: vec![],
                key: key.clone(),
                outward: "reference".into(),
                inward: "v1".into(),
            },
        ),
        (
            far,
            RelaySpec {
                name: "relay-h1".into(),
                listen: vec![],
                connect: vec![listen],
                key,
                outward: "v1".into(),
                inward: "reference".into(),
            },
        ),
    ];
    let mut relays = Vec::with_capacity(2);
    for (ns, spec) in &specs {
        let path = spec_file(ns);
        std::fs::write(&path, serde_json::to_string(spec)?)
            .with_context(|| format!("writing {}", path.display()))?;
        relays.push(Peer::spawn_with(
            ns,
            Transport::GatewayFloor,
            wait,
            plan,
            &["--relay"],
        )?);
    }
    let mut pong = Peer::spawn(far, Transport::FormationZenoh, wait, plan)?;
    wait_ready(
        &mut pong,
        SETUP_TIMEOUT,
        "the relays and ports of both hosts",
        || {
            relays.iter_mut().try_for_each(Peer::check_alive)?;
            Ok(rx.connect()? && tx.subscribers() >= 1)
        },
    )?;
    let waiter = Waiter::new()?;
    let before = Usage::now();
    let measured = measure(&tx, &rx, &waiter, wait, plan, &mut || {
        pong.check_alive()?;
        relays.iter_mut().try_for_each(Peer::check_alive)
    });
    let ping_usage = Usage::now().since(&before);
    let (one_way, round_trips, _window) = measured?;
    drop(rx);
    drop(tx);
    pong.finish(SETUP_TIMEOUT)?;
    for relay in relays {
        relay.finish(SETUP_TIMEOUT)?;
    }
    Ok(Measured {
        one_way,
        cpu: vec![
            ProcessCpu::new("ping", ping_usage, round_trips),
            read_peer(near, "relay-h0")?,
            read_peer(far, "relay-h1")?,
            read_peer(far, "pong")?,
        ],
    })
}

/// A relay: until a last message (`is_last`) has gone each way, or nothing came for the
/// round trip's timeout.
pub fn relay(ns: &RunNamespace) -> anyhow::Result<()> {
    let path = spec_file(ns);
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let spec: RelaySpec = serde_json::from_str(&text)
        .with_context(|| format!("{} is not a relay's specification", path.display()))?;
    let s = parsed()?;
    let session = session::open(&SessionSpec {
        listen: &spec.listen,
        connect: &spec.connect,
        config_file: None,
        security: &Security::Insecure,
        run: None,
    })?;

    // Zenoh -> iceoryx2, from Zenoh's receive callback.
    let mirror_node = ns.create_node_of::<MirrorService>("relay-in")?;
    let mirror = StatePublisher::<StateMsg, MirrorService>::create(
        &mirror_node,
        &spec.inward,
        &limits(&s, &spec.inward),
    )?;
    mirror.warm_up(1)?;
    let inward_done = Arc::new(AtomicBool::new(false));
    let inward_failed = Arc::new(Mutex::new(None::<String>));
    let relayed_in = Arc::new(AtomicU64::new(0));
    let states = Mutex::new(Vec::<StateMsg>::new());
    let (done, failed, count) = (
        inward_done.clone(),
        inward_failed.clone(),
        relayed_in.clone(),
    );
    let inward_key = format!("{}/{}", spec.key, spec.inward);
    let _inward = session
        .declare_subscriber(&inward_key)
        .callback(move |sample| {
            let bytes = sample.payload().to_bytes();
            let Ok(mut batch) = states.lock() else { return };
            batch.clear();
            if decode(TAG, &bytes, &mut batch).is_err() || batch.is_empty() {
                return;
            }
            if let Err(e) = mirror.publish(&batch) {
                if let Ok(mut f) = failed.lock() {
                    f.get_or_insert(e.to_string());
                }
                return;
            }
            count.fetch_add(1, Ordering::Relaxed);
            if batch.iter().any(is_last) {
                done.store(true, Ordering::Relaxed);
            }
        })
        .wait()
        .map_err(|e| anyhow::anyhow!("subscribing to {inward_key}: {e}"))?;

    // iceoryx2 -> Zenoh, from this thread, woken by the local publisher's event.
    let node = ns.create_node("relay-out")?;
    let sub = StateSubscriber::<StateMsg>::open(&node, &spec.outward, &limits(&s, &spec.outward))?;
    sub.warm_up()?;
    let outward_key = format!("{}/{}", spec.key, spec.outward);
    let publisher = session
        .declare_publisher(outward_key.clone())
        .congestion_control(CongestionControl::Drop)
        .express(true)
        .wait()
        .map_err(|e| anyhow::anyhow!("publishing on {outward_key}: {e}"))?;
    let waiter = Waiter::new()?;
    let mut batch = Vec::new();
    let mut outward_done = false;
    let mut relayed_out = 0u64;
    let mut first = None;
    let mut last_traffic = Instant::now();
    while !(outward_done && inward_done.load(Ordering::Relaxed)) {
        waiter.wait(&[&sub], Duration::from_millis(100))?;
        batch.clear();
        sub.drain(|m| batch.push(*m))?;
        if let Some(e) = inward_failed.lock().ok().and_then(|f| f.clone()) {
            bail!("publishing {} here: {e}", spec.inward);
        }
        if batch.is_empty() {
            if last_traffic.elapsed() > ROUND_TRIP_TIMEOUT {
                bail!("nothing to relay within {ROUND_TRIP_TIMEOUT:?}");
            }
            continue;
        }
        first.get_or_insert_with(Usage::now);
        last_traffic = Instant::now();
        publisher
            .put(encode(TAG, &batch))
            .wait()
            .map_err(|e| anyhow::anyhow!("put on {outward_key}: {e}"))?;
        relayed_out += 1;
        outward_done |= batch.iter().any(is_last);
    }
    let usage = Usage::now().since(&first.unwrap_or_default());
    // One round trip is one batch each way.
    let round_trips = relayed_out.min(relayed_in.load(Ordering::Relaxed));
    write_peer(ns, &spec.name, usage, round_trips)?;
    drop(_inward);
    let _ = session.close().wait();
    Ok(())
}
