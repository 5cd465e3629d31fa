//! Opening an agent's iceoryx2 ports and the start-up handshake: where a process
//! joins the run's shared memory.

use crate::agent_plan::{AgentPlan, Feed};
use crate::config::{AgentConfig, Mode};
pub use crate::topology::Mailbox;
use crate::topology::{board_slots, mailbox_slot, wake_slot};
use crate::{AgentError, Msg};
use formation_runtime::RunGroup;
use formation_runtime::scenario::{Parent, Scenario};
use formation_runtime::transport::{
    ParentWait, RunNamespace, StatePublisher, StateSample, StateSubscriber, WakeBoard, WakeWord,
    monotonic_ns,
};
use iceoryx2::prelude::*;
use std::cell::OnceCell;
use std::time::{Duration, Instant};

/// How long an agent waits for its subscribers to connect before giving up.
pub const HANDSHAKE_TIMEOUT: Duration = Duration::from_secs(60);
/// The longest nap of a handshake between two looks when its mailbox is rung on
/// every change it waits for (a publisher created, a subscriber connected, also by a
/// gateway and the robots' bridge): only a change that rings nothing would wait this
/// long to be seen.
const RUNG_NAP: Duration = Duration::from_millis(250);
/// The longest nap of a poll that nothing rings.
const UNRUNG_NAP: Duration = Duration::from_millis(50);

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
        Ok(Some(self.board(scenario)?.word(wake_slot(agent))?))
    }

    /// The run's board, mapped at its first use (with every slot of the run: the
    /// wake words and the mailboxes).
    fn board<G: RunGroup>(&self, scenario: &Scenario<G>) -> Result<&WakeBoard, AgentError> {
        Ok(match self.board.get() {
            Some(b) => b,
            None => {
                let b = open_board(&self.ns, scenario)?;
                self.board.get_or_init(|| b)
            }
        })
    }

    /// `who`'s start-up mailbox.
    pub fn mailbox<G: RunGroup>(
        &self,
        scenario: &Scenario<G>,
        who: Mailbox,
    ) -> Result<WakeWord, AgentError> {
        mailbox(self.board(scenario)?, scenario, who)
    }

    /// After `agent`'s publisher is created: rings the mailboxes of those waiting for
    /// it (see [`announce_publisher`]).
    pub fn announce_publisher<G: RunGroup>(
        &self,
        scenario: &Scenario<G>,
        agent: Parent,
    ) -> Result<(), AgentError> {
        announce_publisher(self.board(scenario)?, scenario, agent)
    }
}

/// After `agent`'s publisher (or a gateway's copy of it) is created on `board`'s
/// host: rings the mailboxes of those who wait for it there, its children and the
/// monitor.
pub fn announce_publisher<G: RunGroup>(
    board: &WakeBoard,
    scenario: &Scenario<G>,
    agent: Parent,
) -> Result<(), AgentError> {
    for k in scenario.children(agent) {
        mailbox(board, scenario, Mailbox::Agent(Parent::Vehicle(k)))?.ring()?;
    }
    Ok(mailbox(board, scenario, Mailbox::Monitor)?.ring()?)
}

/// `who`'s start-up mailbox on `board`.
pub fn mailbox<G: RunGroup>(
    board: &WakeBoard,
    scenario: &Scenario<G>,
    who: Mailbox,
) -> Result<WakeWord, AgentError> {
    Ok(board.word(mailbox_slot(scenario, who))?)
}

/// The run's board with every slot (its wake words and mailboxes).
pub fn open_board<G: RunGroup>(
    ns: &RunNamespace,
    scenario: &Scenario<G>,
) -> Result<WakeBoard, AgentError> {
    Ok(WakeBoard::open(ns, board_slots(scenario))?)
}

impl Endpoint {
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
///
/// It sleeps on its `mailbox` between looks; each subscription comes with its
/// publisher's mailbox, rung once when the subscription connects.
pub fn handshake<M: StateSample>(
    own: Option<(&StatePublisher<M>, usize)>,
    subscriptions: Vec<(&StateSubscriber<M>, WakeWord)>,
    mailbox: &WakeWord,
) -> Result<(), AgentError> {
    let want = own.map_or(0, |(_, want)| want);
    let mut subscriptions: Vec<_> = subscriptions
        .into_iter()
        .map(|(sub, publisher)| (sub, Some(publisher)))
        .collect();
    poll_until("start-up handshake", Some(mailbox), || {
        let mut connected = 0;
        for (sub, publisher) in &mut subscriptions {
            connected += usize::from(connect_ringing(sub, publisher)?);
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

/// Connects `sub` if its publisher is there (see [`StateSubscriber::connect`]); the
/// first time it is connected, rings `publisher`, the mailbox of the publisher that
/// waits to count it, and leaves `None` (every start-up handshake that subscribes:
/// an agent's, a gateway's, the launcher's bridge to ROS 2 robots).
pub fn connect_ringing<M: StateSample>(
    sub: &StateSubscriber<M>,
    publisher: &mut Option<WakeWord>,
) -> Result<bool, AgentError> {
    let connected = sub.connect()?;
    if connected {
        if let Some(word) = publisher.take() {
            word.ring()?;
        }
    }
    Ok(connected)
}

/// Polls `pending` until it says nothing is missing (`None`), gently: hundreds of
/// agents start at once on few cores. Between looks it naps, from 1 ms growing to
/// 50 ms, or, with a `mailbox` rung on every change `pending` looks for, until the
/// mailbox is rung (at most 250 ms: what rings nothing is still seen). After
/// [`HANDSHAKE_TIMEOUT`] the agent has stalled: the error names `what` and what
/// `pending` said was still missing.
pub fn poll_until(
    what: &str,
    mailbox: Option<&WakeWord>,
    mut pending: impl FnMut() -> Result<Option<String>, AgentError>,
) -> Result<(), AgentError> {
    let began = Instant::now();
    // Rung on every change, it sleeps the longest nap at once; otherwise the naps
    // grow from 1 ms, so that a small run starts in a few milliseconds.
    let (mut nap, longest) = match mailbox {
        Some(_) => (RUNG_NAP, RUNG_NAP),
        None => (Duration::from_millis(1), UNRUNG_NAP),
    };
    loop {
        // Read before looking: a ring between the look and the sleep ends the sleep.
        let listening = mailbox.map(WakeWord::listen);
        let Some(missing) = pending()? else {
            return Ok(());
        };
        if began.elapsed() > HANDSHAKE_TIMEOUT {
            return Err(AgentError::Stalled(format!(
                "{what} not done after {HANDSHAKE_TIMEOUT:?}: {missing}"
            )));
        }
        match listening {
            Some(l) => {
                l.wait_until(monotonic_ns() + nap.as_nanos() as u64)?;
            }
            None => std::thread::sleep(nap),
        }
        nap = (nap * 3 / 2).min(longest);
    }
}

/// After the handshake (or on a restart, which has none): opens every connection of
/// the agent's ports now rather than in the first step, so that step 0 of a realtime
/// run costs what every other step does (iceoryx2 maps the peers' shared memory in the
/// first send or receive otherwise). `own` is the agent's publisher with the samples
/// its run sends ([`crate::prefault::samples_of_run`]), whose memory is touched too.
pub fn warm_up<M: StateSample>(
    own: Option<(&StatePublisher<M>, usize)>,
    subscriptions: &[&StateSubscriber<M>],
) -> Result<(), AgentError> {
    if let Some((publisher, samples)) = own {
        publisher.warm_up(samples)?;
    }
    for sub in subscriptions {
        sub.warm_up()?;
    }
    Ok(())
}
