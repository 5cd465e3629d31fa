//! Transport errors: every variant names the operation that failed.

use std::path::PathBuf;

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

/// Failures of the iceoryx2 transport. Each variant names the operation; `detail`
/// carries iceoryx2's own error (formatted, since its error types differ per call).
#[derive(Debug, thiserror::Error)]
pub enum TransportError {
    #[error("journal {}: {detail}", path.display())]
    Journal {
        path: std::path::PathBuf,
        detail: String,
    },
    #[error("invalid run id {id:?}: {reason}")]
    InvalidRunId { id: String, reason: &'static str },
    #[error("invalid name {name:?}: {reason}")]
    InvalidName { name: String, reason: String },
    #[error("invalid service limits: {0}")]
    InvalidLimits(String),
    #[error("run {run} is not live: no {}", root.display())]
    NoRun { run: String, root: PathBuf },
    #[error("creating node {node:?}: {detail}")]
    CreateNode { node: String, detail: String },
    #[error("opening service {service:?}: {detail}")]
    OpenService { service: String, detail: String },
    #[error("creating publisher on {service:?}: {detail}")]
    CreatePublisher { service: String, detail: String },
    #[error("creating subscriber on {service:?}: {detail}")]
    CreateSubscriber { service: String, detail: String },
    #[error("creating notifier on {service:?}: {detail}")]
    CreateNotifier { service: String, detail: String },
    #[error("creating listener on {service:?}: {detail}")]
    CreateListener { service: String, detail: String },
    #[error("handshake on {service:?}: {connected} of {expected} subscribers after {waited:?}")]
    Handshake {
        service: String,
        connected: usize,
        expected: usize,
        waited: std::time::Duration,
    },
    #[error("batch of {len} states does not fit a sample (1 ..= {max})")]
    BatchSize { len: usize, max: usize },
    #[error("loaning a sample on {service:?}: {detail}")]
    Loan { service: String, detail: String },
    #[error("sending a sample on {service:?}: {detail}")]
    Send { service: String, detail: String },
    #[error("notifying on {service:?}: {detail}")]
    Notify { service: String, detail: String },
    #[error("receiving on {service:?}: {detail}")]
    Receive { service: String, detail: String },
    #[error("reading events on {service:?}: {detail}")]
    ListenerWait { service: String, detail: String },
    #[error("waiting for events: {detail}")]
    Wait { detail: String },
    #[error("listing nodes of run {run}: {detail}")]
    ListNodes { run: String, detail: String },
    #[error("removing stale resources of dead nodes of run {run}: {detail}")]
    RemoveDeadNodes { run: String, detail: String },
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
    #[error("securing iceoryx2's global segment {}: {detail}", path.display())]
    GlobalSegment { path: PathBuf, detail: String },
    #[error("raising the file-descriptor limit: {0}")]
    FdLimit(#[source] std::io::Error),
}
