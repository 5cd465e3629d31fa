//! The gateway process of one host of a multi-host run: it holds the host's Zenoh
//! session and carries every edge that crosses hosts, so that vehicles never care
//! where their parent lives (they stay on iceoryx2).
//!
//! - [`plan`]: which states go out of this host and which come in.
//! - [`outbound`]: local shared memory to the network (a thread of its own).
//! - [`inbound`]: the network to local shared memory, journaled (the main loop).
//! - [`journals`]: journals across hosts, to fill gaps.
//! - [`session`]: how a session of the run is opened (the launchers use it too),
//!   secured by [`security`] (mutual TLS) and [`access`] (who may say what).

pub mod access;
mod inbound;
mod journals;
mod live;
mod outbound;
pub mod plan;
pub mod security;
pub mod session;

/// The iceoryx2 service type of the mirror publishers (used from Zenoh's callbacks).
pub use live::MirrorService;

use crate::AgentError;
use crate::admission::RunSteps;
use crate::config::AgentConfig;
use crate::config::Mode;
use crate::inbox::Inbox;
use crate::launcher_link::LauncherLink;
use crate::outlet::Outlet;
use crate::ports::{HANDSHAKE_TIMEOUT, poll_until};
use crate::topology::{initial_state, limits_of, subscribers_on, wake_slot};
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
    let hosts = scenario.placement.hosts().to_vec();
    let session = session::open(&session::SessionSpec {
        listen: &net.listen,
        connect: &net.connect,
        config_file: net.zenoh_config.as_deref(),
        security: &net.security,
        run: Some((&keys, &hosts)),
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
            keys.journal(&net.host, id),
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
            host: net.host.clone(),
        },
        crossings.outbound.clone(),
        shared.clone(),
        ready_tx,
    )?;

    // In: this host's copies of the remote agents' state services.
    let ns = RunNamespace::new(&config.run)?;
    let node = ns.create_node_of::<MirrorService>(&config.id)?;
    // In a realtime run this host's children wait on the wake board: each mirror
    // rings its agent's word, as the agent itself would on its own host. In any run,
    // a mirror created rings the start-up mailboxes of those who wait for it.
    let board = crate::ports::open_board(&ns, scenario)?;
    let mut publishers = Vec::new();
    for &agent in &crossings.inbound {
        let id = scenario.parent_id(agent);
        let publisher =
            StatePublisher::create(&node, id, &limits_of(scenario, agent, config.mode))?;
        publishers.push(match config.mode {
            Mode::Realtime => publisher.ringing(board.word(wake_slot(agent))?),
            Mode::Deterministic => publisher,
        });
        crate::ports::announce_publisher(&board, scenario, agent)?;
    }
    if !config.resume {
        await_local_subscribers(scenario, host, &crossings.inbound, &publishers)?;
    }
    for publisher in &publishers {
        // A mirror sends what comes off the network, in samples of any size: one.
        publisher.warm_up(1)?;
    }
    let mut streams = Vec::new();
    let journal_rejected = Arc::new(AtomicU64::new(0));
    for (&agent, publisher) in crossings.inbound.iter().zip(publishers) {
        let id = scenario.parent_id(agent).to_string();
        let outlet = Outlet::<G, MirrorService>::new(
            &config.journal_dir(),
            &id,
            publisher,
            crate::prefault::journal_appends(config.mode, scenario.steps_total),
            config.mode,
        )?;
        let from = scenario.host_of(agent.into()).to_string();
        let offset_ns = net
            .clock_offsets
            .iter()
            .find(|(h, _)| *h == from)
            .map_or(0, |(_, o)| *o);
        let remote = |session: &zenoh::Session| {
            inbound::remote_journal(
                session,
                inbound::Asked {
                    keys: &keys,
                    host: &from,
                    agent: &id,
                    tag,
                },
                cut.clone(),
                journal_rejected.clone(),
            )
        };
        let next = outlet.recorded();
        let inbox = Inbox::with_source(
            &id,
            remote(&session),
            next,
            scenario.dt,
            initial_state(scenario, agent),
        )
        .admitting(RunSteps::of(scenario));
        streams.push(Stream {
            complete: next > scenario.steps_total,
            outlet,
            inbox,
            offset_ns,
            unrecorded: Vec::new(),
            taken: Vec::new(),
            remote: remote(&session),
            from,
        });
    }

    // In, from the network: deterministic batches go to the main loop on a channel;
    // realtime states are published from the callback (see `live`).
    // Every host's puts on an agent's key come in, and only the agent's own host's
    // are taken: a host speaks on the network under its own name only (the access
    // rules of its certificate), and here no host may speak for another's agent.
    let (tx, arrivals) = mpsc::channel::<Arrival>();
    let mut lives: Vec<SharedLive<crate::Msg<G>>> = Vec::new();
    let mut subscribers = Vec::new();
    let wrong_host = Arc::new(AtomicU64::new(0));
    let clock = RunSteps::of(scenario).paced(config.speed);
    for (i, (&agent, stream)) in crossings.inbound.iter().zip(&streams).enumerate() {
        let key = keys.state_any(scenario.parent_id(agent));
        let builder = session.declare_subscriber(key.clone());
        let from_agents_host = {
            let (keys, from, wrong_host) = (keys.clone(), stream.from.clone(), wrong_host.clone());
            move |sample: &zenoh::sample::Sample| {
                let ok = keys
                    .speaker(sample.key_expr().as_str())
                    .is_some_and(|(host, _)| host == from);
                if !ok {
                    wrong_host.fetch_add(1, Ordering::Relaxed);
                }
                ok
            }
        };
        let subscriber = match config.mode {
            Mode::Deterministic => {
                let tx = tx.clone();
                builder
                    .callback(move |sample| {
                        if from_agents_host(&sample) {
                            let _ = tx.send((i, sample.payload().to_bytes().into_owned()));
                        }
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
                    clock.clone(),
                )));
                lives.push(live.clone());
                builder
                    .callback(move |sample| {
                        if from_agents_host(&sample) {
                            live::deliver(&live, &sample.payload().to_bytes());
                        }
                    })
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
    let start_ns = link.ready_then_wait_for_start(&mut orders)?;
    clock.start(start_ns);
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
    let (mut live_batches, mut live_states, mut live_out) = (0, 0, 0);
    for live in &lives {
        if let Ok(live) = live.lock() {
            live_batches += live.batches_rejected;
            live_states += live.states_rejected;
            live_out += live.out_of_run;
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
        states_out_of_run: inbound
            .streams
            .iter()
            .map(|s| s.inbox.out_of_run)
            .sum::<u64>()
            + live_out,
        wrong_host: wrong_host.load(Ordering::Relaxed),
        journal_answers_rejected: journal_rejected.load(Ordering::Relaxed),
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
/// processes: states sent to and received from the other hosts, and what it refused.
pub const STATS_FILE: &str = "gateway.json";

#[derive(Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct GatewayStats {
    pub states_out: u64,
    pub states_in: u64,
    /// Batches that were not this run's, or malformed.
    pub batches_rejected: u64,
    /// States that failed the checks (non-finite, non-rigid) or went backwards.
    pub states_rejected: u64,
    /// States that are not of the run: past its last step, at another time than
    /// their step's, ahead of the run's clock (realtime), or ahead of what the
    /// sender's journal could fill (deterministic).
    pub states_out_of_run: u64,
    /// Batches put on an agent's key by a host that is not the agent's.
    pub wrong_host: u64,
    /// Journal answers refused: from a host that is not the agent's, or not exactly
    /// the range asked.
    pub journal_answers_rejected: u64,
}

impl GatewayStats {
    fn add(&mut self, o: &GatewayStats) {
        self.states_out += o.states_out;
        self.states_in += o.states_in;
        self.batches_rejected += o.batches_rejected;
        self.states_rejected += o.states_rejected;
        self.states_out_of_run += o.states_out_of_run;
        self.wrong_host += o.wrong_host;
        self.journal_answers_rejected += o.journal_answers_rejected;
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
    poll_until("gateway start-up", None, || {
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
