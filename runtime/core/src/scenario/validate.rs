//! Turns the raw file into a validated [`Scenario`]: numbers, clock, law, tree, headings
//! (and, through `hosts`, the placement).
//!
//! Every check runs even after an earlier one failed (as far as its inputs are
//! known), so that one pass over a file reports all its semantic problems.

use super::error::{Diagnostics, ScenarioError};
use super::group::{Desired, FileGroup};
use super::hosts::{GATEWAY_PREFIX, check_hosts};
use super::magnitudes::{MIN_DT, Magnitude, within, zoh_alpha, zoh_tau};
use super::model::{Model, Parent, Reference, Scenario, Vehicle};
use super::plant::check_plants;
use super::raw::{RawDiscretization, RawLawKind, RawModel, RawScenario, RawVehicle};
use super::ros2::check_robots;
use super::supervision::{MONITOR, check_faults, check_supervision};
use crate::control::{Discretization, Law, LawKind};
use crate::plant::PlantSpec;
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};
use std::path::Path;
use toml::Spanned;

/// `law.alpha` when the file leaves it out: the paper's value (Example 1).
pub const DEFAULT_ALPHA: f64 = 0.6;
/// `monitor.tolerance` when the file leaves it out.
pub const DEFAULT_TOLERANCE: f64 = 1e-3;
/// The most steps a run may have (`(t_end - t0) / dt`), to bound memory.
pub const MAX_STEPS: u64 = 10_000_000;
/// The longest vehicle id (ids become service and file names).
pub const MAX_ID_LEN: usize = 64;
/// The longest scenario name.
pub const MAX_NAME_LEN: usize = 128;
/// The word that asks for the heading of eq. 30 (Theorem 3).
pub const NONHOLONOMIC: &str = "nonholonomic";
/// The parent id of the vehicles that follow the reference trajectory.
pub const REFERENCE: &str = "reference";

/// Relative tolerance on `(tf - t0) / dt` being a whole number.
const STEP_TOLERANCE: f64 = 1e-9;

/// Validates `raw` (parsed from `text`, read from `source`) into a [`Scenario`] on
/// the group `G` (the file's `group`, which the caller has read).
pub(crate) fn validate<G: FileGroup>(
    raw: RawScenario,
    text: &str,
    source: &Path,
) -> Result<Scenario<G>, ScenarioError> {
    let mut d = Diagnostics::new(text);

    let name = check_name(&mut d, &raw.name);
    let clock = check_clock(&mut d, &raw);
    let law = check_law(&mut d, &raw, clock);
    let reference = check_reference::<G>(&mut d, &raw);
    let tolerance = check_tolerance(&mut d, &raw);
    let vehicles = check_vehicles(&mut d, &raw.vehicles, reference.map(|r| r.twist));
    let ids: std::collections::HashSet<&str> = raw
        .vehicles
        .iter()
        .map(|v| v.get_ref().id.get_ref().as_str())
        .collect();
    let placement = check_hosts(&mut d, &raw);
    let hosts = placement
        .as_ref()
        .filter(|p| p.is_multi_host())
        .map(|p| p.hosts().to_vec());
    let faults = check_faults(
        &mut d,
        &raw.faults,
        &ids,
        hosts.as_deref(),
        clock.map(|c| (c.t0, c.t_end)),
    );
    let supervision = check_supervision(&mut d, raw.supervision.as_ref());
    let plants = check_plants::<G>(&mut d, raw.plant.as_ref(), &raw.vehicles);
    let robots = check_robots::<G>(&mut d, &raw.vehicles);

    if !d.is_empty() {
        return Err(d.into_error(source));
    }
    match (
        name,
        clock,
        law,
        reference,
        tolerance,
        vehicles,
        faults,
        supervision,
        placement,
        plants,
        robots,
    ) {
        (
            Some(name),
            Some(c),
            Some(law),
            Some(reference),
            Some(tolerance),
            Some((vehicles, order)),
            Some(faults),
            Some(supervision),
            Some(placement),
            Some(plants),
            Some(robots),
        ) => Ok(Scenario {
            name,
            source: source.to_path_buf(),
            t0: c.t0,
            tf: c.tf,
            t_end: c.t_end,
            dt: c.dt,
            steps_to_tf: c.steps_to_tf,
            steps_total: c.steps_total,
            law,
            reference,
            vehicles: vehicles
                .into_iter()
                .zip(plants)
                .zip(robots)
                .map(|((v, plant), ros2)| Vehicle {
                    ros2: ros2.map(|r| crate::plant::Ros2Robot {
                        max_twist: plant.is_limited().then_some(plant.max_twist),
                        ..r
                    }),
                    plant,
                    ..v
                })
                .collect(),
            order,
            tolerance,
            faults,
            supervision,
            placement,
        }),
        _ => {
            // Every `None` above comes with a diagnostic; this is only a safety net.
            d.general("internal error: the scenario was rejected without a reason");
            Err(d.into_error(source))
        }
    }
}

/// The value of a number key if it is finite; otherwise a diagnostic.
pub(super) fn finite(d: &mut Diagnostics, key: &str, value: &Spanned<f64>) -> Option<f64> {
    let v = *value.get_ref();
    if v.is_finite() {
        Some(v)
    } else {
        d.at(
            value.span(),
            format!("{key} = {v:?} is not a finite number"),
        );
        None
    }
}

/// The value of a number key if it is finite and > 0; otherwise a diagnostic.
fn positive(d: &mut Diagnostics, key: &str, value: &Spanned<f64>) -> Option<f64> {
    let v = finite(d, key, value)?;
    if v > 0.0 {
        Some(v)
    } else {
        d.at(
            value.span(),
            format!("{key} = {v:?} must be greater than 0"),
        );
        None
    }
}

fn check_name(d: &mut Diagnostics, name: &Spanned<String>) -> Option<String> {
    let n = name.get_ref();
    let ok_char = |c: char| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.');
    if n.is_empty() {
        d.at(name.span(), "name is empty");
        None
    } else if n.chars().count() > MAX_NAME_LEN {
        d.at(
            name.span(),
            format!("name is longer than {MAX_NAME_LEN} characters"),
        );
        None
    } else if let Some(c) = n.chars().find(|&c| !ok_char(c)) {
        d.at(
            name.span(),
            format!(
                "name {n:?} contains {c:?}; names may only use A-Z, a-z, 0-9, '_', '-' and '.'"
            ),
        );
        None
    } else if n.starts_with('.') {
        d.at(name.span(), format!("name {n:?} must not start with '.'"));
        None
    } else {
        Some(n.clone())
    }
}

#[derive(Debug, Clone, Copy)]
struct Clock {
    t0: f64,
    tf: f64,
    t_end: f64,
    dt: f64,
    steps_to_tf: u64,
    steps_total: u64,
}

fn check_clock(d: &mut Diagnostics, raw: &RawScenario) -> Option<Clock> {
    let t0 = time(d, "t0", &raw.t0);
    let tf = time(d, "tf", &raw.tf);
    let t_end = match &raw.t_end {
        Some(t) => time(d, "t_end", t),
        None => tf,
    };
    let dt = positive(d, "dt", &raw.dt).and_then(|dt| least_step(d, dt, raw.dt.span()));

    let (t0, tf) = (t0?, tf?);
    if tf <= t0 {
        d.at(
            raw.tf.span(),
            format!("tf = {tf:?} must be greater than t0 = {t0:?}"),
        );
        return None;
    }
    let t_end = t_end?;
    if let Some(t) = &raw.t_end {
        if t_end < tf {
            d.at(
                t.span(),
                format!("t_end = {t_end:?} must not be less than tf = {tf:?}"),
            );
            return None;
        }
    }
    let dt = dt?;

    let to_tf = whole_steps(d, "tf", raw.tf.span(), tf - t0, dt, raw.dt.span());
    let total = match &raw.t_end {
        // Too many steps to tf is too many to t_end: say it once.
        Some(_) if to_tf == Err(StepProblem::TooMany) => Err(StepProblem::TooMany),
        Some(t) => whole_steps(d, "t_end", t.span(), t_end - t0, dt, raw.dt.span()),
        None => to_tf,
    };
    let (steps_to_tf, steps_total) = (to_tf.ok()?, total.ok()?);
    Some(Clock {
        t0,
        tf,
        t_end,
        dt,
        steps_to_tf,
        steps_total,
    })
}

/// A time of the clock: finite and within [`MAX_TIME`](super::MAX_TIME).
fn time(d: &mut Diagnostics, key: &str, value: &Spanned<f64>) -> Option<f64> {
    let v = finite(d, key, value)?;
    within(d, key, value.span(), v, Magnitude::Time)
}

/// `dt` if it is at least [`MIN_DT`].
fn least_step(d: &mut Diagnostics, dt: f64, span: std::ops::Range<usize>) -> Option<f64> {
    if dt >= MIN_DT {
        return Some(dt);
    }
    d.at(
        span,
        format!(
            "dt = {dt:?} is out of bounds: a step must be at least {MIN_DT:e} s, so that \
             every computation of the run stays finite"
        ),
    );
    None
}

/// Why a horizon is not a usable number of steps (already reported).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum StepProblem {
    TooMany,
    NotWhole,
}

/// `n = (key - t0) / dt` if it is a whole number of at least 1 and at most [`MAX_STEPS`].
fn whole_steps(
    d: &mut Diagnostics,
    key: &str,
    key_span: std::ops::Range<usize>,
    length: f64,
    dt: f64,
    dt_span: std::ops::Range<usize>,
) -> Result<u64, StepProblem> {
    let ratio = length / dt;
    // Infinity is more than the limit too.
    if ratio.is_nan() || ratio > MAX_STEPS as f64 + 0.5 {
        d.at(
            dt_span,
            format!(
                "dt = {dt:?} gives ({key} - t0) / dt = {ratio:.6e} steps, more than the limit of {MAX_STEPS}"
            ),
        );
        return Err(StepProblem::TooMany);
    }
    let n = ratio.round();
    if (n * dt - length).abs() > STEP_TOLERANCE * length.abs().max(1.0) {
        d.at(
            key_span,
            format!("({key} - t0) / dt = {ratio:?} is not a whole number of steps of dt = {dt:?}"),
        );
        return Err(StepProblem::NotWhole);
    }
    if n < 1.0 {
        d.at(
            dt_span,
            format!("dt = {dt:?} is longer than {key} - t0 = {length:?}"),
        );
        return Err(StepProblem::NotWhole);
    }
    // In [1, MAX_STEPS] and integral: the conversion is exact.
    Ok(n as u64)
}

fn check_law(d: &mut Diagnostics, raw: &RawScenario, clock: Option<Clock>) -> Option<Law> {
    let law = raw.law.get_ref();
    let horizon = clock.map(|c| c.tf - c.t0);
    let kind = match law.kind.get_ref() {
        RawLawKind::Switching => LawKind::Switching,
        RawLawKind::OpenLoop => LawKind::OpenLoop,
        RawLawKind::Smooth => LawKind::Smooth,
        RawLawKind::Geodesic => LawKind::Geodesic,
    };
    let discretization = match law.discretization.as_ref().map(|s| *s.get_ref()) {
        None | Some(RawDiscretization::Zoh) => Discretization::Zoh,
        Some(RawDiscretization::Exact) => Discretization::Exact,
    };
    // The step over which a held gain must shrink the error after tf (zero-order hold
    // only, and only if the run goes on after tf).
    let zoh_dt = clock
        .filter(|c| discretization == Discretization::Zoh && c.steps_total > c.steps_to_tf)
        .map(|c| c.dt);
    let alpha = match &law.alpha {
        Some(a) => positive(d, "law.alpha", a)
            .and_then(|v| within(d, "law.alpha", a.span(), v, Magnitude::Gain)),
        None => Some(DEFAULT_ALPHA),
    };
    // The smooth law's gain after tf is 1 / tau, not alpha (checked with tau).
    if let (Some(alpha), Some(dt)) = (alpha, zoh_dt) {
        if kind != LawKind::Smooth {
            let (span, default) = match &law.alpha {
                Some(a) => (a.span(), false),
                None => (raw.law.span(), true),
            };
            zoh_alpha(d, span, alpha, default, dt);
        }
    }
    let tau = match (kind, &law.tau) {
        (LawKind::Smooth, Some(t)) => {
            let tau = positive(d, "law.tau", t);
            match (tau, horizon, zoh_dt) {
                (Some(tau), Some(h), _) if tau >= h => {
                    d.at(
                        t.span(),
                        format!("law.tau = {tau:?} must be less than tf - t0 = {h:?}"),
                    );
                    None
                }
                (Some(tau), _, Some(dt)) if !zoh_tau(d, t.span(), tau, dt) => None,
                _ => tau,
            }
        }
        (LawKind::Smooth, None) => {
            d.at(
                raw.law.span(),
                "law.tau is required by law.kind = \"smooth\" (eq. 24, 0 < tau < tf - t0)",
            );
            None
        }
        (_, Some(t)) => {
            d.at(t.span(), "law.tau is only used by law.kind = \"smooth\"");
            None
        }
        // Not used by the other laws.
        (_, None) => Some(0.0),
    };
    Some(Law {
        kind,
        alpha: alpha?,
        tau: tau?,
        discretization,
    })
}

fn check_reference<G: FileGroup>(d: &mut Diagnostics, raw: &RawScenario) -> Option<Reference<G>> {
    let r = raw.reference.get_ref();
    let pose = G::pose(d, "reference.pose", &r.pose);
    let twist = G::twist(d, "reference.twist", &r.twist);
    Some(Reference {
        pose: pose?,
        twist: twist?,
    })
}

fn check_tolerance(d: &mut Diagnostics, raw: &RawScenario) -> Option<f64> {
    match raw
        .monitor
        .as_ref()
        .and_then(|m| m.get_ref().tolerance.as_ref())
    {
        Some(t) => positive(d, "monitor.tolerance", t),
        None => Some(DEFAULT_TOLERANCE),
    }
}

/// What the per-vehicle checks learn, before the tree is known.
struct Checked<G> {
    label: String,
    parent: Option<Parent>,
    pose: Option<G>,
    desired: Option<Desired<G>>,
    model: Model,
}

type Tree<G> = (Vec<Vehicle<G>>, Vec<usize>);

fn check_vehicles<G: FileGroup>(
    d: &mut Diagnostics,
    raw: &[Spanned<RawVehicle>],
    reference_twist: Option<G::Tangent>,
) -> Option<Tree<G>> {
    if raw.is_empty() {
        d.general("no vehicles: a scenario needs at least one [[vehicles]] table");
        return None;
    }

    // Ids first (parents may name vehicles further down the file).
    let mut first: HashMap<&str, usize> = HashMap::new();
    let mut ids_ok = true;
    for (k, v) in raw.iter().enumerate() {
        let v = v.get_ref();
        let id = v.id.get_ref().as_str();
        ids_ok &= check_id(d, k, &v.id);
        match first.get(id) {
            Some(&j) => {
                let at = d.position(raw[j].get_ref().id.span().start);
                d.at(
                    v.id.span(),
                    format!(
                        "duplicate vehicle id {id:?} (first defined at line {})",
                        at.line
                    ),
                );
                ids_ok = false;
            }
            None => {
                first.insert(id, k);
            }
        }
    }

    let checked: Vec<Checked<G>> = raw
        .iter()
        .enumerate()
        .map(|(k, v)| check_vehicle(d, k, v.get_ref(), &first))
        .collect();

    let (order, depth) = tree_order(d, raw, &checked);

    // Resolve headings parents first, carrying each vehicle's steady-state twist
    // (Theorem 3: a child's parent moves with Ad_{e*^-1} of its own parent's twist).
    let n = raw.len();
    let mut desired: Vec<Option<G>> = vec![None; n];
    let mut steady: Vec<Option<G::Tangent>> = vec![None; n];
    let mut nonholonomic_heading = vec![false; n];
    for &k in &order {
        let c = &checked[k];
        let parent_steady = match c.parent {
            Some(Parent::Reference) => reference_twist,
            Some(Parent::Vehicle(j)) => steady[j],
            None => None,
        };
        let Some(spec) = c.desired else { continue };
        let e = match spec {
            Desired::Fixed(e) => Some(e),
            Desired::Nonholonomic { x, y } => {
                nonholonomic_heading[k] = true;
                parent_steady.map(|s| G::nonholonomic(x, y, s))
            }
        };
        let (Some(e), Some(s)) = (e, parent_steady) else {
            desired[k] = e;
            continue;
        };
        let raw_desired = raw[k].get_ref().desired.get_ref();
        // The adjoint-orbit control Ad_{e*^-1} xi_p (proof of Theorem 3).
        let own = e.adjoint_inv(s);
        if !e.is_finite() || !G::tangent_is_finite(own) {
            d.at(
                raw[k].get_ref().desired.span(),
                format!(
                    "{}: the desired configuration overflows in formation (its steady twist is not finite); use smaller numbers",
                    c.label
                ),
            );
            continue;
        }
        if c.model == Model::Unicycle {
            G::check_unicycle(d, &c.label, raw_desired, &e, s);
        }
        desired[k] = Some(e);
        steady[k] = Some(own);
    }

    if !ids_ok || !d.is_empty() {
        return None;
    }
    let vehicles: Option<Vec<Vehicle<G>>> = raw
        .iter()
        .zip(checked)
        .enumerate()
        .map(|(k, (v, c))| {
            Some(Vehicle {
                id: v.get_ref().id.get_ref().clone(),
                parent: c.parent?,
                pose: c.pose?,
                desired: desired[k]?,
                nonholonomic_heading: nonholonomic_heading[k],
                model: c.model,
                depth: depth[k]?,
                plant: PlantSpec::default(),
                ros2: None,
            })
        })
        .collect();
    Some((vehicles?, order))
}

/// Whether `id` can name a vehicle (and a service and a file); a diagnostic if not.
fn check_id(d: &mut Diagnostics, k: usize, id: &Spanned<String>) -> bool {
    let s = id.get_ref();
    let ok_char = |c: char| c.is_ascii_alphanumeric() || matches!(c, '_' | '-');
    let problem = if s.is_empty() {
        Some(format!("vehicle #{}: id is empty", k + 1))
    } else if s == REFERENCE {
        Some(format!(
            "vehicle #{}: id \"{REFERENCE}\" is reserved for the reference trajectory",
            k + 1
        ))
    } else if s == MONITOR {
        Some(format!(
            "vehicle #{}: id \"{MONITOR}\" is reserved for the monitor process",
            k + 1
        ))
    } else if s.starts_with(GATEWAY_PREFIX) {
        Some(format!(
            "vehicle #{}: id {s:?} starts with \"{GATEWAY_PREFIX}\", which is reserved for the per-host gateway agents (\"{GATEWAY_PREFIX}<host>\")",
            k + 1
        ))
    } else if s.chars().count() > MAX_ID_LEN {
        Some(format!(
            "vehicle #{}: id {s:?} is longer than {MAX_ID_LEN} characters",
            k + 1
        ))
    } else {
        s.chars().find(|&c| !ok_char(c)).map(|c| {
            format!(
                "vehicle #{}: id {s:?} contains {c:?}; ids may only use A-Z, a-z, 0-9, '_' and '-'",
                k + 1
            )
        })
    };
    match problem {
        Some(p) => {
            d.at(id.span(), p);
            false
        }
        None => true,
    }
}

fn check_vehicle<G: FileGroup>(
    d: &mut Diagnostics,
    k: usize,
    v: &RawVehicle,
    first: &HashMap<&str, usize>,
) -> Checked<G> {
    let id = v.id.get_ref();
    let label = if id.is_empty() {
        format!("vehicle #{}", k + 1)
    } else {
        format!("vehicle {id:?}")
    };
    let prefix = format!("{label}: ");

    let p = v.parent.get_ref().as_str();
    let parent = if p == REFERENCE {
        Some(Parent::Reference)
    } else {
        match first.get(p) {
            Some(&j) if j == k => {
                d.at(
                    v.parent.span(),
                    format!("{label} is its own parent (parent = {p:?})"),
                );
                None
            }
            Some(&j) => Some(Parent::Vehicle(j)),
            None => {
                d.at(
                    v.parent.span(),
                    format!(
                        "{label}: parent {p:?} is neither \"{REFERENCE}\" nor the id of a vehicle"
                    ),
                );
                None
            }
        }
    };

    let pose = G::pose(d, &format!("{prefix}pose"), &v.pose);
    let desired = G::desired(d, &format!("{prefix}desired"), &v.desired);
    let model = match v.model.as_ref() {
        None => Model::Holonomic,
        Some(m) => match m.get_ref() {
            RawModel::Holonomic => Model::Holonomic,
            RawModel::Unicycle if G::PLANAR => Model::Unicycle,
            RawModel::Unicycle => {
                d.at(
                    m.span(),
                    format!(
                        "{label}: model = \"unicycle\" is planar (eq. 6, Theorem 3) and not available with group = \"{}\"; use model = \"holonomic\"",
                        G::KIND.key()
                    ),
                );
                Model::Holonomic
            }
        },
    };
    Checked {
        label,
        parent,
        pose,
        desired,
        model,
    }
}

/// Parents before children, as close to file order as the tree allows (at each
/// step the earliest vehicle whose parent is placed), and each vehicle's depth.
/// Vehicles that cannot be reached from the reference are left out; parent cycles
/// among them get a diagnostic naming their vehicles.
fn tree_order<G>(
    d: &mut Diagnostics,
    raw: &[Spanned<RawVehicle>],
    checked: &[Checked<G>],
) -> (Vec<usize>, Vec<Option<usize>>) {
    let n = checked.len();
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut ready = BinaryHeap::new();
    for (k, c) in checked.iter().enumerate() {
        match c.parent {
            Some(Parent::Reference) => ready.push(Reverse(k)),
            Some(Parent::Vehicle(j)) => children[j].push(k),
            None => {}
        }
    }
    let mut order = Vec::with_capacity(n);
    let mut depth: Vec<Option<usize>> = vec![None; n];
    while let Some(Reverse(k)) = ready.pop() {
        depth[k] = Some(match checked[k].parent {
            Some(Parent::Vehicle(j)) => depth[j].map_or(1, |dj| dj + 1),
            _ => 1,
        });
        order.push(k);
        for &c in &children[k] {
            ready.push(Reverse(c));
        }
    }

    // What is left hangs off a vehicle with a bad parent, or sits on a cycle.
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        New,
        OnPath,
        Done,
    }
    let mut mark: Vec<Mark> = depth
        .iter()
        .map(|dk| if dk.is_some() { Mark::Done } else { Mark::New })
        .collect();
    for start in 0..n {
        let mut path = Vec::new();
        let mut cur = start;
        loop {
            match mark[cur] {
                Mark::Done => break,
                Mark::OnPath => {
                    let from = path.iter().position(|&p| p == cur).unwrap_or(0);
                    report_cycle(d, raw, &path[from..]);
                    break;
                }
                Mark::New => {
                    mark[cur] = Mark::OnPath;
                    path.push(cur);
                    match checked[cur].parent {
                        Some(Parent::Vehicle(j)) => cur = j,
                        _ => break,
                    }
                }
            }
        }
        for p in path {
            mark[p] = Mark::Done;
        }
    }
    (order, depth)
}

/// `cycle` lists vehicles each followed by its parent (the last one's parent is the first).
fn report_cycle(d: &mut Diagnostics, raw: &[Spanned<RawVehicle>], cycle: &[usize]) {
    let Some(start) = cycle
        .iter()
        .enumerate()
        .min_by_key(|(_, k)| **k)
        .map(|(i, _)| i)
    else {
        return;
    };
    let rotated: Vec<usize> = cycle[start..]
        .iter()
        .chain(&cycle[..start])
        .copied()
        .collect();
    let id = |k: usize| format!("{:?}", raw[k].get_ref().id.get_ref());
    let mut chain: Vec<String> = rotated.iter().map(|&k| id(k)).collect();
    chain.push(id(rotated[0]));
    d.at(
        raw[rotated[0]].get_ref().parent.span(),
        format!(
            "parent cycle {} (each arrow points to the parent): the vehicles must form a tree rooted at \"{REFERENCE}\"",
            chain.join(" -> ")
        ),
    );
}
