//! Ping-pong over this project's transport: StatePublisher / StateSubscriber / Waiter,
//! with the SE(2) sample (`formation` rows) or the SE(3) one (`formation-se3`).

use std::time::{Duration, Instant};

use anyhow::bail;
use formation_runtime::lie::LieGroup;
use formation_runtime::transport::{
    Delivery, RunNamespace, ServiceLimits, StatePublisher, StateSample, StateSubscriber, Waiter,
    monotonic_ns,
};

use super::peer::{Deadline, Peer, wait_ready};
use super::{Plan, ROUND_TRIP_TIMEOUT, Transport, Wait};

const SETUP_TIMEOUT: Duration = Duration::from_secs(20);

/// The deterministic mode's limits (lossless, batches of up to 16), one state per sample.
fn limits() -> ServiceLimits {
    ServiceLimits {
        max_subscribers: 2,
        observers: 0,
        max_publishers: 1,
        max_nodes: 3,
        buffer: 4,
        max_batch: 16,
        delivery: Delivery::Lossless,
        stall_timeout: ROUND_TRIP_TIMEOUT,
    }
}

pub(super) fn recv<M: StateSample>(
    rx: &StateSubscriber<M>,
    waiter: &Waiter,
    wait: Wait,
    spin: Duration,
) -> anyhow::Result<M> {
    let mut deadline = Deadline::after(ROUND_TRIP_TIMEOUT);
    let mut got = None;
    let start = Instant::now();
    loop {
        rx.drain(|m| got = Some(*m))?;
        if let Some(m) = got {
            return Ok(m);
        }
        match wait {
            Wait::Busy => deadline.check("message")?,
            Wait::Event => {
                waiter.wait(&[rx], Duration::from_millis(100))?;
                deadline.check_now("message")?;
            }
            Wait::SpinThenBlock => {
                if start.elapsed() >= spin {
                    waiter.wait(&[rx], Duration::from_millis(100))?;
                    deadline.check_now("message")?;
                } else {
                    deadline.check("message")?;
                }
            }
            Wait::Blocking => bail!("formation has no blocking-read strategy"),
        }
    }
}

/// The pinging end; `transport` names the peer's row (`Formation` or `FormationSe3`,
/// whose samples are `M`).
pub fn ping<M: StateSample>(
    ns: &RunNamespace,
    transport: Transport,
    wait: Wait,
    plan: &Plan,
) -> anyhow::Result<Vec<u64>> {
    if wait == Wait::Blocking {
        bail!("formation has no blocking-read strategy");
    }
    let lim = limits();
    let node = ns.create_node("ping")?;
    let tx = StatePublisher::<M>::create(&node, "ping", &lim)?;
    let rx = StateSubscriber::<M>::open(&node, "pong", &lim)?;
    let mut peer = Peer::spawn(ns, transport, wait, plan)?;
    wait_ready(&mut peer, SETUP_TIMEOUT, "the peer's ports", || {
        Ok(rx.connect()? && tx.subscribers() >= 1)
    })?;
    let waiter = Waiter::new()?;
    let mut one_way = Vec::with_capacity(plan.samples);
    for i in 0..plan.count() as u64 {
        let msg = M::new(i, i as f64, M::Group::identity(), Default::default());
        let t0 = monotonic_ns();
        tx.publish(&[msg])?;
        let back = recv(&rx, &waiter, wait, plan.spin)?;
        let t1 = monotonic_ns();
        if back.step() != i {
            bail!("expected echo of {i}, got {}", back.step());
        }
        if i as usize >= plan.warmup {
            one_way.push((t1 - t0) / 2);
        }
    }
    // Leaving tells the peer it may go (it waits for its subscriber to disappear).
    drop(rx);
    drop(tx);
    peer.finish(SETUP_TIMEOUT)?;
    Ok(one_way)
}

pub fn pong<M: StateSample>(ns: &RunNamespace, wait: Wait, plan: &Plan) -> anyhow::Result<()> {
    let lim = limits();
    let node = ns.create_node("pong")?;
    let rx = StateSubscriber::<M>::open(&node, "ping", &lim)?;
    let tx = StatePublisher::<M>::create(&node, "pong", &lim)?;
    tx.await_subscribers(1, &[&rx], SETUP_TIMEOUT)?;
    let waiter = Waiter::new()?;
    for _ in 0..plan.count() {
        let msg = recv(&rx, &waiter, wait, plan.spin)?;
        tx.publish(&[msg])?;
    }
    let start = Instant::now();
    while tx.subscribers() > 0 && start.elapsed() < SETUP_TIMEOUT {
        std::thread::sleep(Duration::from_millis(1));
    }
    Ok(())
}
