//! SE(3) in the record: `x,y,z,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz`.

use crate::decimal::push_f64;
use crate::group::{RecordGroup, written_quaternion};
use crate::mcap::Se3StateFields;
use crate::mcap::StateRow;
use crate::mcap::schemas::{self, SchemaDef};
use crate::report::{Desired3, DesiredPose};
use crate::rows::{PoseRow, Row3};
use crate::{State, Trajectory, plot};
use formation_core::scenario::{QUATERNION_TOLERANCE, Scenario};
use formation_lie::{Se3, Twist3};

impl RecordGroup for Se3 {
    const CSV_HEADER: &'static str = "step,t,id,x,y,z,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz";
    const COLUMNS: &'static [&'static str] = &[
        "x", "y", "z", "qw", "qx", "qy", "qz", "vx", "vy", "vz", "wx", "wy", "wz",
    ];
    type Row = Row3;

    fn push_fields(out: &mut Vec<u8>, g: &Se3, xi: formation_lie::Twist3) {
        let ([x, y, z], [qw, qx, qy, qz]) = (g.p, written_quaternion(g.q));
        let ([vx, vy, vz], [wx, wy, wz]) = (xi.v, xi.w);
        for v in [x, y, z, qw, qx, qy, qz, vx, vy, vz, wx, wy, wz] {
            out.push(b',');
            push_f64(out, v);
        }
        out.push(b'\n');
    }

    /// The quaternion with `qw >= 0` ([`written_quaternion`]).
    fn file_row(s: &State<Se3>) -> Row3 {
        Row3 {
            p: s.pose.p,
            q: written_quaternion(s.pose.q),
            twist: s.twist,
        }
    }

    /// Refuses a quaternion whose norm is not 1 within the scenario files'
    /// [`QUATERNION_TOLERANCE`].
    fn parse_row(v: &[f64]) -> Result<Row3, String> {
        let &[x, y, z, qw, qx, qy, qz, vx, vy, vz, wx, wy, wz] = v else {
            return Err(format!("expected 13 numbers, found {}", v.len()));
        };
        let norm = (qw * qw + qx * qx + qy * qy + qz * qz).sqrt();
        if (norm - 1.0).abs() > QUATERNION_TOLERANCE {
            return Err(format!(
                "the quaternion (qw, qx, qy, qz) has norm {norm:?}; it must be 1 within \
                 {QUATERNION_TOLERANCE:e}"
            ));
        }
        Ok(Row3 {
            p: [x, y, z],
            q: [qw, qx, qy, qz],
            twist: Twist3::new([vx, vy, vz], [wx, wy, wz]),
        })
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

    fn from_desired(d: &DesiredPose) -> Option<Se3> {
        match d {
            DesiredPose::Se3(d) => {
                Some(Se3::from_quaternion(d.qw, d.qx, d.qy, d.qz).with_translation([d.x, d.y, d.z]))
            }
            DesiredPose::Se2(_) => None,
        }
    }

    fn lateral_speed(twist: formation_lie::Twist3) -> f64 {
        twist.v[1].hypot(twist.v[2])
    }

    fn figures(
        scenario: &Scenario<Se3>,
        trajectory: &Trajectory<Se3>,
        measured: Option<&Trajectory<Self>>,
    ) -> Vec<(&'static str, String)> {
        plot::figures(scenario, trajectory, measured)
    }
}

impl PoseRow for Row3 {
    type Group = Se3;

    /// The position and the quaternion as written.
    fn pose(&self) -> Se3 {
        Se3 {
            q: self.q,
            p: self.p,
        }
    }

    fn twist(&self) -> Twist3 {
        self.twist
    }

    fn position(&self) -> [f64; 3] {
        self.p
    }

    fn quaternion(&self) -> [f64; 4] {
        self.q
    }
}

impl StateRow for Row3 {
    type Fields = Se3StateFields;

    fn schema() -> SchemaDef {
        schemas::state3()
    }

    fn fields(&self) -> Se3StateFields {
        let ([x, y, z], [qw, qx, qy, qz]) = (self.p, self.q);
        let ([vx, vy, vz], [wx, wy, wz]) = (self.twist.v, self.twist.w);
        Se3StateFields {
            x,
            y,
            z,
            qw,
            qx,
            qy,
            qz,
            vx,
            vy,
            vz,
            wx,
            wy,
            wz,
        }
    }
}
