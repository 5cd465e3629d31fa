//! What the record writes for each group, written once for the rest of the record:
//! the group's name in `report.json`, the columns of `trajectory.csv` and how a pose
//! and a twist fill them, e* as the report gives it, and the velocity across the
//! vehicle's heading, and the figures drawn of a run.
//!
//! SE(2): `x,y,theta,vx,vy,omega`. SE(3): `x,y,z,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz`, the
//! rotation as the unit quaternion (Hamilton, scalar first) with `qw >= 0` (see
//! [`written_quaternion`]).

use super::report::{Desired, Desired3, DesiredPose};
use super::{Trajectory, plot};
use crate::lie::{LieGroup, Se2, Se3};
use crate::scenario::Scenario;
use serde::{Deserialize, Serialize};
use std::io::{self, Write};

/// The group a run is on, as `report.json` names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Group {
    #[default]
    #[serde(rename = "SE2")]
    Se2,
    #[serde(rename = "SE3")]
    Se3,
}

impl Group {
    /// Whether this is SE(2) (whose reports do not write the key, as before SE(3)).
    pub fn is_se2(&self) -> bool {
        *self == Group::Se2
    }
}

/// A group the record can be written for.
pub trait RecordGroup: LieGroup {
    const GROUP: Group;
    /// The first line of `trajectory.csv`.
    const CSV_HEADER: &'static str;

    /// The pose and twist columns of one row, each preceded by a comma, in Rust's
    /// shortest round-trip form.
    fn write_fields<W: Write>(out: &mut W, pose: &Self, twist: Self::Tangent) -> io::Result<()>;

    /// e* as `report.json` gives it.
    fn desired(e: &Self) -> DesiredPose;

    /// The speed across the body's x axis: `|vy|` on SE(2), `|(vy, vz)|` on SE(3).
    fn lateral_speed(twist: Self::Tangent) -> f64;

    /// The figures of a run, `(file name, SVG)`, in the order they are written:
    /// plane.svg, states.svg and error.svg (on SE(3) plane.svg holds a top and a side
    /// view, states.svg six components per row).
    fn figures(
        scenario: &Scenario<Self>,
        trajectory: &Trajectory<Self>,
    ) -> Vec<(&'static str, String)>;
}

/// `q` with its sign chosen so that `qw >= 0` (`q` and `-q` are the same rotation):
/// negated when `qw` has its sign bit set, `-0.0` included.
pub fn written_quaternion(q: [f64; 4]) -> [f64; 4] {
    if q[0].is_sign_negative() {
        q.map(|c| -c)
    } else {
        q
    }
}

impl RecordGroup for Se2 {
    const GROUP: Group = Group::Se2;
    const CSV_HEADER: &'static str = "step,t,id,x,y,theta,vx,vy,omega";

    fn write_fields<W: Write>(out: &mut W, p: &Se2, w: crate::lie::Twist) -> io::Result<()> {
        writeln!(
            out,
            ",{},{},{},{},{},{}",
            p.x,
            p.y,
            p.theta(),
            w.vx,
            w.vy,
            w.omega
        )
    }

    fn desired(e: &Se2) -> DesiredPose {
        DesiredPose::Se2(Desired {
            x: e.x,
            y: e.y,
            theta: e.theta(),
        })
    }

    fn lateral_speed(twist: crate::lie::Twist) -> f64 {
        twist.vy.abs()
    }

    fn figures(
        scenario: &Scenario<Se2>,
        trajectory: &Trajectory<Se2>,
    ) -> Vec<(&'static str, String)> {
        vec![
            ("plane.svg", plot::plane(scenario, trajectory)),
            ("states.svg", plot::states(scenario, trajectory)),
            ("error.svg", plot::error(scenario, trajectory)),
        ]
    }
}

impl RecordGroup for Se3 {
    const GROUP: Group = Group::Se3;
    const CSV_HEADER: &'static str = "step,t,id,x,y,z,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz";

    fn write_fields<W: Write>(out: &mut W, g: &Se3, xi: crate::lie::Twist3) -> io::Result<()> {
        let ([x, y, z], [qw, qx, qy, qz]) = (g.p, written_quaternion(g.q));
        let ([vx, vy, vz], [wx, wy, wz]) = (xi.v, xi.w);
        writeln!(
            out,
            ",{x},{y},{z},{qw},{qx},{qy},{qz},{vx},{vy},{vz},{wx},{wy},{wz}"
        )
    }

    fn desired(e: &Se3) -> DesiredPose {
        let ([x, y, z], [qw, qx, qy, qz]) = (e.p, written_quaternion(e.q));
        DesiredPose::Se3(Desired3 {
            x,
            y,
            z,
            qw,
            qx,
            qy,
            qz,
        })
    }

    fn lateral_speed(twist: crate::lie::Twist3) -> f64 {
        twist.v[1].hypot(twist.v[2])
    }

    fn figures(
        scenario: &Scenario<Se3>,
        trajectory: &Trajectory<Se3>,
    ) -> Vec<(&'static str, String)> {
        vec![
            ("plane.svg", plot::plane(scenario, trajectory)),
            ("states.svg", plot::states(scenario, trajectory)),
            ("error.svg", plot::error(scenario, trajectory)),
        ]
    }
}
