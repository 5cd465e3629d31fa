//! Ping-pong over iceoryx2 directly (no wrapper): an 88-byte struct per sample, polling or
//! notifier + listener + WaitSet. The baseline the formation rows are compared with.

use std::time::{Duration, Instant};

use anyhow::{Context, bail};
use formation_runtime::transport::iceoryx2;
use formation_runtime::transport::{RunNamespace, monotonic_ns};
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::publish_subscribe;

use super::peer::{Deadline, Peer};
use super::{Plan, ROUND_TRIP_TIMEOUT, Transport, Wait};

const SETUP_TIMEOUT: Duration = Duration::from_secs(20);

/// Same size and alignment as `StateMsg`: 11 words.
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[repr(C)]
#[type_name("BenchRaw88")]
struct RawMsg {
    words: [u64; 11],
}

const _: () = assert!(core::mem::size_of::<RawMsg>() == 88);

type Service = publish_subscribe::PortFactory<ipc::Service, RawMsg, ()>;

fn name(s: &str) -> anyhow::Result<ServiceName> {
    ServiceName::new(s).map_err(|e| anyhow::anyhow!("service name {s:?}: {e:?}"))
}

fn pubsub(node: &Node<ipc::Service>, service: &str) -> anyhow::Result<Service> {
    node.service_builder(&name(service)?)
        .publish_subscribe::<RawMsg>()
        .max_publishers(1)
        .max_subscribers(2)
        .max_nodes(3)
        .subscriber_max_buffer_size(4)
        .history_size(0)
        .open_or_create()
        .map_err(|e| anyhow::anyhow!("opening {service}: {e:?}"))
}

/// The receiving end: subscriber, and for the blocking strategies a listener in a WaitSet.
struct Rx {
    sub: Subscriber<ipc::Service, RawMsg, ()>,
    listener: Listener<ipc::Service>,
}

/// The sending end; notifies only when the peer blocks on events.
struct Tx {
    publisher: Publisher<ipc::Service, RawMsg, ()>,
    notifier: Notifier<ipc::Service>,
    notify: bool,
}

impl Tx {
    fn send(&self, msg: RawMsg) -> anyhow::Result<()> {
        self.publisher
            .send_copy(msg)
            .map_err(|e| anyhow::anyhow!("send: {e:?}"))?;
        if self.notify {
            self.notifier
                .notify()
                .map_err(|e| anyhow::anyhow!("notify: {e:?}"))?;
        }
        Ok(())
    }
}

fn recv(rx: &Rx, ws: &WaitSet<ipc::Service>, wait: Wait, spin: Duration) -> anyhow::Result<RawMsg> {
    let mut deadline = Deadline::after(ROUND_TRIP_TIMEOUT);
    let start = Instant::now();
    loop {
        let sample = rx
            .sub
            .receive()
            .map_err(|e| anyhow::anyhow!("receive: {e:?}"))?;
        if let Some(sample) = sample {
            return Ok(*sample.payload());
        }
        let block = match wait {
            Wait::Busy => false,
            Wait::Event => true,
            Wait::SpinThenBlock => start.elapsed() >= spin,
            Wait::Blocking => bail!("iceoryx2 has no blocking-read strategy"),
        };
        if block {
            ws.wait_and_process_once_with_timeout(
                |_| CallbackProgression::Continue,
                Duration::from_millis(100),
            )
            .map_err(|e| anyhow::anyhow!("WaitSet: {e:?}"))?;
            // Consume the events only after waking: while one is unconsumed, iceoryx2
            // coalesces further notifies without a syscall.
            rx.listener
                .try_wait(|_| {})
                .map_err(|e| anyhow::anyhow!("listener: {e:?}"))?;
            deadline.check_now("message")?;
        } else {
            deadline.check("message")?;
        }
    }
}

struct Ends {
    tx: Tx,
    rx: Rx,
}

/// Opens `out` for sending and `inp` for receiving, in the order that makes every port
/// connected before the first message (subscriber ports connect to the publishers that exist
/// when they are created; listeners must exist before the first notify).
fn open_ends(
    node: &Node<ipc::Service>,
    out: &str,
    inp: &str,
    wait: Wait,
    mut alive: impl FnMut() -> anyhow::Result<()>,
) -> anyhow::Result<Ends> {
    let in_events = node
        .service_builder(&name(&format!("{inp}/ev"))?)
        .event()
        .open_or_create()
        .map_err(|e| anyhow::anyhow!("opening {inp}/ev: {e:?}"))?;
    let listener = in_events
        .listener_builder()
        .create()
        .map_err(|e| anyhow::anyhow!("listener: {e:?}"))?;
    let out_service = pubsub(node, out)?;
    let publisher = out_service
        .publisher_builder()
        .create()
        .map_err(|e| anyhow::anyhow!("publisher: {e:?}"))?;
    let out_events = node
        .service_builder(&name(&format!("{out}/ev"))?)
        .event()
        .open_or_create()
        .map_err(|e| anyhow::anyhow!("opening {out}/ev: {e:?}"))?;
    let notifier = out_events
        .notifier_builder()
        .create()
        .map_err(|e| anyhow::anyhow!("notifier: {e:?}"))?;
    let in_service = pubsub(node, inp)?;
    let start = Instant::now();
    let ready = |svc: &Service, publishers: bool| {
        if publishers {
            svc.dynamic_config().number_of_publishers() >= 1
        } else {
            svc.dynamic_config().number_of_subscribers() >= 1
        }
    };
    while !ready(&in_service, true) {
        alive()?;
        if start.elapsed() > SETUP_TIMEOUT {
            bail!("no publisher on {inp}");
        }
        std::thread::sleep(Duration::from_micros(100));
    }
    let sub = in_service
        .subscriber_builder()
        .create()
        .map_err(|e| anyhow::anyhow!("subscriber: {e:?}"))?;
    while !ready(&out_service, false) {
        alive()?;
        if start.elapsed() > SETUP_TIMEOUT {
            bail!("no subscriber on {out}");
        }
        std::thread::sleep(Duration::from_micros(100));
    }
    Ok(Ends {
        tx: Tx {
            publisher,
            notifier,
            notify: wait != Wait::Busy,
        },
        rx: Rx { sub, listener },
    })
}

fn waitset() -> anyhow::Result<WaitSet<ipc::Service>> {
    WaitSetBuilder::new()
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<ipc::Service>()
        .map_err(|e| anyhow::anyhow!("WaitSet: {e:?}"))
}

pub fn ping(ns: &RunNamespace, wait: Wait, plan: &Plan) -> anyhow::Result<Vec<u64>> {
    if wait == Wait::Blocking {
        bail!("iceoryx2 has no blocking-read strategy");
    }
    let node = ns.create_node("ping")?;
    // The peer is spawned once our listener exists (open_ends creates it first), so
    // create the peer inside the readiness callback's first call.
    let mut peer: Option<Peer> = None;
    let ends = open_ends(&node, "bench/ping", "bench/pong", wait, || {
        match peer.as_mut() {
            Some(p) => p.check_alive()?,
            None => peer = Some(Peer::spawn(ns, Transport::Iceoryx2Raw, wait, plan)?),
        }
        Ok(())
    })?;
    let peer = peer.context("peer never spawned")?;
    let ws = waitset()?;
    let _guard = ws
        .attach_notification(&ends.rx.listener)
        .map_err(|e| anyhow::anyhow!("attach: {e:?}"))?;
    let mut one_way = Vec::with_capacity(plan.samples);
    for i in 0..plan.count() as u64 {
        let mut msg = RawMsg { words: [i; 11] };
        msg.words[1] = i.wrapping_mul(0x9E37_79B9_7F4A_7C15);
        let t0 = monotonic_ns();
        ends.tx.send(msg)?;
        let back = recv(&ends.rx, &ws, wait, plan.spin)?;
        let t1 = monotonic_ns();
        if back.words[0] != i {
            bail!("expected echo of {i}, got {}", back.words[0]);
        }
        if i as usize >= plan.warmup {
            one_way.push((t1 - t0) / 2);
        }
    }
    drop(_guard);
    drop(ends);
    peer.finish(SETUP_TIMEOUT)?;
    Ok(one_way)
}

pub fn pong(ns: &RunNamespace, wait: Wait, plan: &Plan) -> anyhow::Result<()> {
    let node = ns.create_node("pong")?;
    let ends = open_ends(&node, "bench/pong", "bench/ping", wait, || Ok(()))?;
    let ws = waitset()?;
    let _guard = ws
        .attach_notification(&ends.rx.listener)
        .map_err(|e| anyhow::anyhow!("attach: {e:?}"))?;
    for _ in 0..plan.count() {
        let msg = recv(&ends.rx, &ws, wait, plan.spin)?;
        ends.tx.send(msg)?;
    }
    // Stay until the pinger's subscriber is gone so the last echo is not torn down under it.
    let out = pubsub(&node, "bench/pong")?;
    let start = Instant::now();
    while out.dynamic_config().number_of_subscribers() > 0 && start.elapsed() < SETUP_TIMEOUT {
        std::thread::sleep(Duration::from_millis(1));
    }
    Ok(())
}
