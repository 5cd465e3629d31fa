//! One observer port per agent (`observe/<agent>`, one of its observer slots each),
//! opened as the agents create their services and kept across their restarts: a
//! port whose agent has had no publisher for a while, or whose receive failed, is
//! dropped and opened again (still one slot: the old port goes first). Generic over
//! the state sample: SE(2) [`StateMsg`] or SE(3) `StateMsg3`.

use formation_runtime::transport::{ObserverSubscriber, StateSample, TransportError, iceoryx2};
use iceoryx2::prelude::{Node, ipc};
use std::time::{Duration, Instant};

/// A port with no publisher this long is opened afresh (the agent's service may
/// have been created anew meanwhile).
const REOPEN_AFTER: Duration = Duration::from_millis(500);

/// Where one agent's port is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum PortState {
    /// The agent's observer service does not exist yet (or no longer).
    Waiting,
    /// Attached, and the agent publishes.
    Up,
    /// Attached, but the agent has no publisher (it died and is restarting).
    Down,
}

#[derive(Debug)]
struct Port<M: StateSample> {
    id: String,
    port: Option<ObserverSubscriber<M>>,
    state: PortState,
    /// Since when the agent has had no publisher (kept across a reopening).
    down_since: Option<Instant>,
    /// Times a publisher came back after the agent had none.
    returns: u32,
    /// The agent has published while attached (a first publisher is no return).
    was_up: bool,
    /// The port has made its end of the connection to a publisher of the agent's:
    /// from then on it gets every sample sent (its queue keeping the newest).
    connected: bool,
}

impl<M: StateSample> Port<M> {
    /// Lets go of the port, to be opened (and attached) again.
    fn drop_port(&mut self) {
        self.port = None;
        self.connected = false;
        self.state = PortState::Waiting;
    }

    /// Notes whether the agent publishes now.
    fn publishing(&mut self, yes: bool, now: Instant) {
        if yes {
            if self.down_since.take().is_some() && self.was_up {
                self.returns += 1;
            }
            self.was_up = true;
            self.state = PortState::Up;
        } else {
            self.down_since.get_or_insert(now);
            self.state = PortState::Down;
        }
    }
}

/// The observer ports of the agents a reader follows.
#[derive(Debug)]
pub struct ObserverPorts<M: StateSample> {
    ports: Vec<Port<M>>,
    /// Observer slots per agent of the run (for the message when none is free).
    slots: usize,
}

impl<M: StateSample> ObserverPorts<M> {
    /// Ports for `agents` (none opened yet), in a run with `slots` observer slots.
    pub fn new<'a>(agents: impl IntoIterator<Item = &'a str>, slots: usize) -> Self {
        ObserverPorts {
            ports: agents
                .into_iter()
                .map(|id| Port {
                    id: id.to_string(),
                    port: None,
                    state: PortState::Waiting,
                    down_since: None,
                    returns: 0,
                    was_up: false,
                    connected: false,
                })
                .collect(),
            slots,
        }
    }

    pub fn len(&self) -> usize {
        self.ports.len()
    }

    pub fn is_empty(&self) -> bool {
        self.ports.is_empty()
    }

    /// The id of agent `i`.
    pub fn id(&self, i: usize) -> &str {
        &self.ports[i].id
    }

    pub fn state(&self, i: usize) -> PortState {
        self.ports[i].state
    }

    /// Times agent `i`'s publisher came back after it had none.
    pub fn returns(&self, i: usize) -> u32 {
        self.ports[i].returns
    }

    /// Opens every port whose service exists now and connects every open port to
    /// the agent's publishers, without reading; returns the agents newly attached: a
    /// port counts as attached once it is connected to a publisher, so that it gets
    /// every sample sent from then on. Every observer slot of a service taken is an
    /// error (exit 3).
    pub fn attach(&mut self, node: &Node<ipc::Service>) -> anyhow::Result<Vec<usize>> {
        let mut attached = Vec::new();
        for (i, p) in self.ports.iter_mut().enumerate() {
            if p.port.is_none() {
                match ObserverSubscriber::open(node, &p.id) {
                    Ok(opened) => {
                        p.publishing(opened.publishers() > 0, Instant::now());
                        p.port = Some(opened);
                    }
                    // An agent creates its observer service when it starts.
                    Err(TransportError::OpenService { .. }) => continue,
                    Err(e) => {
                        return Err(anyhow::Error::new(e).context(format!(
                            "attaching to {} (every one of the run's {} observer slots taken?)",
                            p.id, self.slots
                        )));
                    }
                }
            }
            let Some(port) = &p.port else { continue };
            match port.connect() {
                Ok(0) => {}
                Ok(_) => {
                    if !std::mem::replace(&mut p.connected, true) {
                        attached.push(i);
                    }
                }
                // Dropped, and opened again at the next call.
                Err(_) => p.drop_port(),
            }
        }
        Ok(attached)
    }

    /// Consumes every sample queued for agent `i`, calling `f` on each state in order;
    /// notes whether the agent publishes. Returns the number of samples. A receive
    /// that fails drops the port (opened again by the next [`ObserverPorts::attach`]).
    pub fn drain(&mut self, i: usize, f: impl FnMut(&M)) -> usize {
        let p = &mut self.ports[i];
        let Some(port) = &p.port else { return 0 };
        let samples = match port.drain(f) {
            Ok(n) => n,
            Err(_) => {
                p.drop_port();
                return 0;
            }
        };
        let now = Instant::now();
        p.publishing(port.publishers() > 0, now);
        if p.down_since.is_some_and(|t| now - t > REOPEN_AFTER) {
            // Opened again at the next attach; the downtime goes on.
            p.drop_port();
            p.down_since = Some(now);
        }
        samples
    }

    /// Lets go of every port (before the node goes).
    pub fn close(&mut self) {
        for p in &mut self.ports {
            p.port = None;
        }
    }
}
