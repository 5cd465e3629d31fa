//! Zenoh key expressions of rmw_zenoh_cpp: the data key of a topic and the
//! liveliness tokens of nodes, publishers and subscriptions.
//!
//! Mirrors `rmw_zenoh_cpp/src/detail/liveliness_utils.cpp` (functions
//! `strip_slashes`, `TopicInfo::TopicInfo`, `qos_to_keyexpr`,
//! `Entity::Entity`, `Entity::make`, `mangle_name`, `subscription_token`) and
//! `rmw_zenoh_cpp/src/detail/qos.cpp` (`QoS::QoS`, `QoS::best_available_qos`).

use crate::cdr::Message;

/// Admin-space prefix of every liveliness token (`ADMIN_SPACE`).
pub const ADMIN_SPACE: &str = "@ros2_lv";

/// Copy of `s` without one leading and one trailing `/`
/// (mirrors `strip_slashes` in `liveliness_utils.cpp`).
fn strip_slashes(s: &str) -> &str {
    let s = s.strip_prefix('/').unwrap_or(s);
    s.strip_suffix('/').unwrap_or(s)
}

/// Data key of a topic: `<domain_id>/<topic without leading and trailing
/// '/'>/<DDS type name>/<RIHS01 hash>` (mirrors `TopicInfo::TopicInfo` in
/// `liveliness_utils.cpp`; the publisher declares it in `PublisherData::make`,
/// `rmw_publisher_data.cpp`, the subscriber in `SubscriptionData::init`,
/// `rmw_subscription_data.cpp`). `topic` is the fully qualified name.
pub fn topic_keyexpr(domain_id: usize, topic: &str, type_name: &str, type_hash: &str) -> String {
    format!(
        "{domain_id}/{}/{type_name}/{type_hash}",
        strip_slashes(topic)
    )
}

/// [`topic_keyexpr`] for a message type `M`.
pub fn data_keyexpr<M: Message>(domain_id: usize, topic: &str) -> String {
    topic_keyexpr(domain_id, topic, M::DDS_NAME, M::TYPE_HASH)
}

/// Key expression a context subscribes to for graph discovery:
/// `@ros2_lv/<domain_id>/**` (mirrors `subscription_token`).
pub fn graph_keyexpr(domain_id: usize) -> String {
    format!("{ADMIN_SPACE}/{domain_id}/**")
}

/// Replace each `/` with `%` (mirrors `mangle_name`).
pub fn mangle_name(name: &str) -> String {
    name.replace('/', "%")
}

/// Reliability policy, values of `rmw_qos_reliability_policy_e` (rmw/types.h).
#[allow(missing_docs)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[rustfmt::skip]
pub enum Reliability { SystemDefault = 0, Reliable = 1, BestEffort = 2, Unknown = 3, BestAvailable = 4 }

/// Durability policy, values of `rmw_qos_durability_policy_e`.
#[allow(missing_docs)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[rustfmt::skip]
pub enum Durability { SystemDefault = 0, TransientLocal = 1, Volatile = 2, Unknown = 3, BestAvailable = 4 }

/// History policy, values of `rmw_qos_history_policy_e`.
#[allow(missing_docs)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[rustfmt::skip]
pub enum History { SystemDefault = 0, KeepLast = 1, KeepAll = 2, Unknown = 3 }

/// Liveliness policy, values of `rmw_qos_liveliness_policy_e` (the
/// deprecated `MANUAL_BY_NODE = 2` is left out).
#[allow(missing_docs)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[rustfmt::skip]
pub enum Liveliness { SystemDefault = 0, Automatic = 1, ManualByTopic = 3, Unknown = 4, BestAvailable = 5 }

/// `rmw_time_t`: seconds and nanoseconds, both `uint64_t`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RmwTime {
    /// Seconds.
    pub sec: u64,
    /// Nanoseconds.
    pub nsec: u64,
}

/// `RMW_DURATION_INFINITE`.
pub const DURATION_INFINITE: RmwTime = RmwTime {
    sec: 9_223_372_036,
    nsec: 854_775_807,
};
/// `RMW_DURATION_UNSPECIFIED` (also `RMW_QOS_*_DEFAULT` for the durations).
pub const DURATION_UNSPECIFIED: RmwTime = RmwTime { sec: 0, nsec: 0 };

/// `rmw_qos_profile_t`, the fields that rmw_zenoh encodes.
#[allow(missing_docs)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct QosProfile {
    pub history: History,
    pub depth: usize,
    pub reliability: Reliability,
    pub durability: Durability,
    pub deadline: RmwTime,
    pub lifespan: RmwTime,
    pub liveliness: Liveliness,
    pub liveliness_lease_duration: RmwTime,
}

impl QosProfile {
    /// rmw_zenoh's default profile (`QoS::QoS` in `qos.cpp`): keep last 42,
    /// reliable, volatile, infinite durations, automatic liveliness.
    ///
    /// Volatile is the Jazzy default since rmw_zenoh 0.2.3 ("Switch default
    /// durability to volatile", #530); 0.2.0 to 0.2.2 used transient local,
    /// which changes the token of every entity whose durability differs.
    pub const RMW_ZENOH_DEFAULT: Self = Self {
        history: History::KeepLast,
        depth: 42,
        reliability: Reliability::Reliable,
        durability: Durability::Volatile,
        deadline: DURATION_INFINITE,
        lifespan: DURATION_INFINITE,
        liveliness: Liveliness::Automatic,
        liveliness_lease_duration: DURATION_INFINITE,
    };

    /// What `rclcpp::QoS(depth)` asks for (`rmw_qos_profile_default` with
    /// `depth`): keep last, reliable, volatile, unspecified durations,
    /// system-default liveliness.
    pub const fn keep_last(depth: usize) -> Self {
        Self {
            history: History::KeepLast,
            depth,
            reliability: Reliability::Reliable,
            durability: Durability::Volatile,
            deadline: DURATION_UNSPECIFIED,
            lifespan: DURATION_UNSPECIFIED,
            liveliness: Liveliness::SystemDefault,
            liveliness_lease_duration: DURATION_UNSPECIFIED,
        }
    }

    /// The profile rmw_zenoh actually uses for a requested one (mirrors
    /// `QoS::best_available_qos`): `None` if any policy is `Unknown`
    /// (`RMW_RET_UNSUPPORTED`). `BestAvailable` policies pass through
    /// unchanged, as they do in the source.
    pub fn best_available(mut self) -> Option<Self> {
        let d = Self::RMW_ZENOH_DEFAULT;
        if self.history == History::Unknown
            || self.reliability == Reliability::Unknown
            || self.durability == Durability::Unknown
            || self.liveliness == Liveliness::Unknown
        {
            return None;
        }
        if self.history == History::SystemDefault {
            self.history = d.history;
        }
        if self.depth == 0 {
            self.depth = d.depth;
        }
        if self.reliability == Reliability::SystemDefault {
            self.reliability = d.reliability;
        }
        if self.durability == Durability::SystemDefault {
            self.durability = d.durability;
        }
        for t in [
            &mut self.deadline,
            &mut self.lifespan,
            &mut self.liveliness_lease_duration,
        ] {
            if *t == DURATION_UNSPECIFIED {
                *t = DURATION_INFINITE;
            }
        }
        if self.liveliness == Liveliness::SystemDefault {
            self.liveliness = d.liveliness;
        }
        Some(self)
    }

    /// Compact QoS string of a liveliness token (mirrors `qos_to_keyexpr`):
    /// `rel:dur:hist,depth:dl_s,dl_ns:ls_s,ls_ns:lv,lease_s,lease_ns`, each
    /// value left empty when it equals [`Self::RMW_ZENOH_DEFAULT`].
    pub fn to_keyexpr(&self) -> String {
        let d = Self::RMW_ZENOH_DEFAULT;
        let f = |differs: bool, v: u64| {
            if differs {
                v.to_string()
            } else {
                String::new()
            }
        };
        let (dl, ls, lease) = (self.deadline, self.lifespan, self.liveliness_lease_duration);
        format!(
            "{}:{}:{},{}:{},{}:{},{}:{},{},{}",
            f(self.reliability != d.reliability, self.reliability as u64),
            f(self.durability != d.durability, self.durability as u64),
            f(self.history != d.history, self.history as u64),
            f(self.depth != d.depth, self.depth as u64),
            f(dl.sec != d.deadline.sec, dl.sec),
            f(dl.nsec != d.deadline.nsec, dl.nsec),
            f(ls.sec != d.lifespan.sec, ls.sec),
            f(ls.nsec != d.lifespan.nsec, ls.nsec),
            f(self.liveliness != d.liveliness, self.liveliness as u64),
            f(lease.sec != d.liveliness_lease_duration.sec, lease.sec),
            f(lease.nsec != d.liveliness_lease_duration.nsec, lease.nsec),
        )
    }
}

/// Entity kind of a liveliness token (`entity_to_str`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EntityKind {
    /// `NN`.
    Node,
    /// `MP`.
    Publisher,
    /// `MS`.
    Subscription,
    /// `SS`.
    Service,
    /// `SC`.
    Client,
}

impl EntityKind {
    /// The two-letter code.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Node => "NN",
            Self::Publisher => "MP",
            Self::Subscription => "MS",
            Self::Service => "SS",
            Self::Client => "SC",
        }
    }
}

/// `liveliness::NodeInfo`. rcl passes `/` for an empty namespace and for the
/// default enclave.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NodeInfo {
    /// `ROS_DOMAIN_ID`.
    pub domain_id: usize,
    /// Namespace, e.g. `/` or `/robot1`.
    pub namespace: String,
    /// Node name.
    pub name: String,
    /// SROS enclave, `/` by default.
    pub enclave: String,
}

/// `liveliness::TopicInfo` without the domain (which comes from [`NodeInfo`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TopicInfo {
    /// Fully qualified topic name, e.g. `/v1/cmd_vel`.
    pub name: String,
    /// DDS type name.
    pub type_name: String,
    /// RIHS01 hash string.
    pub type_hash: String,
    /// QoS profile as recorded in the token.
    pub qos: QosProfile,
}

impl TopicInfo {
    /// Topic info for message type `M` with the given QoS.
    pub fn of<M: Message>(name: &str, qos: QosProfile) -> Self {
        Self {
            name: name.to_owned(),
            type_name: M::DDS_NAME.to_owned(),
            type_hash: M::TYPE_HASH.to_owned(),
            qos,
        }
    }
}

/// Liveliness key expression of an entity (mirrors the `Entity::Entity`
/// constructor, with the argument checks of `Entity::make`, which returns
/// `nullptr` where this returns `None`):
///
/// `@ros2_lv/<domain>/<zid>/<nid>/<id>/<kind>/<enclave>/<namespace>/<node name>`
/// then, for non-node entities, `/<topic>/<type>/<hash>/<qos>`, with `/` in
/// enclave, namespace, names, type and hash replaced by `%`. Like the source,
/// it stops before the first empty component. `zid` is the session id as
/// `zenoh::Id::to_string()` prints it; `nid` and `id` are decimal counters.
pub fn liveliness_keyexpr(
    zid: &str,
    nid: &str,
    id: &str,
    kind: EntityKind,
    node: &NodeInfo,
    topic: Option<&TopicInfo>,
) -> Option<String> {
    if id.is_empty() || node.namespace.is_empty() || node.name.is_empty() {
        return None;
    }
    if kind != EntityKind::Node && topic.is_none() {
        return None;
    }
    let mut parts: [String; 13] = Default::default();
    parts[0] = ADMIN_SPACE.to_owned();
    parts[1] = node.domain_id.to_string();
    parts[2] = zid.to_owned();
    parts[3] = nid.to_owned();
    parts[4] = id.to_owned();
    parts[5] = kind.as_str().to_owned();
    parts[6] = mangle_name(&node.enclave);
    parts[7] = mangle_name(&node.namespace);
    parts[8] = mangle_name(&node.name);
    if let Some(t) = topic {
        parts[9] = mangle_name(&t.name);
        parts[10] = mangle_name(&t.type_name);
        parts[11] = mangle_name(&t.type_hash);
        parts[12] = t.qos.to_keyexpr();
    }
    let mut out = String::new();
    for i in 0..parts.len() {
        out.push_str(&parts[i]);
        if i + 1 == parts.len() || parts[i + 1].is_empty() {
            break;
        }
        out.push('/');
    }
    Some(out)
}

/// Token of a node: `nid` and `id` are both the node's id (mirrors
/// `NodeData::make` in `rmw_zenoh_cpp/src/detail/rmw_node_data.cpp`).
pub fn node_token(zid: &str, node_id: usize, node: &NodeInfo) -> Option<String> {
    let id = node_id.to_string();
    liveliness_keyexpr(zid, &id, &id, EntityKind::Node, node, None)
}

/// Token of a publisher (mirrors `PublisherData::make` in
/// `rmw_publisher_data.cpp`): the requested QoS in `topic` is first adapted
/// with [`QosProfile::best_available`].
pub fn publisher_token(
    zid: &str,
    node_id: usize,
    publisher_id: usize,
    node: &NodeInfo,
    topic: &TopicInfo,
) -> Option<String> {
    endpoint_token(
        zid,
        node_id,
        publisher_id,
        EntityKind::Publisher,
        node,
        topic,
    )
}

/// Token of a subscription (mirrors `SubscriptionData::make` in
/// `rmw_subscription_data.cpp`), QoS adapted as for [`publisher_token`].
pub fn subscription_token(
    zid: &str,
    node_id: usize,
    subscription_id: usize,
    node: &NodeInfo,
    topic: &TopicInfo,
) -> Option<String> {
    endpoint_token(
        zid,
        node_id,
        subscription_id,
        EntityKind::Subscription,
        node,
        topic,
    )
}

fn endpoint_token(
    zid: &str,
    node_id: usize,
    id: usize,
    kind: EntityKind,
    node: &NodeInfo,
    topic: &TopicInfo,
) -> Option<String> {
    let adapted = TopicInfo {
        qos: topic.qos.best_available()?,
        ..topic.clone()
    };
    liveliness_keyexpr(
        zid,
        &node_id.to_string(),
        &id.to_string(),
        kind,
        node,
        Some(&adapted),
    )
}
