//! Opening an agent's iceoryx2 ports and the start-up handshake: where a process
//! joins the run's shared memory.

use crate::agent_plan::{AgentPlan, Feed};
use crate::config::{AgentConfig, Mode};
use crate::topology::{wake_slot, wake_slots};
use crate::{AgentError, Msg};
use formation_runtime::RunGroup;
use formation_runtime::scenario::{Parent, Scenario};
use formation_runtime::transport::{
    ParentWait, RunNamespace, StatePublisher, StateSample, StateSubscriber, WakeBoard, WakeWord,
};
use iceoryx2::prelude::*;
use std::cell::OnceCell;
use std::time::{Duration, Instant};

/// How long an agent waits for its subscribers to connect before giving up.
pub const HANDSHAKE_TIMEOUT: Duration = Duration::from_secs(60);

/// The run's namespace and this process's node.
pub struct Endpoint {
    pub ns: RunNamespace,
    pub node: Node<ipc::Service>,
    mode: Mode,
    /// The run's wake board (realtime runs), mapped at its first use.
    board: OnceCell<WakeBoard>,
}

impl Endpoint {
    pub fn join(config: &AgentConfig) -> Result<Endpoint, AgentError> {
        let ns = RunNamespace::new(&config.run)?;
        let node = ns.create_node(&config.id)?;
        Ok(Endpoint {
            ns,
            node,
            mode: config.mode,
            board: OnceCell::new(),
        })
    }

    /// The publisher of the planned agent's state (and of its observer service, with
    /// the run's observer slots); in a realtime run it also rings the agent's word on
    /// the wake board after every send.
    pub fn publisher<G: RunGroup>(
        &self,
        scenario: &Scenario<G>,
        plan: &AgentPlan<G>,
    ) -> Result<StatePublisher<Msg<G>>, AgentError> {
        let name = scenario.parent_id(plan.agent);
        let publisher = StatePublisher::create(&self.node, name, &plan.publish)?;
        Ok(match self.wake_word(scenario, plan.agent)? {
            Some(word) => publisher.ringing(word),
            None => publisher,
        })
    }

    /// A vehicle's subscription to its parent `feed` and how it waits for it: in a
    /// realtime run on the parent's word on the wake board (the subscriber has no
    /// iceoryx2 listener, so the parent's notifier skips it), otherwise on events.
    pub fn parent_subscription<G: RunGroup>(
        &self,
        scenario: &Scenario<G>,
        feed: &Feed<G>,
    ) -> Result<(StateSubscriber<Msg<G>>, ParentWait), AgentError> {
        let name = scenario.parent_id(feed.agent);
        Ok(match self.wake_word(scenario, feed.agent)? {
            Some(word) => (
                StateSubscriber::open_unheard(&self.node, name, &feed.limits)?,
                ParentWait::Board(word),
            ),
            None => (
                StateSubscriber::open(&self.node, name, &feed.limits)?,
                ParentWait::events()?,
            ),
        })
    }

    /// `agent`'s word on the run's wake board, in a realtime run (`None` otherwise).
    fn wake_word<G: RunGroup>(
        &self,
        scenario: &Scenario<G>,
        agent: Parent,
    ) -> Result<Option<WakeWord>, AgentError> {
        if self.mode != Mode::Realtime {
            return Ok(None);
        }
        let board = match self.board.get() {
            Some(b) => b,
            None => {
                let b = WakeBoard::open(&self.ns, wake_slots(scenario))?;
                self.board.get_or_init(|| b)
            }
        };
        Ok(Some(board.word(wake_slot(agent))?))
    }

    /// The monitor's subscriber to the states of `feed`. In a realtime run it has no
    /// iceoryx2 listener: the monitor drains every subscriber on its own clock, so a
    /// datagram per state from every agent would buy nothing.
    pub fn monitor_subscriber<G: RunGroup>(
        &self,
        scenario: &Scenario<G>,
        feed: &Feed<G>,
    ) -> Result<StateSubscriber<Msg<G>>, AgentError> {
        let name = scenario.parent_id(feed.agent);
        Ok(match self.mode {
            Mode::Realtime => StateSubscriber::open_unheard(&self.node, name, &feed.limits)?,
            Mode::Deterministic => StateSubscriber::open(&self.node, name, &feed.limits)?,
        })
    }
}

/// The start-up handshake, before an agent says `ready`: blocks until each of its
/// subscriptions is connected to a live publisher (iceoryx2 connects a subscriber
/// port only to publishers that exist when the port is created, so ports are made
/// lazily) and, if it publishes, until every expected subscriber (children and
/// monitor) is connected, since samples sent before a subscriber connects never
/// reach it. `own` is the agent's publisher and how many subscribers it waits for
/// ([`AgentPlan::subscribers`]: counted once, since it scans the tree; at 1024 agents,
/// every poll of every agent scanning it was a tenth of the start-up's CPU).
pub fn handshake<M: StateSample>(
    own: Option<(&StatePublisher<M>, usize)>,
    subscriptions: &[&StateSubscriber<M>],
) -> Result<(), AgentError> {
    let want = own.map_or(0, |(_, want)| want);
    poll_until("start-up handshake", || {
        let mut connected = 0;
        for sub in subscriptions {
            connected += usize::from(sub.connect()?);
        }
        let have = own.map_or(0, |(p, _)| p.subscribers());
        Ok((connected < subscriptions.len() || have < want).then(|| {
            format!(
                "{connected} of {} subscriptions connected, {have} of {want} subscribers",
                subscriptions.len()
            )
        }))
    })
}

/// Polls `pending` until it says nothing is missing (`None`), gently: hundreds of agents
/// start at once on few cores (naps from 1 ms growing to 50 ms). After
/// [`HANDSHAKE_TIMEOUT`] the agent has stalled: the error names `what` and what
/// `pending` said was still missing.
pub fn poll_until(
    what: &str,
    mut pending: impl FnMut() -> Result<Option<String>, AgentError>,
) -> Result<(), AgentError> {
    let began = Instant::now();
    let mut nap = Duration::from_millis(1);
    loop {
        let Some(missing) = pending()? else {
            return Ok(());
        };
        if began.elapsed() > HANDSHAKE_TIMEOUT {
            return Err(AgentError::Stalled(format!(
                "{what} not done after {HANDSHAKE_TIMEOUT:?}: {missing}"
            )));
        }
        std::thread::sleep(nap);
        nap = (nap * 3 / 2).min(Duration::from_millis(50));
    }
}

/// After the handshake (or on a restart, which has none): opens every connection of
/// the agent's ports now rather than in the first step, so that step 0 of a realtime
/// run costs what every other step does (iceoryx2 maps the peers' shared memory in the
/// first send or receive otherwise).
pub fn warm_up<M: StateSample>(
    own: Option<&StatePublisher<M>>,
    subscriptions: &[&StateSubscriber<M>],
) -> Result<(), AgentError> {
    if let Some(publisher) = own {
        publisher.warm_up()?;
    }
    for sub in subscriptions {
        sub.warm_up()?;
    }
    Ok(())
}
