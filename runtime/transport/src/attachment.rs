//! What a reader outside a run needs to attach to it with a plain iceoryx2 client:
//! the run's iceoryx2 config values, the message type, and the services of each agent.
//! The launcher writes it into `run.json` as `iceoryx2`.

use super::{OBSERVER_BORROWS, RunNamespace, ServiceNames, StateMsg, StateSample};

/// How to attach to one run.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Attachment {
    /// iceoryx2 `global.prefix`, bare: `fm<id>_`.
    pub prefix: String,
    /// iceoryx2 `global.root-path`, with its trailing `/`.
    pub root_path: String,
    /// Subscriber slots of each observer service (`launch --observers`).
    pub observers: usize,
    /// Samples an observer may hold at once.
    pub observer_borrows: usize,
    pub message: MessageType,
    /// Every agent whose services exist in this namespace, reference first.
    pub agents: Vec<AttachedAgent>,
}

/// The payload of every state and observer service: a slice of the run's state
/// sample ([`StateMsg`] on SE(2), [`StateMsg3`](super::StateMsg3) on SE(3)).
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct MessageType {
    /// The element's iceoryx2 type name.
    pub type_name: String,
    /// Bytes per state.
    pub size: usize,
    pub alignment: usize,
    /// The first field of every state (its layout word, which names the group).
    pub layout: u64,
    /// The user header's iceoryx2 type name (the unit type: no header).
    pub user_header: String,
}

impl MessageType {
    /// The SE(2) state sample.
    pub fn of_state() -> MessageType {
        MessageType::of::<StateMsg>()
    }

    /// The state sample `M`.
    pub fn of<M: StateSample>() -> MessageType {
        MessageType {
            type_name: M::TYPE_NAME.to_string(),
            size: core::mem::size_of::<M>(),
            alignment: core::mem::align_of::<M>(),
            layout: M::LAYOUT,
            user_header: "()".to_string(),
        }
    }
}

/// One agent and its services.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct AttachedAgent {
    pub id: String,
    /// The agent it follows (`None` for the reference).
    pub parent: Option<String>,
    pub services: ServiceNames,
}

impl Attachment {
    /// The attachment of run `ns` with `observers` slots per observer service, for
    /// `(id, parent)` of each agent that publishes in it, whose states are `M`s.
    pub fn new<'a, M: StateSample>(
        ns: &RunNamespace,
        observers: usize,
        agents: impl IntoIterator<Item = (&'a str, Option<&'a str>)>,
    ) -> Attachment {
        Attachment {
            prefix: ns.prefix().to_string(),
            root_path: ns.root_path(),
            observers,
            observer_borrows: OBSERVER_BORROWS,
            message: MessageType::of::<M>(),
            agents: agents
                .into_iter()
                .map(|(id, parent)| AttachedAgent {
                    id: id.to_string(),
                    parent: parent.map(str::to_string),
                    services: ServiceNames::of(id, observers),
                })
                .collect(),
        }
    }
}
