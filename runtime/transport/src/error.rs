//! Transport errors: every variant names the operation that failed.

use std::path::PathBuf;

use iceoryx2::node::{NodeCleanupFailure, NodeCreationFailure, NodeListFailure};
use iceoryx2::port::listener::{ListenerCreateError, ListenerWaitError};
use iceoryx2::port::notifier::{NotifierCreateError, NotifierNotifyError};
use iceoryx2::port::publisher::PublisherCreateError;
use iceoryx2::port::subscriber::SubscriberCreateError;
use iceoryx2::port::update_connections::ConnectionFailure;
use iceoryx2::port::{LoanError, ReceiveError, SendError};
use iceoryx2::prelude::SemanticStringError;
use iceoryx2::service::builder::event::{EventOpenError, EventOpenOrCreateError};
use iceoryx2::service::builder::publish_subscribe::{
    PublishSubscribeCreateError, PublishSubscribeOpenError, PublishSubscribeOpenOrCreateError,
};
use iceoryx2::service::service_name::ServiceNameError;

/// Why a received state sample ([`StateSample::check`](super::StateSample::check)) is not usable.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum SampleFault {
    /// The `layout` word is not [`LAYOUT`](super::LAYOUT): the sender uses another message layout.
    #[error("wrong message layout {found:#018x}, expected {expected:#018x}")]
    WrongLayout { found: u64, expected: u64 },
    /// A time, pose or twist field is NaN or infinite.
    #[error("non-finite field in state message")]
    NonFinite,
    /// `|cos^2 + sin^2 - 1|` exceeds the tolerance.
    #[error("rotation is not rigid: cos^2 + sin^2 - 1 = {residual:e}")]
    NotRigid { residual: f64 },
    /// SE(3): `| |q|^2 - 1 |` exceeds the tolerance.
    #[error("rotation is not rigid: |q|^2 - 1 = {residual:e}")]
    NotUnit { residual: f64 },
}

/// Failures of the iceoryx2 transport. Each variant names the operation; `source`
/// is the error of that operation (iceoryx2's own type per call, or the OS's), and
/// the message ends with it.
#[derive(Debug, thiserror::Error)]
pub enum TransportError {
    /// Opening, reading or appending to an agent's journal failed.
    #[error("journal {}: {what}: {source}", path.display())]
    Journal {
        path: std::path::PathBuf,
        what: &'static str,
        #[source]
        source: std::io::Error,
    },
    /// An append that does not continue the journal's steps.
    #[error("journal {}: append of step {step} after {records} records", path.display())]
    JournalGap {
        path: std::path::PathBuf,
        step: u64,
        records: u64,
    },
    /// An append of a sample whose first word (its layout word) is zero: the journal
    /// would read it as an unwritten slot.
    #[error("journal {}: the state of step {step} has no layout word", path.display())]
    JournalUnmarked { path: std::path::PathBuf, step: u64 },
    #[error("invalid run id {id:?}: {reason}")]
    InvalidRunId { id: String, reason: &'static str },
    #[error("invalid name {name:?}: {reason}")]
    InvalidName { name: String, reason: String },
    /// A name iceoryx2 does not take as a service name.
    #[error("invalid name {name:?}: not a service name: {source}")]
    InvalidServiceName {
        name: String,
        #[source]
        source: ServiceNameError,
    },
    /// A name iceoryx2 does not take as a node name.
    #[error("invalid name {name:?}: not a node name: {source}")]
    InvalidNodeName {
        name: String,
        #[source]
        source: SemanticStringError,
    },
    #[error("invalid service limits: {0}")]
    InvalidLimits(String),
    #[error("run {run} is not live: no {}", root.display())]
    NoRun { run: String, root: PathBuf },
    #[error("creating node {node:?}: {source}")]
    CreateNode {
        node: String,
        #[source]
        source: NodeCreationFailure,
    },
    #[error("opening service {service:?}: {source}")]
    OpenService {
        service: String,
        #[source]
        source: OpenServiceError,
    },
    #[error("creating publisher on {service:?}: {source}")]
    CreatePublisher {
        service: String,
        #[source]
        source: PublisherCreateError,
    },
    #[error("creating subscriber on {service:?}: {source}")]
    CreateSubscriber {
        service: String,
        #[source]
        source: SubscriberCreateError,
    },
    #[error("creating notifier on {service:?}: {source}")]
    CreateNotifier {
        service: String,
        #[source]
        source: NotifierCreateError,
    },
    #[error("creating listener on {service:?}: {source}")]
    CreateListener {
        service: String,
        #[source]
        source: ListenerCreateError,
    },
    #[error("handshake on {service:?}: {connected} of {expected} subscribers after {waited:?}")]
    Handshake {
        service: String,
        connected: usize,
        expected: usize,
        waited: std::time::Duration,
    },
    #[error("batch of {len} states does not fit a sample (1 ..= {max})")]
    BatchSize { len: usize, max: usize },
    #[error("loaning a sample on {service:?}: {source}")]
    Loan {
        service: String,
        #[source]
        source: LoanError,
    },
    #[error("sending a sample on {service:?}: {source}")]
    Send {
        service: String,
        #[source]
        source: SendError,
    },
    /// Opening the connections of a port to its peers on the other side of a service
    /// (`peers`: "subscribers", "listeners" or "publishers").
    #[error("connecting to the {peers} of {service:?}: {source}")]
    Connect {
        service: String,
        peers: &'static str,
        #[source]
        source: ConnectionFailure,
    },
    #[error("notifying on {service:?}: {source}")]
    Notify {
        service: String,
        #[source]
        source: NotifierNotifyError,
    },
    #[error("receiving on {service:?}: {source}")]
    Receive {
        service: String,
        #[source]
        source: ReceiveError,
    },
    #[error("reading events on {service:?}: {source}")]
    ListenerWait {
        service: String,
        #[source]
        source: ListenerWaitError,
    },
    /// A run's wake board could not be opened or mapped (`what`: the step).
    #[error("wake board {}: {what}: {source}", path.display())]
    WakeBoard {
        path: std::path::PathBuf,
        what: &'static str,
        #[source]
        source: std::io::Error,
    },
    /// A wake slot past the end of the board that was opened.
    #[error("wake slot {slot} is past the wake board's end ({slots} slots)")]
    WakeSlot { slot: usize, slots: usize },
    /// A subscriber opened without a listener was passed to a [`Waiter`](super::Waiter).
    #[error("{service}: opened without a listener, so no waiter can wait on it")]
    NoListener { service: String },
    /// The waiter's epoll set or timer failed (`what`: the system call).
    #[error("waiting for events: {what}: {source}")]
    Wait {
        what: &'static str,
        #[source]
        source: std::io::Error,
    },
    #[error("listing nodes of run {run}: {source}")]
    ListNodes {
        run: String,
        #[source]
        source: NodeListFailure,
    },
    #[error("removing stale resources of dead nodes of run {run}: {source}")]
    RemoveDeadNodes {
        run: String,
        #[source]
        source: DeadNodeError,
    },
    #[error("wiping {path}: {source}")]
    Wipe {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("refusing the run folder {}: {reason}", path.display())]
    UnsafeBase { path: PathBuf, reason: String },
    #[error("claiming run {run} ({}): {source}", path.display())]
    Claim {
        run: String,
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// Creating or initialising iceoryx2's global segment failed (`what`: the step).
    #[error("securing iceoryx2's global segment {}: {what}: {source}", path.display())]
    GlobalSegmentIo {
        path: PathBuf,
        what: &'static str,
        #[source]
        source: std::io::Error,
    },
    /// iceoryx2 did not take the global segment as created for it, or made a file of
    /// the run accessible to others.
    #[error("securing iceoryx2's global segment {}: {reason}", path.display())]
    GlobalSegment { path: PathBuf, reason: String },
    #[error("raising the file-descriptor limit: {0}")]
    FdLimit(#[source] std::io::Error),
}

impl TransportError {
    /// Whether this is the opening of a service that a creator left half-created
    /// (iceoryx2's `HangsInCreation`: a process died while creating it; the
    /// dead-node cleanup, [`RunNamespace::remove_dead_nodes`](super::RunNamespace::remove_dead_nodes),
    /// removes it).
    pub fn is_hanging_in_creation(&self) -> bool {
        matches!(self, TransportError::OpenService { source, .. } if source.is_hanging_in_creation())
    }
}

/// Why a service could not be opened: iceoryx2's error of the call that opened it.
#[derive(Debug, thiserror::Error)]
pub enum OpenServiceError {
    /// Opening or creating a publish-subscribe service (the run's own ports).
    #[error(transparent)]
    PublishSubscribe(#[from] PublishSubscribeOpenOrCreateError),
    /// Opening an existing publish-subscribe service (a reader outside the run).
    #[error(transparent)]
    PublishSubscribeOpen(#[from] PublishSubscribeOpenError),
    /// Opening or creating an event service.
    #[error(transparent)]
    Event(#[from] EventOpenOrCreateError),
}

impl OpenServiceError {
    /// Whether iceoryx2 found the service hanging in creation.
    pub fn is_hanging_in_creation(&self) -> bool {
        use PublishSubscribeOpenOrCreateError as Ps;
        match self {
            OpenServiceError::PublishSubscribe(Ps::PublishSubscribeOpenError(e))
            | OpenServiceError::PublishSubscribeOpen(e) => {
                *e == PublishSubscribeOpenError::HangsInCreation
            }
            OpenServiceError::PublishSubscribe(Ps::PublishSubscribeCreateError(e)) => {
                *e == PublishSubscribeCreateError::HangsInCreation
            }
            OpenServiceError::Event(EventOpenOrCreateError::EventOpenError(e)) => {
                *e == EventOpenError::HangsInCreation
            }
            OpenServiceError::PublishSubscribe(Ps::SystemInFlux)
            | OpenServiceError::Event(
                EventOpenOrCreateError::EventCreateError(_) | EventOpenOrCreateError::SystemInFlux,
            ) => false,
        }
    }
}

/// Why the resources of a dead node of a run could not all be removed.
#[derive(Debug, thiserror::Error)]
pub enum DeadNodeError {
    /// iceoryx2's cleanup of the node `node` failed.
    #[error("node {node}: {source}")]
    Node {
        node: String,
        #[source]
        source: NodeCleanupFailure,
    },
    /// A service a dead process left half-created could not be inspected or removed.
    #[error("service {} left half-created by a dead process: {source}", path.display())]
    HalfCreated {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}
