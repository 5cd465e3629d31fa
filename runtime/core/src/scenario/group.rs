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
//!
//! The trait and what both groups share are here; each group's impl is in
//! [`super::groups`], one file per group.

use super::error::Diagnostics;
use super::magnitudes::{Magnitude, within};
use super::raw::{RawDesired, RawPose, RawTwist};
use super::validate::finite;
use formation_lie::LieGroup;
use std::ops::Range;
use toml::Spanned;

/// Largest `| |q| - 1 |` accepted for a quaternion written in a file.
pub const QUATERNION_TOLERANCE: f64 = 1e-9;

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

    /// The keys of a twist table, in the order of the tangent's coordinates.
    const TWIST_KEYS: &'static [&'static str];
    /// How a twist table is written, for messages.
    const TWIST_FORM: &'static str;
    /// The keys of a pose-noise table (a body-frame tangent), in the same order.
    const NOISE_KEYS: &'static [&'static str];
    /// How a pose-noise table is written, for messages.
    const NOISE_FORM: &'static str;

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
pub(super) type Keys<'a> = [(&'static str, &'a Option<Spanned<f64>>)];

/// The value of a key the table needs: missing, not finite or out of its bound
/// ([`Magnitude::of_key`]) is a diagnostic.
pub(super) fn required(
    d: &mut Diagnostics,
    what: &str,
    table: Range<usize>,
    key: &str,
    value: &Option<Spanned<f64>>,
) -> Option<f64> {
    match value {
        Some(v) => {
            let name = format!("{what}.{key}");
            let x = finite(d, &name, v)?;
            match Magnitude::of_key(key) {
                Some(m) => within(d, &name, v.span(), x, m),
                None => Some(x),
            }
        }
        None => {
            d.at(table, missing(what, key));
            None
        }
    }
}

/// `vehicle "v1": missing key `theta` in `pose``.
pub(super) fn missing(what: &str, key: &str) -> String {
    match what.rsplit_once(": ") {
        Some((label, table)) => format!("{label}: missing key `{key}` in `{table}`"),
        None => format!("missing key `{key}` in `{what}`"),
    }
}

/// Every key of `keys` that is written is one of the other group's: a diagnostic each.
/// Returns whether there was none.
pub(super) fn foreign(d: &mut Diagnostics, what: &str, keys: &Keys, form: &str) -> bool {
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
pub(super) fn foreign_message(what: &str, key: &str, form: &str) -> String {
    let (label, table) = match what.rsplit_once(": ") {
        Some((label, table)) => (format!("{label}: "), table),
        None => (String::new(), what),
    };
    format!("{label}unknown key `{key}` in `{table}` for this group: {form}")
}
