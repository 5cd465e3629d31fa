//! The message types, field for field as ROS 2 Jazzy defines them
//! (`builtin_interfaces`, `std_msgs`, `geometry_msgs`, `nav_msgs`).
//!
//! The RIHS01 hashes were computed with `rosbags` 0.11.9
//! (`get_typestore(Stores.ROS2_JAZZY).hash_rihs01(name)`), and
//! `tests/check_with_rosbags.py` re-checks every one of them, both against
//! that type store and against hashes computed from the `.msg` text.

use crate::cdr::{CdrError, CdrReader, CdrType, CdrWriter, Message};

macro_rules! ros_messages {
    ($($(#[$attr:meta])* $name:ident in $pkg:literal, $hash:literal { $($field:ident : $ty:ty),+ })+) => {$(
        $(#[$attr])*
        #[allow(missing_docs)] // fields are named and typed as in the .msg files
        #[derive(Debug, Clone, PartialEq)]
        pub struct $name {
            $(pub $field: $ty,)+
        }
        impl CdrType for $name {
            fn write(&self, w: &mut CdrWriter) {
                $(self.$field.write(w);)+
            }
            fn read(r: &mut CdrReader<'_>) -> Result<Self, CdrError> {
                Ok(Self { $($field: <$ty>::read(r).map_err(|e| e.at(stringify!($field)))?,)+ })
            }
        }
        impl Message for $name {
            const ROS_NAME: &'static str = concat!($pkg, "/msg/", stringify!($name));
            const DDS_NAME: &'static str = concat!($pkg, "::msg::dds_::", stringify!($name), "_");
            const TYPE_HASH: &'static str = $hash;
        }
    )+};
}

ros_messages! {
    /// `builtin_interfaces/msg/Time`: `int32 sec`, `uint32 nanosec`.
    #[derive(Default, Copy)]
    Time in "builtin_interfaces",
        "RIHS01_b106235e25a4c5ed35098aa0a61a3ee9c9b18d197f398b0e4206cea9acf9c197"
        { sec: i32, nanosec: u32 }
    /// `std_msgs/msg/Header`.
    #[derive(Default)]
    Header in "std_msgs",
        "RIHS01_f49fb3ae2cf070f793645ff749683ac6b06203e41c891e17701b1cb597ce6a01"
        { stamp: Time, frame_id: String }
    /// `geometry_msgs/msg/Vector3`.
    #[derive(Default, Copy)]
    Vector3 in "geometry_msgs",
        "RIHS01_cc12fe83e4c02719f1ce8070bfd14aecd40f75a96696a67a2a1f37f7dbb0765d"
        { x: f64, y: f64, z: f64 }
    /// `geometry_msgs/msg/Point`.
    #[derive(Default, Copy)]
    Point in "geometry_msgs",
        "RIHS01_6963084842a9b04494d6b2941d11444708d892da2f4b09843b9c43f42a7f6881"
        { x: f64, y: f64, z: f64 }
    /// `geometry_msgs/msg/Quaternion`. Its default is the identity (`w = 1`),
    /// as in the `.msg` file.
    #[derive(Copy)]
    Quaternion in "geometry_msgs",
        "RIHS01_8a765f66778c8ff7c8ab94afcc590a2ed5325a1d9a076ffff38fbce36f458684"
        { x: f64, y: f64, z: f64, w: f64 }
    /// `geometry_msgs/msg/Pose`.
    #[derive(Default, Copy)]
    Pose in "geometry_msgs",
        "RIHS01_d501954e9476cea2996984e812054b68026ae0bfae789d9a10b23daf35cc90fa"
        { position: Point, orientation: Quaternion }
    /// `geometry_msgs/msg/Twist`.
    #[derive(Default, Copy)]
    Twist in "geometry_msgs",
        "RIHS01_9c45bf16fe0983d80e3cfe750d6835843d265a9a6c46bd2e609fcddde6fb8d2a"
        { linear: Vector3, angular: Vector3 }
    /// `geometry_msgs/msg/TwistStamped`.
    #[derive(Default)]
    TwistStamped in "geometry_msgs",
        "RIHS01_5f0fcd4f81d5d06ad9b4c4c63e3ea51b82d6ae4d0558f1d475229b1121db6f64"
        { header: Header, twist: Twist }
    /// `geometry_msgs/msg/PoseStamped`.
    #[derive(Default)]
    PoseStamped in "geometry_msgs",
        "RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8"
        { header: Header, pose: Pose }
    /// `geometry_msgs/msg/PoseWithCovariance`; `covariance` is a row-major
    /// 6x6 matrix (`float64[36]`).
    #[derive(Copy)]
    PoseWithCovariance in "geometry_msgs",
        "RIHS01_9a7c0fd234b7f45c6098745ecccd773ca1085670e64107135397aee31c02e1bb"
        { pose: Pose, covariance: [f64; 36] }
    /// `geometry_msgs/msg/TwistWithCovariance`; `covariance` as above.
    #[derive(Copy)]
    TwistWithCovariance in "geometry_msgs",
        "RIHS01_49f574f033f095d8b6cd1beaca5ca7925e296e84af1716d16c89d38b059c8c18"
        { twist: Twist, covariance: [f64; 36] }
    /// `nav_msgs/msg/Odometry`: `pose` is in `header.frame_id`, `twist` in
    /// `child_frame_id`.
    #[derive(Default)]
    Odometry in "nav_msgs",
        "RIHS01_3cc97dc7fb7502f8714462c526d369e35b603cfc34d946e3f2eda2766dfec6e0"
        { header: Header, child_frame_id: String, pose: PoseWithCovariance, twist: TwistWithCovariance }
}

impl Default for Quaternion {
    fn default() -> Self {
        Self {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }
    }
}

impl Time {
    /// The time `ns` nanoseconds after the Unix epoch.
    pub fn from_ns(ns: i64) -> Self {
        Time {
            sec: ns.div_euclid(1_000_000_000) as i32,
            nanosec: ns.rem_euclid(1_000_000_000) as u32,
        }
    }

    /// Nanoseconds since the Unix epoch.
    pub fn ns(&self) -> i64 {
        i64::from(self.sec) * 1_000_000_000 + i64::from(self.nanosec)
    }
}

// `[f64; 36]` has no `Default` impl in std, hence these two by hand.
impl Default for PoseWithCovariance {
    fn default() -> Self {
        Self {
            pose: Pose::default(),
            covariance: [0.0; 36],
        }
    }
}

impl Default for TwistWithCovariance {
    fn default() -> Self {
        Self {
            twist: Twist::default(),
            covariance: [0.0; 36],
        }
    }
}
