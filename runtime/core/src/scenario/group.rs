//! How each group writes its poses, twists and e* in a scenario file: the keys a table
//! needs, the keys that belong to the other group (errors, with their position), and
//! the group element they give.
//!
//! SE(2): pose `{ x, y, theta }`, twist `{ vx, vy, omega }`, e* `{ x, y, theta }` with
//! `theta` in radians or `"nonholonomic"` (eq. 30).
//! SE(3): pose and e* `{ x, y, z, roll, pitch, yaw }` (`R = Rz(yaw) Ry(pitch) Rx(roll)`)
//! or `{ x, y, z, qw, qx, qy, qz }` (Hamilton, scalar first, unit length within
//! [`QUATERNION_TOLERANCE`]), one form per table; twist `{ vx, vy, vz, wx, wy, wz }`
//! in the body frame.

use super::error::Diagnostics;
use super::raw::{RawDesired, RawHeading, RawPose, RawTwist};
use super::validate::{NONHOLONOMIC, finite};
use crate::control::nonholonomic;
use formation_lie::{LieGroup, Se2, Se3, Twist, Twist3};
use std::ops::Range;
use toml::Spanned;

/// Largest `| |q| - 1 |` accepted for a quaternion written in a file.
pub const QUATERNION_TOLERANCE: f64 = 1e-9;
/// Largest |Phi| (eq. 30) accepted for a unicycle.
const LATERAL_TOLERANCE: f64 = 1e-9;

/// e* as written, before the tree is known.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Desired<G> {
    Fixed(G),
    /// SE(2) only: the heading of eq. 30 at `(x, y)`, resolved from the parent's
    /// steady twist.
    Nonholonomic {
        x: f64,
        y: f64,
    },
}

/// A group a scenario file can be written in.
pub(crate) trait FileGroup: LieGroup {
    /// Whether the non-holonomic rules (eq. 6, Theorem 3), which are planar, apply.
    const PLANAR: bool;

    /// A pose table; `what` names it in messages (`vehicle "v1": pose`).
    fn pose(d: &mut Diagnostics, what: &str, pose: &Spanned<RawPose>) -> Option<Self>;

    /// A twist table.
    fn twist(d: &mut Diagnostics, what: &str, twist: &Spanned<RawTwist>) -> Option<Self::Tangent>;

    /// An e* table.
    fn desired(
        d: &mut Diagnostics,
        what: &str,
        desired: &Spanned<RawDesired>,
    ) -> Option<Desired<Self>>;

    /// e* with the heading of eq. 30 for a parent moving with `parent_steady`.
    fn nonholonomic(x: f64, y: f64, parent_steady: Self::Tangent) -> Self;

    /// Every coordinate of a twist finite.
    fn tangent_is_finite(xi: Self::Tangent) -> bool;

    /// A unicycle's e* must give no lateral velocity in formation (eq. 30).
    fn check_unicycle(
        d: &mut Diagnostics,
        label: &str,
        desired: &RawDesired,
        e: &Self,
        parent_steady: Self::Tangent,
    );
}

/// `(key, value)` of the numbers of a table.
type Keys<'a> = [(&'static str, &'a Option<Spanned<f64>>)];

/// The value of a key the table needs: missing or not finite is a diagnostic.
fn required(
    d: &mut Diagnostics,
    what: &str,
    table: Range<usize>,
    key: &str,
    value: &Option<Spanned<f64>>,
) -> Option<f64> {
    match value {
        Some(v) => finite(d, &format!("{what}.{key}"), v),
        None => {
            d.at(table, missing(what, key));
            None
        }
    }
}

/// `vehicle "v1": missing key `theta` in `pose``.
fn missing(what: &str, key: &str) -> String {
    match what.rsplit_once(": ") {
        Some((label, table)) => format!("{label}: missing key `{key}` in `{table}`"),
        None => format!("missing key `{key}` in `{what}`"),
    }
}

/// Every key of `keys` that is written is one of the other group's: a diagnostic each.
/// Returns whether there was none.
fn foreign(d: &mut Diagnostics, what: &str, keys: &Keys, form: &str) -> bool {
    let mut none = true;
    for (key, value) in keys {
        if let Some(v) = value {
            d.at(v.span(), foreign_message(what, key, form));
            none = false;
        }
    }
    none
}

/// `unknown key `z` in `pose` ...`, naming the group and the table's form.
fn foreign_message(what: &str, key: &str, form: &str) -> String {
    let (label, table) = match what.rsplit_once(": ") {
        Some((label, table)) => (format!("{label}: "), table),
        None => (String::new(), what),
    };
    format!("{label}unknown key `{key}` in `{table}` for this group: {form}")
}

const SE2_POSE: &str = "with group = \"SE2\" (the default) a pose is { x, y, theta }";
const SE2_TWIST: &str = "with group = \"SE2\" (the default) a twist is { vx, vy, omega }";
const SE3_POSE: &str =
    "with group = \"SE3\" a pose is { x, y, z, roll, pitch, yaw } or { x, y, z, qw, qx, qy, qz }";
const SE3_TWIST: &str = "with group = \"SE3\" a twist is { vx, vy, vz, wx, wy, wz }";

impl FileGroup for Se2 {
    const PLANAR: bool = true;

    fn pose(d: &mut Diagnostics, what: &str, pose: &Spanned<RawPose>) -> Option<Se2> {
        let (span, p) = (pose.span(), pose.get_ref());
        let spatial = [
            ("z", &p.z),
            ("roll", &p.roll),
            ("pitch", &p.pitch),
            ("yaw", &p.yaw),
            ("qw", &p.qw),
            ("qx", &p.qx),
            ("qy", &p.qy),
            ("qz", &p.qz),
        ];
        let planar = foreign(d, what, &spatial, SE2_POSE);
        let x = required(d, what, span.clone(), "x", &p.x);
        let y = required(d, what, span.clone(), "y", &p.y);
        let theta = required(d, what, span, "theta", &p.theta);
        planar.then_some(())?;
        Some(Se2::new(x?, y?, theta?))
    }

    fn twist(d: &mut Diagnostics, what: &str, twist: &Spanned<RawTwist>) -> Option<Twist> {
        let (span, t) = (twist.span(), twist.get_ref());
        let spatial = [("vz", &t.vz), ("wx", &t.wx), ("wy", &t.wy), ("wz", &t.wz)];
        let planar = foreign(d, what, &spatial, SE2_TWIST);
        let vx = required(d, what, span.clone(), "vx", &t.vx);
        let vy = required(d, what, span.clone(), "vy", &t.vy);
        let omega = required(d, what, span, "omega", &t.omega);
        planar.then_some(())?;
        Some(Twist::new(vx?, vy?, omega?))
    }

    fn desired(
        d: &mut Diagnostics,
        what: &str,
        desired: &Spanned<RawDesired>,
    ) -> Option<Desired<Se2>> {
        let (span, e) = (desired.span(), desired.get_ref());
        let spatial = [
            ("z", &e.z),
            ("roll", &e.roll),
            ("pitch", &e.pitch),
            ("yaw", &e.yaw),
            ("qw", &e.qw),
            ("qx", &e.qx),
            ("qy", &e.qy),
            ("qz", &e.qz),
        ];
        let planar = foreign(d, what, &spatial, SE2_POSE);
        let x = required(d, what, span.clone(), "x", &e.x);
        let y = required(d, what, span.clone(), "y", &e.y);
        let heading = match &e.theta {
            None => {
                d.at(span, missing(what, "theta"));
                None
            }
            Some(theta) => match theta.get_ref() {
                RawHeading::Radians(t) if t.is_finite() => Some(Some(*t)),
                RawHeading::Radians(t) => {
                    d.at(
                        theta.span(),
                        format!("{what}.theta = {t:?} is not a finite number"),
                    );
                    None
                }
                RawHeading::Word(w) if w == NONHOLONOMIC => Some(None),
                RawHeading::Word(w) => {
                    d.at(
                        theta.span(),
                        format!(
                            "{what}.theta = {w:?} is not a heading: use a number (radians) or \"{NONHOLONOMIC}\""
                        ),
                    );
                    None
                }
            },
        };
        planar.then_some(())?;
        let (x, y) = (x?, y?);
        Some(match heading? {
            Some(theta) => Desired::Fixed(Se2::new(x, y, theta)),
            None => Desired::Nonholonomic { x, y },
        })
    }

    fn nonholonomic(x: f64, y: f64, parent_steady: Twist) -> Se2 {
        Se2::new(x, y, nonholonomic::heading(parent_steady, x, y))
    }

    fn tangent_is_finite(xi: Twist) -> bool {
        xi.is_finite()
    }

    fn check_unicycle(
        d: &mut Diagnostics,
        label: &str,
        desired: &RawDesired,
        e: &Se2,
        parent_steady: Twist,
    ) {
        let phi = nonholonomic::lateral_velocity(parent_steady, e);
        if phi.abs() <= LATERAL_TOLERANCE {
            return;
        }
        let Some(theta) = &desired.theta else { return };
        let fix = nonholonomic::heading(parent_steady, e.x, e.y);
        let written = match theta.get_ref() {
            RawHeading::Radians(t) => format!("{t:?}"),
            RawHeading::Word(_) => format!("{NONHOLONOMIC:?}"),
        };
        d.at(
            theta.span(),
            format!(
                "{label}: model = \"unicycle\" but desired.theta = {written} gives lateral velocity Phi = {phi:.6e} in formation (eq. 30 needs 0); \
                 use desired.theta = \"nonholonomic\" (resolves to {fix:?})",
            ),
        );
    }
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
