//! What the record writes for each group, written once for the rest of the record:
//! the group's name in `report.json`, the columns of `trajectory.csv`, how a pose
//! and a twist fill them and how they read back, e* as the report gives it (and
//! back), the velocity across the vehicle's heading, and the figures drawn of a run.
//!
//! SE(2): `x,y,theta,vx,vy,omega`. SE(3): `x,y,z,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz`, the
//! rotation as the unit quaternion (Hamilton, scalar first) with `qw >= 0` (see
//! [`written_quaternion`]). The trait is here; each group's impl is in `crate::groups`, one
//! file per group.

use super::mcap::StateRow;
use super::report::DesiredPose;
use super::{State, Trajectory};
use formation_core::scenario::Scenario;
use formation_lie::LieGroup;

/// A group the record can be written for.
pub trait RecordGroup: LieGroup {
    /// The first line of `trajectory.csv`.
    const CSV_HEADER: &'static str;
    /// The columns of `trajectory.csv` after `step,t,id`.
    const COLUMNS: &'static [&'static str];
    /// One row of `trajectory.csv` as numbers (and as an MCAP record's state
    /// message holds it).
    type Row: StateRow<Group = Self>;

    /// The pose and twist columns of one row, each preceded by a comma, in Rust's
    /// shortest round-trip form ([`decimal`](crate::decimal)), and the line's end.
    fn push_fields(out: &mut Vec<u8>, pose: &Self, twist: Self::Tangent);

    /// The row [`push_fields`](Self::push_fields) writes of `state`, as the numbers
    /// that read back from it.
    fn file_row(state: &State<Self>) -> Self::Row;

    /// The row of the numbers of [`COLUMNS`](Self::COLUMNS), in order (finite), or
    /// what is wrong with them.
    fn parse_row(values: &[f64]) -> Result<Self::Row, String>;

    /// e* as `report.json` gives it.
    fn desired(e: &Self) -> DesiredPose;

    /// e* read back from `report.json`; `None` for e* of another group.
    fn from_desired(d: &DesiredPose) -> Option<Self>;

    /// The speed across the body's x axis: `|vy|` on SE(2), `|(vy, vz)|` on SE(3).
    fn lateral_speed(twist: Self::Tangent) -> f64;

    /// The figures of a run, `(file name, SVG)`, in the order they are written:
    /// plane.svg, states.svg and error.svg (on SE(3) plane.svg holds a top and a side
    /// view, states.svg six components per row).
    /// `measured`: the poses vehicles with bodies measured (error.svg draws their
    /// error dashed beside the true one).
    fn figures(
        scenario: &Scenario<Self>,
        trajectory: &Trajectory<Self>,
        measured: Option<&Trajectory<Self>>,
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

#[cfg(test)]
mod tests {
    use super::*;
    use formation_lie::{Se2, Se3};

    #[test]
    fn the_header_is_step_t_id_then_the_columns_a_row_is_read_from() {
        for (header, columns) in [
            (Se2::CSV_HEADER, Se2::COLUMNS),
            (Se3::CSV_HEADER, Se3::COLUMNS),
        ] {
            assert_eq!(header, format!("step,t,id,{}", columns.join(",")));
        }
        let ones = |n: usize| vec![0.5; n];
        assert!(Se2::parse_row(&ones(6)).is_ok());
        assert!(Se2::parse_row(&ones(5)).is_err());
        // (0.5, 0.5, 0.5, 0.5) is a unit quaternion.
        assert!(Se3::parse_row(&ones(13)).is_ok());
        assert!(Se3::parse_row(&ones(12)).is_err());
    }

    #[test]
    fn a_row_read_back_is_the_row_written_and_an_se3_one_needs_a_unit_quaternion() {
        let g = Se3::new([1.0, -2.0, 0.5], 0.3, -1.2, 2.9);
        let xi = formation_lie::Twist3::new([1.0, 0.0, 0.2], [0.0, -0.1, 0.15]);
        // Held with qw < 0: written (and read back) with qw >= 0.
        let state = State {
            pose: Se3 {
                q: written_quaternion(g.q).map(|c| -c),
                p: g.p,
            },
            twist: xi,
        };
        let row = Se3::file_row(&state);
        assert!(row.q[0] >= 0.0);
        let mut line = Vec::new();
        Se3::push_fields(&mut line, &state.pose, state.twist);
        let line = String::from_utf8(line).expect("utf-8");
        let values: Vec<f64> = line
            .trim_end()
            .split(',')
            .skip(1)
            .map(|v| v.parse().expect("a number"))
            .collect();
        assert_eq!(Se3::parse_row(&values), Ok(row));
        let mut bad = values.clone();
        bad[3] *= 1.001;
        let e = Se3::parse_row(&bad).expect_err("not a unit quaternion");
        assert!(
            e.contains("the quaternion (qw, qx, qy, qz) has norm"),
            "{e}"
        );
    }

    #[test]
    fn e_star_reads_back_from_the_report_on_its_own_group_only() {
        let e3 = Se3::new([0.5, -1.0, 2.0], -0.4, 0.25, 3.0);
        let back = Se3::from_desired(&Se3::desired(&e3)).expect("SE(3)");
        let (a, b) = (back.matrix(), e3.matrix());
        for (ra, rb) in a.iter().zip(&b) {
            for (x, y) in ra.iter().zip(rb) {
                assert!((x - y).abs() < 1e-15, "{a:?} vs {b:?}");
            }
        }
        let e2 = Se2::new(1.0, -2.0, 0.75);
        assert_eq!(Se2::from_desired(&Se2::desired(&e2)), Some(e2));
        assert_eq!(Se2::from_desired(&Se3::desired(&e3)), None);
        assert_eq!(Se3::from_desired(&Se2::desired(&e2)), None);
    }
}
