//! Round trips, robustness, rosbags byte-for-byte comparison, key
//! expressions and attachments.

use std::path::Path;
use std::process::Command;

use formation_ros2::keys::{self, Durability, NodeInfo, QosProfile, Reliability, TopicInfo};
use formation_ros2::*;

/// Decodes a payload and compares it with a sample value.
type Matcher = Box<dyn Fn(&[u8]) -> Result<bool, CdrError>>;

/// One sample value of one message type, type-erased.
struct Case {
    name: &'static str,
    hash: &'static str,
    bytes: Vec<u8>,
    /// Decode and compare with the sample value.
    matches: Matcher,
}

fn case<M: Message + PartialEq + 'static>(value: M) -> Case {
    Case {
        name: M::ROS_NAME,
        hash: M::TYPE_HASH,
        bytes: value.to_cdr(),
        matches: Box::new(move |b| M::from_cdr(b).map(|d| d == value)),
    }
}

fn a_pose() -> Pose {
    Pose {
        position: Point {
            x: 1.0,
            y: 2.0,
            z: 3.0,
        },
        orientation: Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        },
    }
}

fn a_twist() -> Twist {
    Twist {
        linear: Vector3 {
            x: 0.5,
            y: 0.0,
            z: 0.0,
        },
        angular: Vector3 {
            x: 0.0,
            y: 0.0,
            z: -0.25,
        },
    }
}

fn a_pwc() -> PoseWithCovariance {
    PoseWithCovariance {
        pose: a_pose(),
        covariance: std::array::from_fn(|i| i as f64 * 0.5 - 3.0),
    }
}

fn a_twc() -> TwistWithCovariance {
    TwistWithCovariance {
        twist: a_twist(),
        covariance: std::array::from_fn(|i| (i * i) as f64),
    }
}

fn header(sec: i32, nanosec: u32, frame_id: &str) -> Header {
    Header {
        stamp: Time { sec, nanosec },
        frame_id: frame_id.into(),
    }
}

/// Keep in sync with `samples()` in tests/check_with_rosbags.py.
fn samples() -> Vec<Case> {
    vec![
        case(Time {
            sec: -5,
            nanosec: 3_000_000_000,
        }),
        case(header(1_700_000_000, 123_456_789, "caméra_1")),
        case(Vector3 {
            x: 1.5,
            y: -2.25,
            z: 1e-9,
        }),
        case(Point {
            x: 0.1,
            y: 0.2,
            z: 0.3,
        }),
        case(Quaternion {
            x: 0.0,
            y: 0.0,
            z: std::f64::consts::FRAC_1_SQRT_2,
            w: std::f64::consts::FRAC_1_SQRT_2,
        }),
        case(a_pose()),
        case(a_twist()),
        case(TwistStamped {
            header: header(10, 20, "odom"),
            twist: a_twist(),
        }),
        case(PoseStamped {
            header: header(-1, 999_999_999, ""),
            pose: a_pose(),
        }),
        case(a_pwc()),
        case(a_twc()),
        case(Odometry {
            header: header(42, 7, "odom"),
            child_frame_id: "base_footprint".into(),
            pose: a_pwc(),
            twist: a_twc(),
        }),
    ]
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

fn unhex(s: &str) -> Vec<u8> {
    (0..s.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&s[i..i + 2], 16).unwrap())
        .collect()
}

/// xorshift64*: deterministic pseudo-random numbers without a dependency.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

#[test]
fn round_trip_every_type() {
    for c in samples() {
        assert_eq!(&c.bytes[..4], &[0, 1, 0, 0], "{}", c.name);
        assert_eq!((c.matches)(&c.bytes), Ok(true), "{}", c.name);
    }
    assert_eq!(
        Odometry::from_cdr(&Odometry::default().to_cdr()),
        Ok(Odometry::default())
    );
    assert_eq!(Quaternion::default().w, 1.0);
}

#[test]
fn type_names() {
    assert_eq!(Twist::DDS_NAME, "geometry_msgs::msg::dds_::Twist_");
    assert_eq!(Odometry::DDS_NAME, "nav_msgs::msg::dds_::Odometry_");
    assert_eq!(Time::DDS_NAME, "builtin_interfaces::msg::dds_::Time_");
    assert_eq!(Header::ROS_NAME, "std_msgs/msg/Header");
}

/// Hashes asked for explicitly, written out once more so a typo in
/// src/msgs.rs shows up here too (values from rosbags 0.11.9, ROS2_JAZZY).
#[test]
fn jazzy_hash_constants() {
    let h = "RIHS01_9c45bf16fe0983d80e3cfe750d6835843d265a9a6c46bd2e609fcddde6fb8d2a";
    assert_eq!(Twist::TYPE_HASH, h);
    let h = "RIHS01_5f0fcd4f81d5d06ad9b4c4c63e3ea51b82d6ae4d0558f1d475229b1121db6f64";
    assert_eq!(TwistStamped::TYPE_HASH, h);
    let h = "RIHS01_3cc97dc7fb7502f8714462c526d369e35b603cfc34d946e3f2eda2766dfec6e0";
    assert_eq!(Odometry::TYPE_HASH, h);
    let h = "RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8";
    assert_eq!(PoseStamped::TYPE_HASH, h);
}

/// Bytes recorded from rosbags 0.11.9 (`serialize_cdr`), so that alignment
/// after an odd-length string is checked even without the venv.
#[test]
fn twist_stamped_known_bytes() {
    let expected = concat!(
        "00010000",
        "0a000000",
        "14000000",
        "05000000",
        "6f646f6d00",
        "00000000000000",
        "000000000000e03f",
        "0000000000000000",
        "0000000000000000",
        "0000000000000000",
        "0000000000000000",
        "000000000000d0bf",
    );
    let msg = TwistStamped {
        header: header(10, 20, "odom"),
        twist: a_twist(),
    };
    assert_eq!(hex(&msg.to_cdr()), expected);
}

/// The interpreter with rosbags: `FORMATION_PYTHON`, else the repository's
/// `target/python/bin/python` (where `.ci/run` installs tests/requirements.txt). Without
/// one the test says so and passes, unless `FORMATION_REQUIRE_PYTHON=1` (CI).
fn python_with_rosbags() -> Option<std::path::PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let required = std::env::var_os("FORMATION_REQUIRE_PYTHON").is_some_and(|v| v == "1");
    let candidate = std::env::var_os("FORMATION_PYTHON")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| root.join("../../target/python/bin/python"));
    let found = Command::new(&candidate)
        .args(["-c", "import rosbags"])
        .output()
        .is_ok_and(|o| o.status.success());
    if found {
        return Some(candidate);
    }
    let why = format!("{} cannot import rosbags", candidate.display());
    assert!(!required, "FORMATION_REQUIRE_PYTHON=1 but {why}");
    eprintln!("skipped: {why}");
    None
}

#[test]
fn matches_rosbags() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let Some(python) = python_with_rosbags() else {
        return;
    };
    let cases = samples();
    let out = Command::new(python)
        .arg(root.join("tests/check_with_rosbags.py"))
        .args(cases.iter().map(|c| format!("{}={}", c.name, c.hash)))
        .output()
        .expect("run check_with_rosbags.py");
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert!(
        out.status.success(),
        "{}\n{stdout}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut checked = 0;
    for line in stdout.lines() {
        let mut it = line.split(' ');
        if let (Some("SER"), Some(name), Some(bytes)) = (it.next(), it.next(), it.next()) {
            let c = cases.iter().find(|c| c.name == name).expect(name);
            assert_eq!(hex(&c.bytes), bytes, "{name}: Rust vs rosbags bytes");
            assert_eq!(
                (c.matches)(&unhex(bytes)),
                Ok(true),
                "{name}: decoding rosbags bytes"
            );
            checked += 1;
        }
    }
    assert_eq!(checked, cases.len());
}

#[test]
fn decoders_never_panic() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for c in samples() {
        for n in 0..c.bytes.len() {
            assert!(
                (c.matches)(&c.bytes[..n]).is_err(),
                "{}: prefix {n} accepted",
                c.name
            );
        }
        for _ in 0..3000 {
            let mut b = c.bytes.clone();
            for _ in 0..=rng.below(4) {
                let i = rng.below(b.len());
                match rng.below(4) {
                    0 => b[i] ^= 1 << rng.below(8),
                    1 => b[i] = rng.next() as u8,
                    2 => b.insert(i, rng.next() as u8),
                    _ => b.truncate(i.max(1)),
                }
            }
            let _ = (c.matches)(&b);
        }
        for _ in 0..300 {
            let junk: Vec<u8> = (0..rng.below(600)).map(|_| rng.next() as u8).collect();
            let _ = (c.matches)(&junk);
        }
    }
}

#[test]
fn typed_errors() {
    let full = a_twist().to_cdr();
    let err = Twist::from_cdr(&full[..full.len() - 3]).unwrap_err();
    assert_eq!(
        err,
        CdrError::Truncated {
            field: "angular.z".into(),
            offset: 44,
            needed: 8,
            available: 5
        }
    );
    assert_eq!(
        err.to_string(),
        "truncated at byte 44 reading `angular.z`: need 8 bytes, 5 left"
    );

    let odom = Odometry::default().to_cdr();
    let cut = 4 + 8 + 4 + 1 + 3 + 4 + 1 + 3 + 56 + 8 * 5 + 4;
    assert!(matches!(Odometry::from_cdr(&odom[..cut]),
        Err(CdrError::Truncated { field, .. }) if field == "pose.covariance[5]"));

    assert_eq!(
        Time::from_cdr(&[0, 1]),
        Err(CdrError::MissingHeader { len: 2 })
    );
    let be = [0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 2];
    assert_eq!(
        Time::from_cdr(&be),
        Err(CdrError::UnsupportedEncapsulation { id: [0, 0] })
    );

    let mut h = header(1, 2, "ab").to_cdr();
    *h.last_mut().unwrap() = b'c';
    assert_eq!(
        Header::from_cdr(&h),
        Err(CdrError::UnterminatedString {
            field: "frame_id".into(),
            offset: 12
        })
    );
    h[16] = 0xff;
    *h.last_mut().unwrap() = 0;
    assert!(matches!(
        Header::from_cdr(&h),
        Err(CdrError::InvalidUtf8 { .. })
    ));

    // A 4 GiB string length must fail cleanly, not allocate.
    let huge = [
        0, 1, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 0xff, 0xff, 0xff, 0xff, 0,
    ];
    assert!(matches!(
        Header::from_cdr(&huge),
        Err(CdrError::Truncated {
            needed: 0xffff_ffff,
            ..
        })
    ));

    let mut padded = Time::default().to_cdr();
    padded.extend([0; 3]);
    assert!(Time::from_cdr(&padded).is_ok());
    padded.push(0);
    assert_eq!(
        Time::from_cdr(&padded),
        Err(CdrError::TrailingBytes { count: 4 })
    );

    // Empty strings: rosbags and Fast-CDR write length 1 + NUL; length 0 is read as "".
    assert_eq!(
        hex(&header(0, 0, "").to_cdr()),
        "00010000000000000000000001000000".to_owned() + "00"
    );
    let zero_len = [0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0];
    assert_eq!(Header::from_cdr(&zero_len), Ok(Header::default()));
}

// ---------------------------------------------------------------------------
// Key expressions. Expected strings are written by hand from the rmw_zenoh
// source. Line numbers refer to the ros2/rmw_zenoh snapshot at commit
// bfc065f8c80cc3bc4d1963dc44ac5a472460903a (rolling, 2024-10-16), file
// rmw_zenoh_cpp/src/detail/liveliness_utils.cpp; the same functions are
// unchanged in the later zenoh-cpp version read from the code index at
// commit 3411fdec149fe0c932f24d4d79ef908eb81d7482 (except that the zid now
// comes from zenoh::Id::to_string(), and qos.cpp's default durability).
// ---------------------------------------------------------------------------

const ZID: &str = "aac3178e146ba6f1fc6e6a4085e77f21";
const STRING_HASH: &str = "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18";

fn node(domain_id: usize, namespace: &str, name: &str) -> NodeInfo {
    NodeInfo {
        domain_id,
        namespace: namespace.into(),
        name: name.into(),
        enclave: "/".into(),
    }
}

#[test]
fn data_keys() {
    // TopicInfo::TopicInfo, lines 74-92: domain + "/" + strip_slashes(name)
    // (lines 59-70) + "/" + type + "/" + hash.
    assert_eq!(
        keys::data_keyexpr::<Twist>(0, "/v1/cmd_vel"),
        "0/v1/cmd_vel/geometry_msgs::msg::dds_::Twist_/\
         RIHS01_9c45bf16fe0983d80e3cfe750d6835843d265a9a6c46bd2e609fcddde6fb8d2a"
    );
    assert_eq!(
        keys::data_keyexpr::<Odometry>(3, "/odom/"),
        format!(
            "3/odom/nav_msgs::msg::dds_::Odometry_/{}",
            Odometry::TYPE_HASH
        )
    );
    // Examples of docs/design.md (index commit 2feea92b2e42), "Topic and
    // Service name mapping to Zenoh key expressions".
    let chatter = keys::topic_keyexpr(
        0,
        "/robot1/chatter",
        "std_msgs::msg::dds_::String_",
        STRING_HASH,
    );
    assert_eq!(
        chatter,
        format!("0/robot1/chatter/std_msgs::msg::dds_::String_/{STRING_HASH}")
    );
    // subscription_token, line 388.
    assert_eq!(keys::graph_keyexpr(0), "@ros2_lv/0/**");
}

#[test]
fn qos_strings() {
    // qos_to_keyexpr, lines 237-297: rel ':' dur ':' hist ',' depth ':'
    // dl.sec ',' dl.nsec ':' ls.sec ',' ls.nsec ':' lv ',' lease.sec ',' lease.nsec,
    // each empty when equal to QoS::default_qos() (qos.cpp lines 18-33,
    // durability VOLATILE since Jazzy 0.2.3).
    let adapt = |q: QosProfile| q.best_available().unwrap().to_keyexpr();
    assert_eq!(QosProfile::RMW_ZENOH_DEFAULT.to_keyexpr(), "::,:,:,:,,");
    assert_eq!(adapt(QosProfile::keep_last(10)), "::,10:,:,:,,");
    assert_eq!(adapt(QosProfile::keep_last(0)), "::,:,:,:,,"); // depth 0 -> 42
    let sensor = QosProfile {
        reliability: Reliability::BestEffort,
        ..QosProfile::keep_last(5)
    };
    assert_eq!(adapt(sensor), "2::,5:,:,:,,");
    let latched = QosProfile {
        durability: Durability::TransientLocal,
        ..QosProfile::keep_last(1)
    };
    assert_eq!(adapt(latched), ":1:,1:,:,:,,");
    let deadline = QosProfile {
        deadline: keys::RmwTime {
            sec: 0,
            nsec: 100_000_000,
        },
        ..QosProfile::keep_last(10)
    };
    assert_eq!(adapt(deadline), "::,10:0,100000000:,:,,");
    let unknown = QosProfile {
        durability: Durability::Unknown,
        ..QosProfile::keep_last(1)
    };
    assert_eq!(unknown.best_available(), None);
}

#[test]
fn liveliness_tokens() {
    // Entity::Entity, lines 395-446: parts joined with '/' up to the last
    // non-empty one; enclave, namespace, node name, topic name, type and hash
    // go through mangle_name (line 656, '/' -> '%'). Node: NodeData::make
    // (rmw_node_data.cpp line 40) passes the node id as both nid and id.
    let teleop = node(0, "/v1", "teleop");
    assert_eq!(
        keys::node_token(ZID, 0, &teleop).unwrap(),
        "@ros2_lv/0/aac3178e146ba6f1fc6e6a4085e77f21/0/0/NN/%/%v1/teleop"
    );
    // Publisher: PublisherData::make (rmw_publisher_data.cpp lines 52, 81):
    // best_available_qos, then Entity::make with node id and publisher id.
    let cmd_vel = TopicInfo::of::<Twist>("/v1/cmd_vel", QosProfile::keep_last(10));
    assert_eq!(
        keys::publisher_token(ZID, 0, 3, &teleop, &cmd_vel).unwrap(),
        "@ros2_lv/0/aac3178e146ba6f1fc6e6a4085e77f21/0/3/MP/%/%v1/teleop/%v1%cmd_vel/\
         geometry_msgs::msg::dds_::Twist_/\
         RIHS01_9c45bf16fe0983d80e3cfe750d6835843d265a9a6c46bd2e609fcddde6fb8d2a/::,10:,:,:,,"
    );
    // Subscription: SubscriptionData::make (rmw_subscription_data.cpp lines 132, 162).
    let base = node(7, "/", "base");
    let sensor = QosProfile {
        reliability: Reliability::BestEffort,
        ..QosProfile::keep_last(5)
    };
    let odom = TopicInfo::of::<Odometry>("/odom", sensor);
    assert_eq!(
        keys::subscription_token(ZID, 2, 11, &base, &odom).unwrap(),
        "@ros2_lv/7/aac3178e146ba6f1fc6e6a4085e77f21/2/11/MS/%/%/base/%odom/\
         nav_msgs::msg::dds_::Odometry_/\
         RIHS01_3cc97dc7fb7502f8714462c526d369e35b603cfc34d946e3f2eda2766dfec6e0/2::,5:,:,:,,"
    );
    // The listener examples of docs/design.md (index commit 2feea92b2e42),
    // "Graph Cache", reproduced exactly.
    let listener = node(2, "/", "listener");
    assert_eq!(
        keys::node_token(ZID, 0, &listener).unwrap(),
        format!("@ros2_lv/2/{ZID}/0/0/NN/%/%/listener")
    );
    let chatter = TopicInfo {
        name: "/chatter".into(),
        type_name: "std_msgs::msg::dds_::String_".into(),
        type_hash: STRING_HASH.into(),
        qos: QosProfile::keep_last(10),
    };
    assert_eq!(
        keys::subscription_token(ZID, 0, 10, &listener, &chatter).unwrap(),
        format!(
            "@ros2_lv/2/{ZID}/0/10/MS/%/%/listener/%chatter/std_msgs::msg::dds_::String_/{STRING_HASH}/::,10:,:,:,,"
        )
    );
    // Entity::make, lines 459-491: empty id, namespace or name -> nullptr.
    assert_eq!(
        keys::liveliness_keyexpr(ZID, "0", "", keys::EntityKind::Node, &listener, None),
        None
    );
    assert_eq!(keys::node_token(ZID, 0, &node(0, "", "x")), None);
    assert_eq!(
        keys::liveliness_keyexpr(ZID, "0", "1", keys::EntityKind::Publisher, &listener, None),
        None
    );
}

// ---------------------------------------------------------------------------
// Attachments (AttachmentData::serialize_to_zbytes, attachment_helpers.cpp).
// ---------------------------------------------------------------------------

fn an_attachment() -> Attachment {
    Attachment {
        sequence_number: 1,
        source_timestamp: 1_700_000_000_123_456_789,
        source_gid: std::array::from_fn(|i| i as u8 + 0xa0),
    }
}

#[test]
fn attachment_layout() {
    let a = an_attachment();
    let bytes = a.encode();
    // 8 bytes LE int64, 8 bytes LE int64, LEB128 length 16, 16 bytes.
    let expected = "0100000000000000".to_owned()
        + "15cd853dfe9c9717"
        + "10"
        + "a0a1a2a3a4a5a6a7a8a9aaabacadaeaf";
    assert_eq!(hex(&bytes), expected);
    assert_eq!(bytes.len(), 33);
    assert_eq!(Attachment::decode(&bytes), Ok(a));
    let neg = Attachment {
        sequence_number: -1,
        source_timestamp: i64::MIN,
        ..a
    };
    assert_eq!(Attachment::decode(&neg.encode()), Ok(neg));
}

#[test]
fn attachment_keyed_layout() {
    let a = an_attachment();
    let bytes = a.encode_keyed();
    let expected = "0f".to_owned()
        + &hex(b"sequence_number")
        + "0100000000000000"
        + "10"
        + &hex(b"source_timestamp")
        + "15cd853dfe9c9717"
        + "0a"
        + &hex(b"source_gid")
        + "10"
        + "a0a1a2a3a4a5a6a7a8a9aaabacadaeaf";
    assert_eq!(hex(&bytes), expected);
    assert_eq!(Attachment::decode_keyed(&bytes), Ok(a));
    assert!(matches!(
        Attachment::decode_keyed(&a.encode()),
        Err(AttachmentError::WrongKey { .. })
    ));
}

#[test]
fn attachment_errors_and_fuzz() {
    let bytes = an_attachment().encode();
    for n in 0..bytes.len() {
        assert!(Attachment::decode(&bytes[..n]).is_err());
    }
    assert_eq!(
        Attachment::decode(&bytes[..16]),
        Err(AttachmentError::Truncated {
            field: "source_gid"
        })
    );
    let mut bad = bytes.clone();
    bad[16] = 15;
    assert_eq!(
        Attachment::decode(&bad),
        Err(AttachmentError::GidLength { len: 15 })
    );
    let mut overlong = bytes[..16].to_vec();
    overlong.extend([0xff; 11]);
    assert_eq!(
        Attachment::decode(&overlong),
        Err(AttachmentError::BadVarint {
            field: "source_gid"
        })
    );

    let keyed = an_attachment().encode_keyed();
    let mut rng = Rng(42);
    for _ in 0..5000 {
        let mut b = if rng.below(2) == 0 {
            bytes.clone()
        } else {
            keyed.clone()
        };
        let i = rng.below(b.len());
        b[i] = rng.next() as u8;
        b.truncate(rng.below(b.len() + 1));
        let _ = (Attachment::decode(&b), Attachment::decode_keyed(&b));
    }
}
