//! Each vehicle's `ros2` key: its namespace and topics checked as ROS 2 names, its
//! types, domain, odometry frame and time limits, each at its own place.

use super::error::Diagnostics;
use super::group::FileGroup;
use super::raw::{RawCmdType, RawKeyStyle, RawPoseType, RawRos2, RawVehicle};
use super::validate::finite;
use crate::plant::robot::{
    DEFAULT_CMD, DEFAULT_POSE, DEFAULT_STALE_AFTER, DEFAULT_START_TOLERANCE, MAX_DOMAIN,
    name_problem,
};
use crate::plant::{CmdType, KeyStyle, PoseType, Ros2Robot};
use toml::Spanned;

/// The longest `stale_after` a scenario may give (s): a robot left that long with
/// its last command is no failsafe.
pub const MAX_STALE_AFTER: f64 = 10.0;

/// Each vehicle's robot (`None` for a vehicle without `ros2`), in file order;
/// `None` after a diagnostic.
pub(super) fn check_robots<G: FileGroup>(
    d: &mut Diagnostics,
    vehicles: &[Spanned<RawVehicle>],
) -> Option<Vec<Option<Ros2Robot<G>>>> {
    let robots: Vec<Option<Option<Ros2Robot<G>>>> = vehicles
        .iter()
        .map(|v| {
            let v = v.get_ref();
            match &v.ros2 {
                Some(r) => check_robot::<G>(d, v.id.get_ref(), r).map(Some),
                None => Some(None),
            }
        })
        .collect();
    let robots: Option<Vec<_>> = robots.into_iter().collect();
    let robots = robots?;
    // Two robots on one command topic would both obey both vehicles.
    let mut ok = true;
    for (k, r) in robots.iter().enumerate() {
        let Some(r) = r else { continue };
        let clash = robots[..k]
            .iter()
            .enumerate()
            .find(|(_, o)| {
                o.as_ref().is_some_and(|o| {
                    o.keys == r.keys && o.domain == r.domain && o.cmd_topic() == r.cmd_topic()
                })
            })
            .map(|(j, _)| j);
        if let Some(j) = clash {
            let (a, b) = (vehicles[j].get_ref(), vehicles[k].get_ref());
            let span = b.ros2.as_ref().map(|r| r.span()).unwrap_or(b.id.span());
            d.at(
                span,
                format!(
                    "vehicle {:?}: ros2 command topic {} (domain {}) is vehicle {:?}'s too",
                    b.id.get_ref(),
                    r.cmd_topic(),
                    r.domain,
                    a.id.get_ref()
                ),
            );
            ok = false;
        }
    }
    ok.then_some(robots)
}

fn check_robot<G: FileGroup>(
    d: &mut Diagnostics,
    id: &str,
    table: &Spanned<RawRos2>,
) -> Option<Ros2Robot<G>> {
    let raw = table.get_ref();
    let what = format!("vehicle {id:?}: ros2");
    let mut ok = true;
    let mut name = |key: &str, value: &Option<Spanned<String>>, default: String, absolute| {
        let Some(v) = value else {
            return default;
        };
        if let Some(problem) = name_problem(v.get_ref(), absolute) {
            d.at(
                v.span(),
                format!("{what}.{key} = {:?} {problem}", v.get_ref()),
            );
            ok = false;
        }
        v.get_ref().clone()
    };
    let namespace = name("namespace", &raw.namespace, format!("/{id}"), true);
    let cmd = name("cmd", &raw.cmd, DEFAULT_CMD.into(), false);
    let pose = name("pose", &raw.pose, DEFAULT_POSE.into(), false);
    if raw.namespace.is_none() {
        // The id names a file and a service: it may hold '-' or '.', which ROS 2
        // names may not.
        if let Some(problem) = name_problem(&namespace, true) {
            d.at(
                table.span(),
                format!(
                    "{what}: the default namespace {namespace:?} {problem}; give ros2.namespace"
                ),
            );
            ok = false;
        }
    }
    let domain = match &raw.domain {
        Some(v) if !(0..=MAX_DOMAIN as i64).contains(v.get_ref()) => {
            d.at(
                v.span(),
                format!(
                    "{what}.domain = {} must lie from 0 to {MAX_DOMAIN}",
                    v.get_ref()
                ),
            );
            ok = false;
            0
        }
        Some(v) => *v.get_ref() as u32,
        None => 0,
    };
    let mut seconds = |key: &str, value: &Option<Spanned<f64>>, default: f64, zero_ok: bool| {
        let Some(v) = value else {
            return default;
        };
        let Some(x) = finite(d, &format!("{what}.{key}"), v) else {
            ok = false;
            return default;
        };
        let low_ok = if zero_ok { x >= 0.0 } else { x > 0.0 };
        if !low_ok || x > MAX_STALE_AFTER {
            let low = if zero_ok {
                "from 0"
            } else {
                "above 0 and at most"
            };
            d.at(
                v.span(),
                format!("{what}.{key} = {x:?} must lie {low} {MAX_STALE_AFTER:e}"),
            );
            ok = false;
        }
        x
    };
    let stale_after = seconds("stale_after", &raw.stale_after, DEFAULT_STALE_AFTER, false);
    let start_tolerance = match &raw.start_tolerance {
        Some(v) => match finite(d, &format!("{what}.start_tolerance"), v) {
            Some(x) if x >= 0.0 => x,
            Some(x) => {
                d.at(
                    v.span(),
                    format!("{what}.start_tolerance = {x:?} must not be negative"),
                );
                ok = false;
                x
            }
            None => {
                ok = false;
                0.0
            }
        },
        None => DEFAULT_START_TOLERANCE,
    };
    let frame = match &raw.frame {
        Some(f) => {
            let g = G::pose(d, &format!("{what}.frame"), f);
            ok &= g.is_some();
            g.unwrap_or(G::identity())
        }
        None => G::identity(),
    };
    ok.then(|| Ros2Robot {
        namespace,
        cmd,
        cmd_type: match raw.cmd_type.as_ref().map(|t| *t.get_ref()) {
            Some(RawCmdType::TwistStamped) => CmdType::TwistStamped,
            Some(RawCmdType::Twist) | None => CmdType::Twist,
        },
        pose,
        pose_type: match raw.pose_type.as_ref().map(|t| *t.get_ref()) {
            Some(RawPoseType::PoseStamped) => PoseType::PoseStamped,
            Some(RawPoseType::Odometry) | None => PoseType::Odometry,
        },
        domain,
        keys: match raw.keys.as_ref().map(|k| *k.get_ref()) {
            Some(RawKeyStyle::Ros2Dds) => KeyStyle::Ros2Dds,
            Some(RawKeyStyle::RmwZenoh) | None => KeyStyle::RmwZenoh,
        },
        frame,
        stale_after,
        start_tolerance,
        max_twist: None,
    })
}
