//! The group registry: the one name of each group that every layer uses (the scenario
//! file's `group` key, report.json's `group`, `formation generate --group`, messages),
//! and each group type's kind ([`LieGroup::KIND`](crate::LieGroup::KIND)). A new group
//! is one more variant here and its `LieGroup` impl; every layer's own group trait is
//! implemented next to that layer (Rust's orphan rule keeps an impl with its trait or
//! its type).

use serde::{Deserialize, Serialize};
use std::str::FromStr;

/// Which Lie group a run's poses live in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub enum GroupKind {
    /// Poses in the plane (the paper's setting).
    #[default]
    #[serde(rename = "SE2")]
    Se2,
    /// Poses in space (the paper's Remark 5).
    #[serde(rename = "SE3")]
    Se3,
}

impl GroupKind {
    /// Every group, in the order messages list them.
    pub const ALL: [GroupKind; 2] = [GroupKind::Se2, GroupKind::Se3];

    /// The name in files and on the command line: `SE2` or `SE3`.
    pub fn key(self) -> &'static str {
        match self {
            GroupKind::Se2 => "SE2",
            GroupKind::Se3 => "SE3",
        }
    }

    /// `SE(2)` or `SE(3)`, for messages.
    pub fn label(self) -> &'static str {
        match self {
            GroupKind::Se2 => "SE(2)",
            GroupKind::Se3 => "SE(3)",
        }
    }

    /// The names of a twist's coordinates, in order (a scenario file's keys).
    pub const fn twist_keys(self) -> &'static [&'static str] {
        match self {
            GroupKind::Se2 => &["vx", "vy", "omega"],
            GroupKind::Se3 => &["vx", "vy", "vz", "wx", "wy", "wz"],
        }
    }

    /// Whether this is SE(2) (whose reports do not write the key, as before SE(3)).
    pub fn is_se2(&self) -> bool {
        *self == GroupKind::Se2
    }
}

/// A group name that is not `SE2` or `SE3`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnknownGroup(pub String);

impl std::fmt::Display for UnknownGroup {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "unknown group {:?}: expected SE2 or SE3", self.0)
    }
}

impl std::error::Error for UnknownGroup {}

impl FromStr for GroupKind {
    type Err = UnknownGroup;

    fn from_str(s: &str) -> Result<GroupKind, UnknownGroup> {
        GroupKind::ALL
            .into_iter()
            .find(|g| g.key() == s)
            .ok_or_else(|| UnknownGroup(s.to_owned()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_group_reads_back_from_its_key_and_nothing_else_is_a_group() {
        for g in GroupKind::ALL {
            assert_eq!(g.key().parse(), Ok(g));
        }
        assert_eq!("SE3".parse(), Ok(GroupKind::Se3));
        let err = "SO3".parse::<GroupKind>().unwrap_err();
        assert_eq!(
            err.to_string(),
            "unknown group \"SO3\": expected SE2 or SE3"
        );
        assert_eq!(GroupKind::default(), GroupKind::Se2);
        assert_eq!(GroupKind::Se3.label(), "SE(3)");
    }
}
