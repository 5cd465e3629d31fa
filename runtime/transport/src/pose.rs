//! A robot's measured poses, from the process that speaks to the robot (the host's
//! launcher, over ROS 2) to the robot's vehicle: `robot/<agent>/pose`, one state
//! sample per pose, the newest kept.
//!
//! The vehicle reads it at its step (it never waits on it: a pose that has not come
//! is a stale one), so the service has no event service and no history: a full queue
//! loses its oldest sample and the sender never waits.

use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::publish_subscribe;

use super::{StateSample, TransportError};

/// Name of the pose service of `agent`.
pub fn pose_service_name(agent: &str) -> String {
    format!("robot/{agent}/pose")
}

/// Samples queued for the vehicle (the oldest lost beyond).
const QUEUE: usize = 2;
/// The sender and a restarted one before its predecessor is cleaned.
const PUBLISHERS: usize = 2;
/// The vehicle and a restarted one before its predecessor is cleaned.
const SUBSCRIBERS: usize = 2;

type PoseService<M, S> = publish_subscribe::PortFactory<S, M, ()>;

fn open<M: StateSample, S: Service>(
    node: &Node<S>,
    agent: &str,
) -> Result<(String, PoseService<M, S>), TransportError> {
    let name = pose_service_name(agent);
    let service = node
        .service_builder(&super::services::service_name(&name)?)
        .publish_subscribe::<M>()
        .max_publishers(PUBLISHERS)
        .max_subscribers(SUBSCRIBERS)
        .max_nodes(PUBLISHERS + SUBSCRIBERS)
        .subscriber_max_buffer_size(QUEUE)
        .subscriber_max_borrowed_samples(1)
        .history_size(0)
        .enable_safe_overflow(true)
        .open_or_create()
        .map_err(|e| TransportError::OpenService {
            service: name.clone(),
            source: e.into(),
        })?;
    Ok((name, service))
}

/// Sends `agent`'s robot's poses. `S`: `ipc_threadsafe::Service` for a sender that
/// sends from the network's receive callbacks.
#[derive(Debug)]
pub struct PoseOutlet<M: StateSample, S: Service> {
    name: String,
    // The port before its service: fields drop in declaration order.
    publisher: Publisher<S, M, ()>,
    _service: PoseService<M, S>,
}

impl<M: StateSample, S: Service> PoseOutlet<M, S> {
    pub fn create(node: &Node<S>, agent: &str) -> Result<Self, TransportError> {
        let (name, service) = open::<M, S>(node, agent)?;
        let publisher = service
            .publisher_builder()
            .max_loaned_samples(1)
            .create()
            .map_err(|e| TransportError::CreatePublisher {
                service: name.clone(),
                source: e,
            })?;
        Ok(PoseOutlet {
            name,
            publisher,
            _service: service,
        })
    }

    /// Sends `pose` as it is (its stamps are the sender's business).
    pub fn send(&self, pose: M) -> Result<(), TransportError> {
        let sample = self
            .publisher
            .loan_uninit()
            .map_err(|e| TransportError::Loan {
                service: self.name.clone(),
                source: e,
            })?;
        sample
            .write_payload(pose)
            .send()
            .map_err(|e| TransportError::Send {
                service: self.name.clone(),
                source: e,
            })?;
        Ok(())
    }
}

/// Reads `agent`'s robot's poses.
#[derive(Debug)]
pub struct PoseInlet<M: StateSample> {
    name: String,
    subscriber: Subscriber<ipc::Service, M, ()>,
    _service: PoseService<M, ipc::Service>,
}

impl<M: StateSample> PoseInlet<M> {
    pub fn open(node: &Node<ipc::Service>, agent: &str) -> Result<Self, TransportError> {
        let (name, service) = open::<M, ipc::Service>(node, agent)?;
        let subscriber = service
            .subscriber_builder()
            .buffer_size(QUEUE)
            .create()
            .map_err(|e| TransportError::CreateSubscriber {
                service: name.clone(),
                source: e,
            })?;
        Ok(PoseInlet {
            name,
            subscriber,
            _service: service,
        })
    }

    /// The newest pose queued (the older ones consumed), if any came since the last call.
    pub fn newest(&self) -> Result<Option<M>, TransportError> {
        let mut newest = None;
        loop {
            let sample = self
                .subscriber
                .receive()
                .map_err(|e| TransportError::Receive {
                    service: self.name.clone(),
                    source: e,
                })?;
            match sample {
                Some(s) => newest = Some(*s.payload()),
                None => return Ok(newest),
            }
        }
    }
}
