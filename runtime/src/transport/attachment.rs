//! What a reader outside a run needs to attach to it with a plain iceoryx2 client:
//! the run's iceoryx2 config values, the message type, and the services of each agent.
//! The launcher writes it into `run.json` as `iceoryx2`.

use super::{LAYOUT, OBSERVER_BORROWS, RunNamespace, ServiceNames, StateMsg, TYPE_NAME};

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

/// The payload of every state and observer service: a slice of [`StateMsg`].
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct MessageType {
    /// The element's iceoryx2 type name.
    pub type_name: String,
    /// Bytes per state.
    pub size: usize,
    pub alignment: usize,
    /// The first field of every state ([`LAYOUT`]).
    pub layout: u64,
    /// The user header's iceoryx2 type name (the unit type: no header).
    pub user_header: String,
}

impl MessageType {
    pub fn of_state() -> MessageType {
        MessageType {
            type_name: TYPE_NAME.to_string(),
            size: core::mem::size_of::<StateMsg>(),
            alignment: core::mem::align_of::<StateMsg>(),
            layout: LAYOUT,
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
    /// `(id, parent)` of each agent that publishes in it.
    pub fn new<'a>(
        ns: &RunNamespace,
        observers: usize,
        agents: impl IntoIterator<Item = (&'a str, Option<&'a str>)>,
    ) -> Attachment {
        Attachment {
            prefix: ns.prefix().to_string(),
            root_path: ns.root_path(),
            observers,
            observer_borrows: OBSERVER_BORROWS,
            message: MessageType::of_state(),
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
