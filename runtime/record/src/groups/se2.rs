//! SE(2) in the record: `x,y,theta,vx,vy,omega`.

use crate::decimal::push_f64;
use crate::group::RecordGroup;
use crate::mcap::Se2StateFields;
use crate::mcap::StateRow;
use crate::mcap::schemas::{self, SchemaDef};
use crate::report::{Desired, DesiredPose};
use crate::rows::{PoseRow, Row};
use crate::{State, Trajectory, plot};
use formation_core::scenario::Scenario;
use formation_lie::{Se2, Twist};

impl RecordGroup for Se2 {
    const CSV_HEADER: &'static str = "step,t,id,x,y,theta,vx,vy,omega";
    const COLUMNS: &'static [&'static str] = &["x", "y", "theta", "vx", "vy", "omega"];
    type Row = Row;

    fn push_fields(out: &mut Vec<u8>, p: &Se2, w: formation_lie::Twist) {
        for v in [p.x, p.y, p.theta(), w.vx, w.vy, w.omega] {
            out.push(b',');
            push_f64(out, v);
        }
        out.push(b'\n');
    }

    /// `theta()` of the pose.
    fn file_row(s: &State<Se2>) -> Row {
        Row {
            x: s.pose.x,
            y: s.pose.y,
            theta: s.pose.theta(),
            twist: s.twist,
        }
    }

    fn parse_row(v: &[f64]) -> Result<Row, String> {
        let &[x, y, theta, vx, vy, omega] = v else {
            return Err(format!("expected 6 numbers, found {}", v.len()));
        };
        Ok(Row {
            x,
            y,
            theta,
            twist: Twist::new(vx, vy, omega),
        })
    }

    fn desired(e: &Se2) -> DesiredPose {
        DesiredPose::Se2(Desired {
            x: e.x,
            y: e.y,
            theta: e.theta(),
        })
    }

    fn from_desired(d: &DesiredPose) -> Option<Se2> {
        match d {
            DesiredPose::Se2(d) => Some(Se2::new(d.x, d.y, d.theta)),
            DesiredPose::Se3(_) => None,
        }
    }

    fn lateral_speed(twist: formation_lie::Twist) -> f64 {
        twist.vy.abs()
    }

    fn figures(
        scenario: &Scenario<Se2>,
        trajectory: &Trajectory<Se2>,
        measured: Option<&Trajectory<Self>>,
    ) -> Vec<(&'static str, String)> {
        plot::figures(scenario, trajectory, measured)
    }
}

impl PoseRow for Row {
    type Group = Se2;

    /// `Se2::new(x, y, theta)`: the rotation recomputed from the heading.
    fn pose(&self) -> Se2 {
        Se2::new(self.x, self.y, self.theta)
    }

    fn twist(&self) -> Twist {
        self.twist
    }

    /// `(x, y, 0)`: the plane is `z = 0`.
    fn position(&self) -> [f64; 3] {
        [self.x, self.y, 0.0]
    }

    /// The rotation by `theta` about z, `(cos(theta / 2), 0, 0, sin(theta / 2))`,
    /// from the heading as written.
    fn quaternion(&self) -> [f64; 4] {
        let (sin, cos) = (self.theta / 2.0).sin_cos();
        [cos, 0.0, 0.0, sin]
    }
}

impl StateRow for Row {
    type Fields = Se2StateFields;

    fn schema() -> SchemaDef {
        schemas::state()
    }

    fn fields(&self) -> Se2StateFields {
        Se2StateFields {
            vx: self.twist.vx,
            vy: self.twist.vy,
            omega: self.twist.omega,
        }
    }
}
