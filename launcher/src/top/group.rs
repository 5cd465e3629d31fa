//! What `formation top` needs of a group beyond the transport's [`RunGroup`]: how its
//! body twist is shown. SE(2) shows `vx, vy, omega` and prints the [`Twist`] as it
//! always has; SE(3) shows the speeds `|v|` and `|w|` (the norms of the linear and the
//! angular velocity, to keep the table narrow) and prints all six coordinates
//! `vx, vy, vz, wx, wy, wz`.

use formation_runtime::RunGroup;
use formation_runtime::lie::{LieGroup, Se2, Se3, Twist, Twist3};

/// A group `top` watches.
pub trait TopGroup: RunGroup {
    /// The headers of the table's twist columns.
    const TWIST_COLUMNS: &'static [&'static str];

    /// The body twist as `--json` prints it.
    fn body_twist(xi: <Self as LieGroup>::Tangent) -> BodyTwist;
}

/// One agent's body twist in a snapshot: the group's own fields, untagged (an SE(2)
/// twist is `{"vx", "vy", "omega"}`, an SE(3) one `{"vx", "vy", "vz", "wx", "wy",
/// "wz"}`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(untagged)]
pub enum BodyTwist {
    Se2(Twist),
    Se3 {
        vx: f64,
        vy: f64,
        vz: f64,
        wx: f64,
        wy: f64,
        wz: f64,
    },
}

impl BodyTwist {
    /// The values of the table's twist columns ([`TopGroup::TWIST_COLUMNS`]).
    pub fn cells(&self) -> Vec<f64> {
        match *self {
            BodyTwist::Se2(w) => vec![w.vx, w.vy, w.omega],
            BodyTwist::Se3 {
                vx,
                vy,
                vz,
                wx,
                wy,
                wz,
            } => vec![
                (vx * vx + vy * vy + vz * vz).sqrt(),
                (wx * wx + wy * wy + wz * wz).sqrt(),
            ],
        }
    }
}

impl TopGroup for Se2 {
    const TWIST_COLUMNS: &'static [&'static str] = &["vx", "vy", "omega"];

    fn body_twist(xi: Twist) -> BodyTwist {
        BodyTwist::Se2(xi)
    }
}

impl TopGroup for Se3 {
    const TWIST_COLUMNS: &'static [&'static str] = &["|v|", "|w|"];

    fn body_twist(xi: Twist3) -> BodyTwist {
        let ([vx, vy, vz], [wx, wy, wz]) = (xi.v, xi.w);
        BodyTwist::Se3 {
            vx,
            vy,
            vz,
            wx,
            wy,
            wz,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn twists_print_as_their_groups_fields_and_show_their_columns() {
        let se2 = Se2::body_twist(Twist {
            vx: 1.0,
            vy: -0.5,
            omega: 0.25,
        });
        assert_eq!(
            serde_json::to_string(&se2).unwrap(),
            r#"{"vx":1.0,"vy":-0.5,"omega":0.25}"#
        );
        assert_eq!(se2.cells(), [1.0, -0.5, 0.25]);
        let se3 = Se3::body_twist(Twist3::new([3.0, 0.0, 4.0], [0.0, 0.0, -0.5]));
        assert_eq!(
            serde_json::to_string(&se3).unwrap(),
            r#"{"vx":3.0,"vy":0.0,"vz":4.0,"wx":0.0,"wy":0.0,"wz":-0.5}"#
        );
        assert_eq!(se3.cells(), [5.0, 0.5]);
        assert_eq!(Se3::TWIST_COLUMNS.len(), se3.cells().len());
        assert_eq!(Se2::TWIST_COLUMNS.len(), se2.cells().len());
    }
}
