//! The `[plant]` table and each vehicle's `plant`: every key checked where it is written
//! (its own line and column), then each vehicle's keys laid over `[plant]`'s, key by key
//! and, in the component tables, component by component.

use super::error::Diagnostics;
use super::group::{FileGroup, foreign_message};
use super::magnitudes::{MAX_SPEED, MAX_TIME, Magnitude, within};
use super::raw::{RawPlant, RawPose, RawTwist, RawVehicle};
use super::validate::{MAX_STEPS, finite};
use crate::plant::{PlantSpec, UNLIMITED};
use toml::Spanned;

/// One plant table's settings, each `None` where the table leaves it out.
#[derive(Debug, Clone, Default)]
struct Partial {
    lag: Option<f64>,
    max_twist: Vec<Option<f64>>,
    disturbance: Vec<Option<f64>>,
    process_noise: Vec<Option<f64>>,
    pose_noise: Vec<Option<f64>>,
    delay_steps: Option<u32>,
    compensate_delay: Option<bool>,
    dropout: Option<f64>,
    seed: Option<u64>,
}

impl Partial {
    /// `self`'s settings where it has them, `base`'s elsewhere.
    fn over(&self, base: &Partial) -> Partial {
        let comps = |a: &[Option<f64>], b: &[Option<f64>]| -> Vec<Option<f64>> {
            (0..a.len().max(b.len()))
                .map(|i| a.get(i).copied().flatten().or(b.get(i).copied().flatten()))
                .collect()
        };
        Partial {
            lag: self.lag.or(base.lag),
            max_twist: comps(&self.max_twist, &base.max_twist),
            disturbance: comps(&self.disturbance, &base.disturbance),
            process_noise: comps(&self.process_noise, &base.process_noise),
            pose_noise: comps(&self.pose_noise, &base.pose_noise),
            delay_steps: self.delay_steps.or(base.delay_steps),
            compensate_delay: self.compensate_delay.or(base.compensate_delay),
            dropout: self.dropout.or(base.dropout),
            seed: self.seed.or(base.seed),
        }
    }

    fn spec<G: FileGroup>(&self) -> PlantSpec<G> {
        let ideal = PlantSpec::<G>::default();
        let tangent = |c: &[Option<f64>], default: f64| {
            G::tangent_from_fn(|i| c.get(i).copied().flatten().unwrap_or(default))
        };
        PlantSpec {
            lag: self.lag.unwrap_or(ideal.lag),
            max_twist: tangent(&self.max_twist, UNLIMITED),
            disturbance: tangent(&self.disturbance, 0.0),
            process_noise: tangent(&self.process_noise, 0.0),
            pose_noise: tangent(&self.pose_noise, 0.0),
            delay_steps: self.delay_steps.unwrap_or(ideal.delay_steps),
            compensate_delay: self.compensate_delay.unwrap_or(ideal.compensate_delay),
            dropout: self.dropout.unwrap_or(ideal.dropout),
            seed: self.seed.unwrap_or(ideal.seed),
        }
    }
}

/// Each vehicle's body, in file order; `None` after a diagnostic.
pub(super) fn check_plants<G: FileGroup>(
    d: &mut Diagnostics,
    defaults: Option<&Spanned<RawPlant>>,
    vehicles: &[Spanned<RawVehicle>],
) -> Option<Vec<PlantSpec<G>>> {
    let base = match defaults {
        Some(p) => check_table::<G>(d, "plant", p.get_ref()),
        None => Some(Partial::default()),
    };
    let own: Vec<Option<Partial>> = vehicles
        .iter()
        .map(|v| {
            let v = v.get_ref();
            match &v.plant {
                Some(p) => {
                    let label = format!("vehicle {:?}: plant", v.id.get_ref());
                    check_table::<G>(d, &label, p.get_ref())
                }
                None => Some(Partial::default()),
            }
        })
        .collect();
    let base = base?;
    own.into_iter()
        .map(|p| p.map(|p| p.over(&base).spec::<G>()))
        .collect()
}

/// The settings of one table, each key checked at its place.
fn check_table<G: FileGroup>(d: &mut Diagnostics, what: &str, raw: &RawPlant) -> Option<Partial> {
    let mut ok = true;
    let mut number = |key: &str, value: &Option<Spanned<f64>>, rule: Rule| -> Option<f64> {
        let v = value.as_ref()?;
        let checked = rule.check(d, &format!("{what}.{key}"), v);
        ok &= checked.is_some();
        checked
    };
    let lag = number("lag", &raw.lag, Rule::NonNegative(MAX_TIME, "s"));
    let dropout = number("dropout", &raw.dropout, Rule::Probability);
    let delay = number(
        "delay_steps",
        &raw.delay_steps,
        Rule::Count(MAX_STEPS as f64),
    );
    let mut tangent = |key: &str, table: &Option<Spanned<RawTwist>>, rule: Rule| {
        let Some(t) = table else {
            return Vec::new();
        };
        let c = components(
            d,
            &format!("{what}.{key}"),
            &twist_entries(t.get_ref()),
            G::TWIST_KEYS,
            G::TWIST_FORM,
            rule,
        );
        ok &= c.is_some();
        c.unwrap_or_default()
    };
    let max_twist = tangent(
        "max_twist",
        &raw.max_twist,
        Rule::NonNegative(MAX_SPEED, "(m/s or rad/s)"),
    );
    let disturbance = tangent("disturbance", &raw.disturbance, Rule::Speed);
    let process_noise = tangent(
        "process_noise",
        &raw.process_noise,
        Rule::NonNegative(MAX_SPEED, "(m/s or rad/s)"),
    );
    let pose_noise = match &raw.pose_noise {
        Some(p) => {
            let c = components(
                d,
                &format!("{what}.pose_noise"),
                &pose_entries(p.get_ref()),
                G::NOISE_KEYS,
                G::NOISE_FORM,
                Rule::Deviation,
            );
            ok &= c.is_some();
            c.unwrap_or_default()
        }
        None => Vec::new(),
    };
    let seed = match &raw.seed {
        Some(s) if *s.get_ref() < 0 => {
            d.at(
                s.span(),
                format!("{what}.seed = {} must not be negative", s.get_ref()),
            );
            ok = false;
            None
        }
        Some(s) => Some(*s.get_ref() as u64),
        None => None,
    };
    ok.then(|| Partial {
        lag,
        max_twist,
        disturbance,
        process_noise,
        pose_noise,
        delay_steps: delay.map(|n| n as u32),
        compensate_delay: raw.compensate_delay.as_ref().map(|b| *b.get_ref()),
        dropout,
        seed,
    })
}

/// What a plant number must be.
#[derive(Debug, Clone, Copy)]
enum Rule {
    /// Finite, at least 0 and at most the bound (in the unit).
    NonNegative(f64, &'static str),
    /// A twist component: within ±[`MAX_SPEED`].
    Speed,
    /// A standard deviation of a pose component: at least 0, within the key's bound.
    Deviation,
    /// In `[0, 1)`.
    Probability,
    /// A whole number from 0 to the bound.
    Count(f64),
}

impl Rule {
    fn check(self, d: &mut Diagnostics, name: &str, v: &Spanned<f64>) -> Option<f64> {
        let x = finite(d, name, v)?;
        let problem = match self {
            Rule::NonNegative(max, unit) => (x < 0.0 || x > max)
                .then(|| format!("{name} = {x:?} must lie from 0 to {max:e} {unit}")),
            Rule::Speed => return within(d, name, v.span(), x, Magnitude::Speed),
            Rule::Deviation => {
                if x < 0.0 {
                    Some(format!(
                        "{name} = {x:?} is a standard deviation: it must not be negative"
                    ))
                } else {
                    let key = name.rsplit('.').next().unwrap_or(name);
                    return match Magnitude::of_key(key) {
                        Some(m) => within(d, name, v.span(), x, m),
                        None => Some(x),
                    };
                }
            }
            Rule::Probability => (!(0.0..1.0).contains(&x))
                .then(|| format!("{name} = {x:?} is a probability: it must lie in [0, 1)")),
            Rule::Count(max) => (x < 0.0 || x.fract() != 0.0 || x > max).then(|| {
                format!("{name} = {x:?} must be a whole number of steps from 0 to {max:e}")
            }),
        };
        match problem {
            Some(message) => {
                d.at(v.span(), message);
                None
            }
            None => Some(x),
        }
    }
}

/// The checked components of a table in the order of `keys` (the group's); a key of
/// another group or form is a diagnostic at its place.
fn components(
    d: &mut Diagnostics,
    what: &str,
    entries: &[(&'static str, &Option<Spanned<f64>>)],
    keys: &[&str],
    form: &str,
    rule: Rule,
) -> Option<Vec<Option<f64>>> {
    let mut ok = true;
    for (key, value) in entries {
        if let Some(v) = value {
            if !keys.contains(key) {
                d.at(v.span(), foreign_message(what, key, form));
                ok = false;
            }
        }
    }
    let values: Vec<Option<f64>> = keys
        .iter()
        .map(|key| {
            let (_, value) = entries.iter().find(|(k, _)| k == key)?;
            let v = value.as_ref()?;
            let checked = rule.check(d, &format!("{what}.{key}"), v);
            ok &= checked.is_some();
            checked
        })
        .collect();
    ok.then_some(values)
}

fn twist_entries(t: &RawTwist) -> [(&'static str, &Option<Spanned<f64>>); 7] {
    [
        ("vx", &t.vx),
        ("vy", &t.vy),
        ("vz", &t.vz),
        ("omega", &t.omega),
        ("wx", &t.wx),
        ("wy", &t.wy),
        ("wz", &t.wz),
    ]
}

fn pose_entries(p: &RawPose) -> [(&'static str, &Option<Spanned<f64>>); 11] {
    [
        ("x", &p.x),
        ("y", &p.y),
        ("z", &p.z),
        ("theta", &p.theta),
        ("roll", &p.roll),
        ("pitch", &p.pitch),
        ("yaw", &p.yaw),
        ("qw", &p.qw),
        ("qx", &p.qx),
        ("qy", &p.qy),
        ("qz", &p.qz),
    ]
}
