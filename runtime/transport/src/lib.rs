//! `formation-transport`: the iceoryx2 shared-memory transport: messages, services and
//! per-run namespaces.
//!
//! No maths and no scenario knowledge: an agent's state is a [`StateMsg`]; agent `a` publishes
//! batches of them on `state/<a>` (plus a notification on `state/<a>/ev`) with a
//! [`StatePublisher`]; its children and the monitor read them with [`StateSubscriber`]s and
//! block in a [`Waiter`] (or, in a realtime run, on the publisher's word of the run's
//! [`WakeBoard`]: [`ParentWait`]). A ROS 2 robot's poses reach its vehicle on `robot/<agent>/pose`
//! ([`PoseOutlet`], [`PoseInlet`]). Readers outside the run attach to `observe/<agent>` with an
//! [`ObserverSubscriber`]: the same samples, on a service that never makes the
//! publisher wait. All resources of one run live in its [`RunNamespace`], which can be
//! wiped after the run (also after a crash). Every process of a run opens the state services
//! with the same [`ServiceLimits`].
//!
//! Between hosts, states travel as [`wire`] batches under the run's [`keys`]; the
//! network itself (Zenoh) is the gateway agent's business, not this crate's.

mod attachment;
mod cleanup;
mod clock;
mod error;
mod fdlimit;
mod global_segment;
mod half_created;
mod journal;
mod keys;
mod limits;
mod message;
mod message3;
mod namespace;
mod observer;
mod owner;
mod parent_wait;
mod pose;
mod publisher;
mod sample;
mod services;
mod subscriber;
mod unsized_storage;
mod waiter;
mod wake_board;
mod wire;

pub use attachment::{AttachedAgent, Attachment, MessageType};
pub use cleanup::Wiped;
pub use clock::{monotonic_ns, realtime_minus_monotonic_ns, realtime_ns};
pub use error::{DeadNodeError, OpenServiceError, SampleFault, TransportError};
pub use fdlimit::{open_fds, raise_fd_limit};
pub use journal::{Appends, JournalReader, JournalWriter, journal_path};
pub use keys::{MAX_RUN_NAME_LEN, RunKeys, RunNameError, Said, Token, check_run_name};
pub use limits::{Delivery, ServiceLimits};
pub use message::{LAYOUT, RIGID_TOL, StateMsg, TYPE_NAME};
pub use message3::{LAYOUT3, StateMsg3, TYPE_NAME3};
pub use namespace::{MAX_RUN_ID_LEN, RunNamespace, SHM_DIR, base_dir};
pub use observer::{MAX_OBSERVERS, OBSERVER_BORROWS, ObserverSubscriber};
pub use owner::{
    Candidate, Liveness, Oddity, OwnerLock, base_dir_problem, ensure_base_dir, runs_of_this_user,
};
pub use parent_wait::ParentWait;
pub use pose::{PoseInlet, PoseOutlet, pose_service_name};
pub use publisher::StatePublisher;
pub use sample::{Spoil, StateSample, WireGroup};
pub use services::{
    ServiceNames, event_ids, event_service_name, observer_service_name, state_service_name,
};
pub use subscriber::StateSubscriber;
pub use waiter::Waiter;
pub use wake_board::{Listening, WakeBoard, WakeWord};
pub use wire::{MAX_WIRE_BATCH, WireFault, content_hash, decode, encode, run_tag};

/// The iceoryx2 crate this transport is built on, for code that needs the raw API (the
/// latency benchmark's baseline) without its own dependency on it.
pub use iceoryx2;
