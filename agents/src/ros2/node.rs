//! A ROS 2 node as rmw_zenoh declares one on a Zenoh session: a liveliness token for
//! the node and one per publisher and subscription (so `ros2 node list` and `ros2
//! topic list` show it), data on `<domain>/<topic>/<type>/<hash>`, and the attachment
//! (sequence number, source timestamp, GID) on every sample, without which
//! rmw_zenoh's subscribers drop it. In `zenoh-bridge-ros2dds`'s style
//! ([`KeyStyle::Ros2Dds`]) the data is on the topic's name alone, with no tokens,
//! and samples need no attachment (ours still carry one, which the bridge ignores).

use crate::AgentError;
use formation_runtime::plant::KeyStyle;
use formation_runtime::ros2::keys::{self, NodeInfo, QosProfile, TopicInfo};
use formation_runtime::ros2::{Attachment, Message};
use formation_runtime::transport::monotonic_ns;
use std::marker::PhantomData;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use zenoh::Wait as _;
use zenoh::liveliness::LivelinessToken;

/// The QoS a node of this project asks for: what `rclcpp::QoS(10)` asks for
/// (reliable, volatile, keep last 10), as most robots' `cmd_vel` and `odom` use.
pub const QOS: QosProfile = QosProfile::keep_last(10);

/// A ROS 2 node on a Zenoh session.
pub struct Ros2Node {
    session: zenoh::Session,
    info: NodeInfo,
    zid: String,
    /// Entity ids, from 1 (the node's is 0), as rmw_zenoh counts them per context.
    next_id: AtomicUsize,
    style: KeyStyle,
    _token: Option<LivelinessToken>,
}

/// The node's publisher of messages `M` on one topic.
pub struct Ros2Publisher<M: Message> {
    publisher: zenoh::pubsub::Publisher<'static>,
    gid: [u8; 16],
    sequence: Mutex<i64>,
    topic: String,
    _token: Option<LivelinessToken>,
    _message: PhantomData<fn(M)>,
}

/// The node's subscription to one topic (declared while it is held).
pub struct Ros2Subscription {
    _subscriber: zenoh::pubsub::Subscriber<()>,
    _token: Option<LivelinessToken>,
}

/// One sample that reached a subscription.
#[derive(Debug, Clone, PartialEq)]
pub enum Received<M> {
    /// A message with its attachment, received at `received_ns` (CLOCK_MONOTONIC).
    Message {
        msg: M,
        attachment: Attachment,
        received_ns: u64,
    },
    /// A sample of the right type that could not be read (its payload or its
    /// attachment): never applied.
    Malformed(String),
    /// A sample of another type on the topic (its DDS type name).
    WrongType(String),
}

impl<M> Received<M> {
    /// The same sample with its message read as something else (a twist of the group).
    pub fn map<T>(self, f: impl FnOnce(&M) -> T) -> Received<T> {
        match self {
            Received::Message {
                msg,
                attachment,
                received_ns,
            } => Received::Message {
                msg: f(&msg),
                attachment,
                received_ns,
            },
            Received::Malformed(why) => Received::Malformed(why),
            Received::WrongType(t) => Received::WrongType(t),
        }
    }
}

/// A ROS 2 node name from any id: every character outside `A-Z a-z 0-9 _` becomes
/// `_`, and a leading digit gets a `_` before it.
pub fn node_name(id: &str) -> String {
    let mut name: String = id
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    if name.is_empty() || name.starts_with(|c: char| c.is_ascii_digit()) {
        name.insert(0, '_');
    }
    name
}

/// 16 bytes from a key: two FNV-1a hashes of it (rmw_zenoh takes XXH3-128 of the
/// entity's token; receivers take any 16 bytes).
fn gid_of(key: &str) -> [u8; 16] {
    let fnv = |seed: u64| {
        key.bytes().fold(seed, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
        })
    };
    let mut gid = [0u8; 16];
    gid[..8].copy_from_slice(&fnv(0xcbf2_9ce4_8422_2325).to_le_bytes());
    gid[8..].copy_from_slice(&fnv(0x6c62_272e_07bb_0142).to_le_bytes());
    gid
}

/// Nanoseconds since the Unix epoch (CLOCK_REALTIME), as rmw_zenoh stamps samples.
pub fn realtime_ns() -> i64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as i64)
}

fn zenoh_error(what: String) -> impl FnOnce(zenoh::Error) -> AgentError {
    move |source| AgentError::Zenoh { what, source }
}

impl Ros2Node {
    /// Declares node `name` in `namespace` of domain `domain` on `session`, naming
    /// its topics in `style`.
    pub fn declare(
        session: &zenoh::Session,
        domain: u32,
        namespace: &str,
        name: &str,
        style: KeyStyle,
    ) -> Result<Ros2Node, AgentError> {
        let info = NodeInfo {
            domain_id: domain as usize,
            namespace: namespace.to_string(),
            name: name.to_string(),
            enclave: "/".into(),
        };
        let zid = session.zid().to_string();
        let key = keys::node_token(&zid, 0, &info).ok_or_else(|| {
            AgentError::NetworkSetup(format!("ROS 2 node {namespace} {name}: not a node name"))
        })?;
        let token = match style {
            KeyStyle::RmwZenoh => Some(
                session
                    .liveliness()
                    .declare_token(key.clone())
                    .wait()
                    .map_err(zenoh_error(format!("declaring the node token {key}")))?,
            ),
            KeyStyle::Ros2Dds => None,
        };
        Ok(Ros2Node {
            session: session.clone(),
            info,
            zid,
            next_id: AtomicUsize::new(1),
            style,
            _token: token,
        })
    }

    /// The data key of `topic` for messages `M` (`hash`: the type hash, or `*`).
    fn data_key<M: Message>(&self, topic: &str, hash: &str) -> String {
        match self.style {
            KeyStyle::RmwZenoh => {
                keys::topic_keyexpr(self.info.domain_id, topic, M::DDS_NAME, hash)
            }
            KeyStyle::Ros2Dds => topic.trim_matches('/').to_string(),
        }
    }

    fn token(
        &self,
        key: Option<String>,
        topic: &str,
    ) -> Result<Option<LivelinessToken>, AgentError> {
        if self.style == KeyStyle::Ros2Dds {
            return Ok(None);
        }
        let key = key.ok_or_else(|| {
            AgentError::NetworkSetup(format!("ROS 2 topic {topic}: no liveliness token for it"))
        })?;
        self.session
            .liveliness()
            .declare_token(key.clone())
            .wait()
            .map(Some)
            .map_err(zenoh_error(format!("declaring the token {key}")))
    }

    /// A publisher of `M` on `topic` (fully qualified).
    pub fn publisher<M: Message>(&self, topic: &str) -> Result<Ros2Publisher<M>, AgentError> {
        let id = self.next_id.fetch_add(1, Ordering::Relaxed);
        let info = TopicInfo::of::<M>(topic, QOS);
        let token_key = keys::publisher_token(&self.zid, 0, id, &self.info, &info);
        let gid = gid_of(token_key.as_deref().unwrap_or(topic));
        let token = self.token(token_key, topic)?;
        let key = self.data_key::<M>(topic, M::TYPE_HASH);
        // Declared, the key travels as a number after its first sample and the
        // receiving sessions route it from a cache; undeclared, every sample's key is
        // matched against every subscription again (at 64 robots, most of a session's
        // CPU went there).
        let declared = self
            .session
            .declare_keyexpr(key.clone())
            .wait()
            .map_err(zenoh_error(format!("declaring {key}")))?;
        let publisher = self
            .session
            .declare_publisher(declared)
            .congestion_control(zenoh::qos::CongestionControl::Drop)
            .wait()
            .map_err(zenoh_error(format!("publishing on {key}")))?;
        Ok(Ros2Publisher {
            publisher,
            gid,
            sequence: Mutex::new(0),
            topic: topic.to_string(),
            _token: token,
            _message: PhantomData,
        })
    }

    /// A subscription to `M` on `topic` (fully qualified): `on` gets every sample of
    /// the topic, of any type hash (rmw_zenoh subscribes with `*` there), and every
    /// sample of another type on the topic as [`Received::WrongType`].
    pub fn subscribe<M: Message + Send + 'static>(
        &self,
        topic: &str,
        on: impl Fn(Received<M>) + Send + Sync + 'static,
    ) -> Result<Ros2Subscription, AgentError> {
        let id = self.next_id.fetch_add(1, Ordering::Relaxed);
        let info = TopicInfo::of::<M>(topic, QOS);
        let token_key = keys::subscription_token(&self.zid, 0, id, &self.info, &info);
        let token = self.token(token_key, topic)?;
        // rmw_zenoh: any type and hash, so that another type on the topic is told.
        let (key, style) = match self.style {
            KeyStyle::RmwZenoh => (
                keys::topic_keyexpr(self.info.domain_id, topic, "*", "*"),
                KeyStyle::RmwZenoh,
            ),
            KeyStyle::Ros2Dds => (self.data_key::<M>(topic, ""), KeyStyle::Ros2Dds),
        };
        let subscriber = self
            .session
            .declare_subscriber(key.clone())
            .callback(move |sample| on(classify::<M>(&sample, style)))
            .wait()
            .map_err(zenoh_error(format!("subscribing to {key}")))?;
        Ok(Ros2Subscription {
            _subscriber: subscriber,
            _token: token,
        })
    }
}

/// What a sample of a subscription is.
fn classify<M: Message>(sample: &zenoh::sample::Sample, style: KeyStyle) -> Received<M> {
    let received_ns = monotonic_ns();
    if style == KeyStyle::RmwZenoh {
        // `<domain>/<topic...>/<type>/<hash>`: the type is the last chunk but one.
        let type_name = sample.key_expr().as_str().rsplit('/').nth(1).unwrap_or("");
        if type_name != M::DDS_NAME {
            return Received::WrongType(type_name.to_string());
        }
    }
    let attachment = match (sample.attachment().map(|a| a.to_bytes()), style) {
        (Some(bytes), _) => match Attachment::decode(&bytes) {
            Ok(a) => a,
            Err(e) if style == KeyStyle::RmwZenoh => {
                return Received::Malformed(format!("its attachment: {e}"));
            }
            // The bridge's samples carry none; a stray one is not the robot's fault.
            Err(_) => Attachment::unstamped(),
        },
        (None, KeyStyle::RmwZenoh) => {
            return Received::Malformed("a sample without rmw_zenoh's attachment".into());
        }
        (None, KeyStyle::Ros2Dds) => Attachment::unstamped(),
    };
    match M::from_cdr(&sample.payload().to_bytes()) {
        Ok(msg) => Received::Message {
            msg,
            attachment,
            received_ns,
        },
        Err(e) => Received::Malformed(format!("its CDR payload: {e}")),
    }
}

impl<M: Message> Ros2Publisher<M> {
    /// Publishes `msg` with the next sequence number, stamped now.
    pub fn put(&self, msg: &M) -> Result<(), AgentError> {
        self.put_stamped(msg, realtime_ns())
    }

    /// Publishes `msg` with the next sequence number and `source_timestamp`
    /// (CLOCK_REALTIME ns) in its attachment: when what it carries was made.
    pub fn put_stamped(&self, msg: &M, source_timestamp: i64) -> Result<(), AgentError> {
        let sequence_number = {
            let mut s = self.sequence.lock().unwrap_or_else(|e| e.into_inner());
            *s += 1;
            *s
        };
        let attachment = Attachment {
            sequence_number,
            source_timestamp,
            source_gid: self.gid,
        };
        self.publisher
            .put(msg.to_cdr())
            .attachment(attachment.encode())
            .wait()
            .map_err(zenoh_error(format!("publishing on {}", self.topic)))
    }

    /// The topic it publishes on.
    pub fn topic(&self) -> &str {
        &self.topic
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn any_id_makes_a_node_name() {
        assert_eq!(node_name("v1"), "v1");
        assert_eq!(node_name("v-1.a"), "v_1_a");
        assert_eq!(node_name("1v"), "_1v");
        assert_eq!(node_name(""), "_");
    }

    #[test]
    fn a_gid_is_sixteen_bytes_that_differ_between_keys() {
        assert_ne!(gid_of("a"), gid_of("b"));
        assert_eq!(gid_of("a"), gid_of("a"));
    }
}
