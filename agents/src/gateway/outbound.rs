//! Out: a thread of the gateway that subscribes (in shared memory) to this host's
//! agents whose states another host needs, and puts every batch it drains on the
//! network. It never blocks on shared memory (it only reads), so the host's agents
//! are never held up by a busy inbound side; a send stamp leaves as CLOCK_REALTIME.

use crate::AgentError;
use crate::config::{AgentConfig, Mode};
use crate::ports::{Mailbox, connect_ringing, poll_until};
use crate::topology::limits_of;
use formation_runtime::RunGroup;
use formation_runtime::scenario::{Parent, Scenario};
use formation_runtime::transport::{
    MAX_WIRE_BATCH, RunKeys, RunNamespace, StateSample, StateSubscriber, Waiter, WakeWord, encode,
    realtime_minus_monotonic_ns,
};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::Sender;
use std::thread::JoinHandle;
use std::time::Duration;
use zenoh::Wait as _;
use zenoh::qos::CongestionControl;

/// Wake up at least this often (to see the stop flag).
const POLL: Duration = Duration::from_millis(50);

/// What the out thread shares with the rest of the gateway.
#[derive(Clone)]
pub struct Shared {
    pub stop: Arc<AtomicBool>,
    pub cut: Arc<AtomicBool>,
    /// States put on the network.
    pub sent: Arc<AtomicU64>,
}

/// The run on the network: the session, its keys, the run's tag and this host.
pub struct Net {
    pub session: zenoh::Session,
    pub keys: RunKeys,
    pub tag: u64,
    pub host: String,
}

/// Starts the out thread; it reports on `ready` once its subscriptions are connected
/// and every stream has a subscriber on the network (or with the error that stopped it).
pub fn spawn<G: RunGroup>(
    config: &AgentConfig,
    scenario: &Scenario<G>,
    net: Net,
    agents: Vec<Parent>,
    shared: Shared,
    ready: Sender<Result<(), AgentError>>,
) -> Result<JoinHandle<Result<(), AgentError>>, AgentError> {
    let (config, scenario) = (config.clone(), scenario.clone());
    std::thread::Builder::new()
        .name("gateway-out".into())
        .spawn(move || {
            let result = run(&config, &scenario, &net, &agents, &shared, &ready);
            if let Err(e) = &result {
                let _ = ready.send(Err(AgentError::Network(e.to_string())));
            }
            result
        })
        .map_err(|e| AgentError::Setup(format!("cannot start the gateway's out thread: {e}")))
}

fn run<G: RunGroup>(
    config: &AgentConfig,
    scenario: &Scenario<G>,
    net: &Net,
    agents: &[Parent],
    shared: &Shared,
    ready: &Sender<Result<(), AgentError>>,
) -> Result<(), AgentError> {
    let (session, keys, tag) = (&net.session, &net.keys, net.tag);
    // iceoryx2 ports stay in the thread that made them: a node of its own.
    let ns = RunNamespace::new(&config.run)?;
    let node = ns.create_node(&format!("{}-out", config.id))?;
    let mut subs = Vec::with_capacity(agents.len());
    let mut pubs = Vec::with_capacity(agents.len());
    let congestion = match config.mode {
        Mode::Deterministic => CongestionControl::Block,
        Mode::Realtime => CongestionControl::Drop,
    };
    for &agent in agents {
        let id = scenario.parent_id(agent);
        subs.push(StateSubscriber::<crate::Msg<G>>::open(
            &node,
            id,
            &limits_of(scenario, agent, config.mode),
        )?);
        let key = keys.state(&net.host, id);
        pubs.push(
            session
                .declare_publisher(key.clone())
                .congestion_control(congestion)
                .express(true)
                .wait()
                .map_err(|source| AgentError::Zenoh {
                    what: format!("publishing on {key}"),
                    source,
                })?,
        );
    }
    if !config.resume {
        // Each local publisher it subscribes to counts it among its subscribers: its
        // mailbox is rung once the subscription connects.
        let board = crate::ports::open_board(&ns, scenario)?;
        let mailboxes = agents
            .iter()
            .map(|&a| crate::ports::mailbox(&board, scenario, Mailbox::Agent(a)).map(Some))
            .collect::<Result<Vec<_>, _>>()?;
        handshake(&subs, &pubs, mailboxes)?;
    }
    // Warm-up: every connection open and every route used once (an empty batch, which
    // receivers take as nothing) before the run starts.
    for (sub, publisher) in subs.iter().zip(&pubs) {
        sub.warm_up()?;
        publisher
            .put(encode::<crate::Msg<G>>(tag, &[]))
            .wait()
            .map_err(|source| AgentError::Zenoh {
                what: format!("put on {}", publisher.key_expr()),
                source,
            })?;
    }
    let _ = ready.send(Ok(()));
    let waiter = Waiter::new()?;
    let refs: Vec<&StateSubscriber<crate::Msg<G>>> = subs.iter().collect();
    let mut batch: Vec<crate::Msg<G>> = Vec::new();
    while !shared.stop.load(Ordering::Relaxed) {
        waiter.wait(&refs, POLL)?;
        for (sub, publisher) in subs.iter().zip(&pubs) {
            batch.clear();
            sub.drain(|m| batch.push(*m))?;
            // A partition (`cut`): what is drained is dropped; receivers fill the gap
            // from the journal once the cut heals (deterministic) or coast (realtime).
            if batch.is_empty() || shared.cut.load(Ordering::Relaxed) {
                continue;
            }
            let shift = realtime_minus_monotonic_ns();
            for m in &mut batch {
                *m = m.stamped((m.sent_ns() as i64 + shift).max(0) as u64);
            }
            for chunk in batch.chunks(MAX_WIRE_BATCH) {
                publisher
                    .put(encode(tag, chunk))
                    .wait()
                    .map_err(|source| AgentError::Zenoh {
                        what: format!("put on {}", publisher.key_expr()),
                        source,
                    })?;
            }
            shared.sent.fetch_add(batch.len() as u64, Ordering::Relaxed);
        }
    }
    Ok(())
}

/// Until every local stream is subscribed and every network stream has a
/// subscriber (states put before would be lost, and then fetched again from the
/// journal: correct, but slow).
fn handshake<M: StateSample>(
    subs: &[StateSubscriber<M>],
    pubs: &[zenoh::pubsub::Publisher<'static>],
    mut mailboxes: Vec<Option<WakeWord>>,
) -> Result<(), AgentError> {
    poll_until("gateway start-up", None, || {
        let mut connected = 0;
        for (s, mailbox) in subs.iter().zip(&mut mailboxes) {
            connected += usize::from(connect_ringing(s, mailbox)?);
        }
        let matched = pubs
            .iter()
            .filter(|p| p.matching_status().wait().is_ok_and(|m| m.matching()))
            .count();
        Ok((connected < subs.len() || matched < pubs.len()).then(|| {
            format!(
                "{connected} of {} local streams connected, {matched} of {} network streams \
                 with a receiver",
                subs.len(),
                pubs.len()
            )
        }))
    })
}
