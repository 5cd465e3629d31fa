//! How large a scenario's numbers may be. Finite is not enough: a run squares its
//! errors and twists (the cost (9), the errors' norms), divides by the time left and
//! multiplies by gains, and flows twists through `exp` over every step, so a finite
//! `x = 1e300` overflows to infinity on the way (`1e300^2`), and the report would hold
//! no number. Each bound is far beyond any vehicle's scale and keeps every value a run
//! of a valid scenario computes far inside f64's range (about 1.8e308): a position of
//! at most 1e9 m moving at most 1e6 m/s for at most 2e9 s stays under 3e15 m (and
//! under 1e15 m more per level of the tree, through e*); a twist of the laws, an error
//! over a time left of at least dt >= 1e-9 s, under 1e25; its square summed over at
//! most 1e7 steps, the cost, under 1e60.
//!
//! With `discretization = "zoh"` (the default) a gain `g` held over a step shrinks the
//! error by the factor `1 - g dt`; from `g dt = 2` on the error no longer shrinks, and
//! beyond it grows every step until it overflows (measured: paper example 1 with
//! `alpha = 210`, `dt = 0.01`, run to `t_end = 100`, wrote `"final_error": null`). So
//! there `law.alpha * dt < 2` and, the smooth law's gain after tf being `1 / tau`,
//! `law.tau > dt / 2` ([`MAX_ZOH_GAIN_STEP`]). The `exact` discretization shrinks by
//! `exp(-g dt)`, stable for every gain.
//!
//! docs/scenario-format.md ("Bounds on the numbers") lists them.

use super::error::Diagnostics;
use std::ops::Range;

/// The largest |x|, |y|, |z| of a pose or of e*, in m.
pub const MAX_POSITION: f64 = 1e9;
/// The largest |theta|, |roll|, |pitch|, |yaw|, in rad (about 160,000 turns).
pub const MAX_ANGLE: f64 = 1e6;
/// The largest |component| of a twist (vx, vy, vz in m/s; omega, wx, wy, wz in rad/s).
pub const MAX_SPEED: f64 = 1e6;
/// The largest |t0|, |tf|, |t_end|, and fault duration, in s (about 32 years).
pub const MAX_TIME: f64 = 1e9;
/// The shortest step dt, in s.
pub const MIN_DT: f64 = 1e-9;
/// The largest law.alpha, in 1/s.
pub const MAX_GAIN: f64 = 1e6;

/// The bound on `g dt`, a gain times the step, with `discretization = "zoh"`
/// (exclusive: at 2 the error keeps its size).
pub const MAX_ZOH_GAIN_STEP: f64 = 2.0;

/// What a number of the file is, for its bound.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Magnitude {
    Position,
    Angle,
    Speed,
    Time,
    Gain,
}

impl Magnitude {
    /// The magnitude of key `key` of a pose, e* or twist table (`None`: a quaternion's
    /// component, which its unit norm bounds).
    pub(super) fn of_key(key: &str) -> Option<Magnitude> {
        match key {
            "x" | "y" | "z" => Some(Magnitude::Position),
            "theta" | "roll" | "pitch" | "yaw" => Some(Magnitude::Angle),
            "vx" | "vy" | "vz" | "omega" | "wx" | "wy" | "wz" => Some(Magnitude::Speed),
            _ => None,
        }
    }

    pub(super) fn bound(self) -> f64 {
        match self {
            Magnitude::Position => MAX_POSITION,
            Magnitude::Angle => MAX_ANGLE,
            Magnitude::Speed => MAX_SPEED,
            Magnitude::Time => MAX_TIME,
            Magnitude::Gain => MAX_GAIN,
        }
    }

    fn noun(self) -> &'static str {
        match self {
            Magnitude::Position => "a position",
            Magnitude::Angle => "an angle",
            Magnitude::Speed => "a twist's component",
            Magnitude::Time => "a time",
            Magnitude::Gain => "a gain",
        }
    }

    fn unit(self) -> &'static str {
        match self {
            Magnitude::Position => "m",
            Magnitude::Angle => "rad",
            Magnitude::Speed => "(m/s or rad/s)",
            Magnitude::Time => "s",
            Magnitude::Gain => "1/s",
        }
    }
}

/// `value` (finite) if its magnitude is within the bound of `m`; otherwise a
/// diagnostic at `span` naming `key` and the bound.
pub(super) fn within(
    d: &mut Diagnostics,
    key: &str,
    span: Range<usize>,
    value: f64,
    m: Magnitude,
) -> Option<f64> {
    if value.abs() <= m.bound() {
        return Some(value);
    }
    d.at(
        span,
        format!(
            "{key} = {value:?} is out of bounds: {} must lie within ±{:e} {}, so that every \
             computation of the run stays finite",
            m.noun(),
            m.bound(),
            m.unit()
        ),
    );
    None
}

/// With the zero-order hold, `law.alpha` (`default`: not written) held over `dt` must
/// shrink the error: `alpha * dt <` [`MAX_ZOH_GAIN_STEP`]; otherwise a diagnostic at
/// `span`. Whether it does.
pub(super) fn zoh_alpha(
    d: &mut Diagnostics,
    span: Range<usize>,
    alpha: f64,
    default: bool,
    dt: f64,
) -> bool {
    if alpha * dt < MAX_ZOH_GAIN_STEP {
        return true;
    }
    let written = if default { " (the default)" } else { "" };
    d.at(
        span,
        format!(
            "law.alpha = {alpha:?}{written} with dt = {dt:?}: alpha * dt = {:?} must be less \
             than {MAX_ZOH_GAIN_STEP:?} with discretization = \"zoh\", where each step after \
             tf shrinks the error by 1 - alpha * dt (beyond, it grows until it overflows); use \
             a smaller alpha or discretization = \"exact\"",
            alpha * dt
        ),
    );
    false
}

/// With the zero-order hold, the smooth law's gain after tf, `1 / tau`, held over `dt`
/// must shrink the error: `dt / tau <` [`MAX_ZOH_GAIN_STEP`]; otherwise a diagnostic
/// at `span`. Whether it does.
pub(super) fn zoh_tau(d: &mut Diagnostics, span: Range<usize>, tau: f64, dt: f64) -> bool {
    if dt / tau < MAX_ZOH_GAIN_STEP {
        return true;
    }
    d.at(
        span,
        format!(
            "law.tau = {tau:?} with dt = {dt:?}: tau must be more than dt / \
             {MAX_ZOH_GAIN_STEP:?} with discretization = \"zoh\", where each step after tf \
             shrinks the error by 1 - dt / tau (beyond, it grows until it overflows); use a \
             larger tau or discretization = \"exact\""
        ),
    );
    false
}
