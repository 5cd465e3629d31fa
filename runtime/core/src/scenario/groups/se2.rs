//! SE(2) in the core: how a scenario file writes its poses, twists and e*
//! ([`FileGroup`]) and how its run plan is written ([`PlanGroup`]).

use crate::control::nonholonomic;
use crate::scenario::error::Diagnostics;
use crate::scenario::group::{Desired, FileGroup, foreign, missing, required};
use crate::scenario::magnitudes::{Magnitude, within};
use crate::scenario::plan::PlanGroup;
use crate::scenario::raw::{RawDesired, RawHeading, RawPose, RawTwist};
use crate::scenario::validate::NONHOLONOMIC;
use formation_lie::{Se2, Twist};
use toml::Spanned;

/// Largest |Phi| (eq. 30) accepted for a unicycle.
const LATERAL_TOLERANCE: f64 = 1e-9;

const SE2_POSE: &str = "with group = \"SE2\" (the default) a pose is { x, y, theta }";
const SE2_TWIST: &str = "with group = \"SE2\" (the default) a twist is { vx, vy, omega }";

impl PlanGroup for Se2 {
    const TAG: Option<&'static str> = None;
}

impl FileGroup for Se2 {
    const PLANAR: bool = true;
    const TWIST_KEYS: &'static [&'static str] = formation_lie::GroupKind::Se2.twist_keys();
    const TWIST_FORM: &'static str = SE2_TWIST;
    const NOISE_KEYS: &'static [&'static str] = &["x", "y", "theta"];
    const NOISE_FORM: &'static str =
        "with group = \"SE2\" (the default) a pose noise is { x, y, theta }";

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
                RawHeading::Radians(t) if t.is_finite() => within(
                    d,
                    &format!("{what}.theta"),
                    theta.span(),
                    *t,
                    Magnitude::Angle,
                )
                .map(Some),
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
