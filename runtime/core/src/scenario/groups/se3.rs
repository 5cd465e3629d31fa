//! SE(3) in the core: how a scenario file writes its poses, twists and e*
//! ([`FileGroup`]) and how its run plan is written ([`PlanGroup`]).

use crate::scenario::error::Diagnostics;
use crate::scenario::group::QUATERNION_TOLERANCE;
use crate::scenario::group::{Desired, FileGroup, Keys, foreign, foreign_message, required};
use crate::scenario::plan::PlanGroup;
use crate::scenario::raw::{RawDesired, RawHeading, RawPose, RawTwist};
use crate::scenario::validate::NONHOLONOMIC;
use formation_lie::{Se3, Twist3};
use std::ops::Range;
use toml::Spanned;

const SE3_POSE: &str =
    "with group = \"SE3\" a pose is { x, y, z, roll, pitch, yaw } or { x, y, z, qw, qx, qy, qz }";
const SE3_TWIST: &str = "with group = \"SE3\" a twist is { vx, vy, vz, wx, wy, wz }";

impl PlanGroup for Se3 {
    const TAG: Option<&'static str> = Some("SE3");
}

/// The attitude keys of an SE(3) table, as written.
struct Attitude<'a> {
    rpy: [(&'static str, &'a Option<Spanned<f64>>); 3],
    quaternion: [(&'static str, &'a Option<Spanned<f64>>); 4],
}

/// The rotation of an SE(3) pose or e*: exactly one of the two forms, complete.
fn attitude(d: &mut Diagnostics, what: &str, table: Range<usize>, a: &Attitude) -> Option<Se3> {
    let written = |keys: &Keys| keys.iter().any(|(_, v)| v.is_some());
    let (rpy, quaternion) = (written(&a.rpy), written(&a.quaternion));
    if rpy && quaternion {
        d.at(
            table,
            format!(
                "{what} mixes roll/pitch/yaw with qw/qx/qy/qz: write the attitude in one form only"
            ),
        );
        return None;
    }
    if !rpy && !quaternion {
        d.at(
            table,
            format!(
                "{what} has no attitude: with group = \"SE3\" write roll, pitch, yaw (radians) or qw, qx, qy, qz"
            ),
        );
        return None;
    }
    if rpy {
        let [r, p, y] = a
            .rpy
            .map(|(key, value)| required(d, what, table.clone(), key, value));
        return Some(Se3::from_rpy(r?, p?, y?));
    }
    let [w, x, y, z] = a
        .quaternion
        .map(|(key, value)| required(d, what, table.clone(), key, value));
    let (w, x, y, z) = (w?, x?, y?, z?);
    let norm = (w * w + x * x + y * y + z * z).sqrt();
    if norm.is_nan() || (norm - 1.0).abs() > QUATERNION_TOLERANCE {
        d.at(
            table,
            format!(
                "{what}: the quaternion (qw, qx, qy, qz) has norm {norm:?}; it must be 1 within {QUATERNION_TOLERANCE:e}"
            ),
        );
        return None;
    }
    Some(Se3::from_quaternion(w, x, y, z))
}

impl FileGroup for Se3 {
    const PLANAR: bool = false;
    const TWIST_KEYS: &'static [&'static str] = formation_lie::GroupKind::Se3.twist_keys();
    const TWIST_FORM: &'static str = SE3_TWIST;
    const NOISE_KEYS: &'static [&'static str] = &["x", "y", "z", "roll", "pitch", "yaw"];
    const NOISE_FORM: &'static str = "with group = \"SE3\" a pose noise is { x, y, z, roll, pitch, yaw } (roll pitch yaw: a rotation vector's components)";

    fn pose(d: &mut Diagnostics, what: &str, pose: &Spanned<RawPose>) -> Option<Se3> {
        let (span, p) = (pose.span(), pose.get_ref());
        let spatial = foreign(d, what, &[("theta", &p.theta)], SE3_POSE);
        let x = required(d, what, span.clone(), "x", &p.x);
        let y = required(d, what, span.clone(), "y", &p.y);
        let z = required(d, what, span.clone(), "z", &p.z);
        let rotation = attitude(
            d,
            what,
            span,
            &Attitude {
                rpy: [("roll", &p.roll), ("pitch", &p.pitch), ("yaw", &p.yaw)],
                quaternion: [("qw", &p.qw), ("qx", &p.qx), ("qy", &p.qy), ("qz", &p.qz)],
            },
        );
        spatial.then_some(())?;
        Some(rotation?.with_translation([x?, y?, z?]))
    }

    fn twist(d: &mut Diagnostics, what: &str, twist: &Spanned<RawTwist>) -> Option<Twist3> {
        let (span, t) = (twist.span(), twist.get_ref());
        let spatial = foreign(d, what, &[("omega", &t.omega)], SE3_TWIST);
        let [vx, vy, vz, wx, wy, wz] = [
            ("vx", &t.vx),
            ("vy", &t.vy),
            ("vz", &t.vz),
            ("wx", &t.wx),
            ("wy", &t.wy),
            ("wz", &t.wz),
        ]
        .map(|(key, value)| required(d, what, span.clone(), key, value));
        spatial.then_some(())?;
        Some(Twist3::new([vx?, vy?, vz?], [wx?, wy?, wz?]))
    }

    fn desired(
        d: &mut Diagnostics,
        what: &str,
        desired: &Spanned<RawDesired>,
    ) -> Option<Desired<Se3>> {
        let (span, e) = (desired.span(), desired.get_ref());
        let mut spatial = true;
        if let Some(theta) = &e.theta {
            spatial = false;
            let message = match theta.get_ref() {
                RawHeading::Word(w) if w == NONHOLONOMIC => format!(
                    "{what}.theta = \"{NONHOLONOMIC}\": the non-holonomic heading (eq. 30, Theorem 3) is planar and not available with group = \"SE3\"; give e*'s attitude as roll, pitch, yaw or qw, qx, qy, qz"
                ),
                _ => foreign_message(what, "theta", SE3_POSE),
            };
            d.at(theta.span(), message);
        }
        let x = required(d, what, span.clone(), "x", &e.x);
        let y = required(d, what, span.clone(), "y", &e.y);
        let z = required(d, what, span.clone(), "z", &e.z);
        let rotation = attitude(
            d,
            what,
            span,
            &Attitude {
                rpy: [("roll", &e.roll), ("pitch", &e.pitch), ("yaw", &e.yaw)],
                quaternion: [("qw", &e.qw), ("qx", &e.qx), ("qy", &e.qy), ("qz", &e.qz)],
            },
        );
        spatial.then_some(())?;
        Some(Desired::Fixed(rotation?.with_translation([x?, y?, z?])))
    }

    /// Never asked for: [`Se3::desired`] gives no non-holonomic e*.
    fn nonholonomic(x: f64, y: f64, _parent_steady: Twist3) -> Se3 {
        Se3::from_translation([x, y, 0.0])
    }

    fn tangent_is_finite(xi: Twist3) -> bool {
        xi.is_finite()
    }

    /// Never asked for: validation rejects `model = "unicycle"` on SE(3).
    fn check_unicycle(
        _d: &mut Diagnostics,
        _label: &str,
        _desired: &RawDesired,
        _e: &Se3,
        _parent_steady: Twist3,
    ) {
    }
}
