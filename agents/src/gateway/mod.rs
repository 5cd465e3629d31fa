//! The gateway process of one host of a multi-host run: it holds the host's Zenoh
//! session and carries every edge that crosses hosts, so that vehicles never care
//! where their parent lives (they stay on iceoryx2).
//!
//! - [`plan`]: which states go out of this host and which come in.
//! - [`outbound`]: local shared memory to the network (a thread of its own).
//! - [`inbound`]: the network to local shared memory, journaled (the main loop).
//! - [`journals`]: journals across hosts, to fill gaps.
//! - [`session`]: how a session of the run is opened (the launchers use it too).

mod inbound;
mod journals;
mod live;
mod outbound;
pub mod plan;
pub mod session;

/// The iceoryx2 service type of the mirror publishers (used from Zenoh's callbacks).
pub use live::MirrorService;

use crate::AgentError;
use crate::config::AgentConfig;
use crate::config::Mode;
use crate::inbox::Inbox;
use crate::launcher_link::LauncherLink;
use crate::outlet::Outlet;
use crate::ports::{HANDSHAKE_TIMEOUT, poll_until};
use crate::topology::{initial_state, limits_of, subscribers_on};
use formation_runtime::RunGroup;
use formation_runtime::record::bounded_read::{bounds, read_bytes};
use formation_runtime::scenario::Scenario;
use formation_runtime::transport::{RunKeys, RunNamespace, StatePublisher, content_hash, run_tag};
use inbound::{Arrival, Inbound, Stream};
use live::{Live, SharedLive};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::time::Duration;
use zenoh::Wait as _;

pub fn run<G: RunGroup>(config: &AgentConfig, scenario: &Scenario<G>) -> Result<(), AgentError> {
    let Some(net) = &config.net else {
        return Err(AgentError::Setup(
            "a gateway needs its host and the network".into(),
        ));
    };
    let Some(host) = scenario
        .placement
        .hosts()
        .iter()
        .position(|h| *h == net.host)
    else {
        return Err(AgentError::Setup(format!(
            "{:?} is not a host of the scenario",
            net.host
        )));
    };
    let text = read_bytes(&config.scenario, &bounds::SCENARIO)
        .map_err(|e| AgentError::Setup(e.to_string()))?;
    let tag = run_tag(&net.run, content_hash(&text));
    let keys = RunKeys::new(&net.run).map_err(|e| AgentError::Setup(format!("run name: {e}")))?;
    let crossings = plan::crossings(scenario, host);
    let link = LauncherLink::connect()?;
    let session = session::open(&session::SessionSpec {
        listen: &net.listen,
        connect: &net.connect,
        config_file: net.zenoh_config.as_deref(),
    })?;
    let _alive = session
        .liveliness()
        .declare_token(keys.gateway(&net.host))
        .wait()
        .map_err(|e| AgentError::Zenoh {
            what: "declaring the gateway's token".into(),
            source: e,
        })?;
    let cut = Arc::new(AtomicBool::new(false));

    // Out: this host's journals answer the other hosts' gap queries.
    let mut queryables = Vec::new();
    for &agent in &crossings.outbound {
        let id = scenario.parent_id(agent);
        queryables.push(journals::serve::<crate::Msg<G>>(
            &session,
            keys.journal(id),
            config.journal_dir(),
            id,
            tag,
            cut.clone(),
        )?);
    }
    let shared = outbound::Shared {
        stop: Arc::new(AtomicBool::new(false)),
        cut: cut.clone(),
        sent: Arc::new(AtomicU64::new(0)),
    };
    let (ready_tx, ready_rx) = mpsc::channel();
    let out_thread = outbound::spawn(
        config,
        scenario,
        outbound::Net {
            session: session.clone(),
            keys: keys.clone(),
            tag,
        },
        crossings.outbound.clone(),
        shared.clone(),
        ready_tx,
    )?;

    // In: this host's copies of the remote agents' state services.
    let ns = RunNamespace::new(&config.run)?;
    let node = ns.create_node_of::<MirrorService>(&config.id)?;
    let mut publishers = Vec::new();
    for &agent in &crossings.inbound {
        let id = scenario.parent_id(agent);
        publishers.push(StatePublisher::create(
            &node,
            id,
            &limits_of(scenario, agent, config.mode),
        )?);
    }
    if !config.resume {
        await_local_subscribers(scenario, host, &crossings.inbound, &publishers)?;
    }
    for publisher in &publishers {
        publisher.warm_up()?;
    }
    let mut streams = Vec::new();
    for (&agent, publisher) in crossings.inbound.iter().zip(publishers) {
        let id = scenario.parent_id(agent).to_string();
        let outlet = Outlet::<G, MirrorService>::new(&config.journal_dir(), &id, publisher)?;
        let from = scenario.host_of(agent.into()).to_string();
        let offset_ns = net
            .clock_offsets
            .iter()
            .find(|(h, _)| *h == from)
            .map_or(0, |(_, o)| *o);
        let journal = inbound::remote_journal(&session, keys.journal(&id), tag, cut.clone());
        let next = outlet.recorded();
        let inbox = Inbox::with_source(
            &id,
            journal,
            next,
            scenario.dt,
            initial_state(scenario, agent),
        );
        streams.push(Stream {
            complete: next > scenario.steps_total,
            outlet,
            inbox,
            offset_ns,
            unrecorded: Vec::new(),
            taken: Vec::new(),
            remote: inbound::remote_journal(&session, keys.journal(&id), tag, cut.clone()),
        });
    }

    // In, from the network: deterministic batches go to the main loop on a channel;
    // realtime states are published from the callback (see `live`).
    let (tx, arrivals) = mpsc::channel::<Arrival>();
    let mut lives: Vec<SharedLive<crate::Msg<G>>> = Vec::new();
    let mut subscribers = Vec::new();
    for (i, (&agent, stream)) in crossings.inbound.iter().zip(&streams).enumerate() {
        let key = keys.state(scenario.parent_id(agent));
        let builder = session.declare_subscriber(key.clone());
        let subscriber = match config.mode {
            Mode::Deterministic => {
                let tx = tx.clone();
                builder
                    .callback(move |sample| {
                        let _ = tx.send((i, sample.payload().to_bytes().into_owned()));
                    })
                    .wait()
            }
            Mode::Realtime => {
                let live = Arc::new(Mutex::new(Live::new(
                    stream.outlet.live(),
                    stream.outlet.recorded().checked_sub(1),
                    stream.offset_ns,
                    tag,
                    cut.clone(),
                )));
                lives.push(live.clone());
                builder
                    .callback(move |sample| live::deliver(&live, &sample.payload().to_bytes()))
                    .wait()
            }
        };
        subscribers.push(subscriber.map_err(|source| AgentError::Zenoh {
            what: format!("subscribing to {key}"),
            source,
        })?);
    }
    // Held to the end: a host that receives nothing (no stream comes in) has no
    // subscriber holding a sender, and its channel must not read as closed.
    let _arrivals_open = tx;
    ready_rx
        .recv_timeout(HANDSHAKE_TIMEOUT + Duration::from_secs(1))
        .map_err(|_| AgentError::Stalled("the gateway's out thread never got ready".into()))??;
    let mut orders = Vec::new();
    link.ready_then_wait_for_start(&mut orders)?;
    let mut inbound = Inbound {
        streams,
        lives: &lives,
        arrivals,
        link: &link,
        mode: config.mode,
        tag,
        total: scenario.steps_total,
        cut: cut.clone(),
        resume: config.resume,
        rejected: 0,
        forwarded: 0,
    };
    let result = inbound.run();
    shared.stop.store(true, Ordering::Relaxed);
    let out = out_thread.join().unwrap_or_else(|_| {
        Err(AgentError::Setup(
            "the gateway's out thread panicked".into(),
        ))
    });
    // The callbacks stop with their subscribers; then their counts are final.
    drop(subscribers);
    let (mut live_batches, mut live_states) = (0, 0);
    for live in &lives {
        if let Ok(live) = live.lock() {
            live_batches += live.batches_rejected;
            live_states += live.states_rejected;
        }
    }
    let mut stats = GatewayStats {
        states_out: shared.sent.load(Ordering::Relaxed),
        states_in: inbound.forwarded,
        batches_rejected: inbound.rejected + live_batches,
        states_rejected: inbound
            .streams
            .iter()
            .map(|s| s.inbox.rejected)
            .sum::<u64>()
            + live_states,
    };
    let path = config.out.join(STATS_FILE);
    if config.resume {
        // Counts of the processes before this one (a restarted gateway).
        if let Some(before) = read_bytes(&path, &bounds::SMALL_RECORD)
            .ok()
            .and_then(|b| serde_json::from_slice::<GatewayStats>(&b).ok())
        {
            stats.add(&before);
        }
    }
    eprintln!("gateway {}: {stats:?}", net.host);
    let text = serde_json::to_string_pretty(&stats).unwrap_or_default();
    formation_runtime::record::write_atomic(&path, |w| {
        std::io::Write::write_all(w, text.as_bytes())
    })?;
    drop(queryables);
    let _ = session.close().wait();
    crate::cpu::mark_loop_end();
    result.and(out)
}

/// What a host's gateway writes at its exit (`<out>/gateway.json`), summed over its
/// processes: states sent to and received from the other hosts, and what it refused
/// (batches that were not this run's or malformed, states that failed the checks).
pub const STATS_FILE: &str = "gateway.json";

#[derive(Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct GatewayStats {
    pub states_out: u64,
    pub states_in: u64,
    pub batches_rejected: u64,
    pub states_rejected: u64,
}

impl GatewayStats {
    fn add(&mut self, o: &GatewayStats) {
        self.states_out += o.states_out;
        self.states_in += o.states_in;
        self.batches_rejected += o.batches_rejected;
        self.states_rejected += o.states_rejected;
    }
}

/// Until every copy of a remote agent's service has its subscribers on this host.
fn await_local_subscribers<G: RunGroup>(
    scenario: &Scenario<G>,
    host: usize,
    agents: &[formation_runtime::scenario::Parent],
    publishers: &[StatePublisher<crate::Msg<G>, MirrorService>],
) -> Result<(), AgentError> {
    let wanted: Vec<usize> = agents
        .iter()
        .map(|&a| subscribers_on(scenario, a, host))
        .collect();
    poll_until("gateway start-up", || {
        let waiting: Vec<&str> = agents
            .iter()
            .zip(publishers)
            .zip(&wanted)
            .filter(|((_, p), want)| p.subscribers() < **want)
            .map(|((a, _), _)| scenario.parent_id(*a))
            .collect();
        Ok((!waiting.is_empty())
            .then(|| format!("no local subscribers yet for {}", waiting.join(", "))))
    })
}
