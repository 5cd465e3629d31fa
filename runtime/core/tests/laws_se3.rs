//! The laws on SE(3), from the same generic code as on SE(2) (the paper's Remark 5):
//! on Example 3's tree in space, with the reference on a climbing helix and vehicles
//! starting with roll and pitch errors, every law x discretization reaches e* at tf
//! (the `exact` discretization to rounding, the zero-order hold by the miss its
//! Lie-bracket defect predicts, eq. 24 by design only asymptotically); and the
//! geodesic law attains the closed-form minimum of cost (9), which the paper's
//! screw motion exceeds exactly when the offset has a part across the rotation axis.
//!
//! Trees are built in code and run by the simulator's loop written over the group
//! (`closed_loop`), which on SE(2) reproduces `simulate` bit for bit.

mod closed_loop;

use closed_loop::{Run, Vehicle, run};
use formation_core::control::{Controller, Discretization, Law, LawKind, Timing};
use formation_core::scenario::{AnyScenario, load_any};
use formation_core::sim::simulate;
use formation_lie::{Se2, Se3, Twist, Twist3};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_3, FRAC_PI_6};

const TF: f64 = 5.0;
const ALPHA: f64 = 0.6;
const TAU: f64 = 0.5;

/// The reference's body twist: forward at 1, climbing at 0.2, turning at -0.15 about
/// its z axis (a helix about the world's vertical).
fn helix() -> Twist3 {
    Twist3::new([1.0, 0.0, 0.2], [0.0, 0.0, -0.15])
}

/// The reference at the origin, heading pi/3 (as in the paper's examples).
fn reference() -> Se3 {
    Se3::new([0.0; 3], 0.0, 0.0, FRAC_PI_3)
}

/// The paper's Example 3 tree (reference -> v1 -> {v2, v3}, v3 -> v4) in space: every
/// vehicle starts off its parent's plane with roll and pitch errors, and the desired
/// configurations have heights and attitudes of their own.
fn helix_tree() -> Vec<Vehicle<Se3>> {
    let vehicle = |parent, pose, desired| Vehicle {
        parent,
        pose,
        desired,
    };
    vec![
        vehicle(
            0,
            Se3::new([1.0, -6.0, 0.5], 0.3, -0.2, 0.0),
            Se3::new([-1.0, 1.0, 0.5], 0.0, 0.0, 0.2),
        ),
        vehicle(
            1,
            Se3::new([-2.0, 15.0, -1.0], -0.4, 0.25, -FRAC_PI_2),
            Se3::new([-1.0, 1.0, 0.0], 0.1, 0.0, 0.0),
        ),
        vehicle(
            1,
            Se3::new([-10.0, 8.0, 2.0], 0.5, 0.35, FRAC_PI_3),
            Se3::new([-1.0, -1.0, -0.3], 0.0, 0.1, -0.3),
        ),
        vehicle(
            3,
            Se3::new([-15.0, 0.0, -2.0], -0.25, -0.45, FRAC_PI_6),
            Se3::new([-2.0, 0.0, 0.0], 0.0, 0.0, 0.0),
        ),
    ]
}

fn law(kind: LawKind, discretization: Discretization) -> Law {
    Law {
        kind,
        alpha: ALPHA,
        tau: TAU,
        discretization,
    }
}

fn timing(dt: f64) -> Timing {
    Timing {
        t0: 0.0,
        tf: TF,
        dt,
        steps_to_tf: (TF / dt).round() as u64,
    }
}

/// The helix tree under `kind`, run to `t_end`.
fn helix_run(kind: LawKind, discretization: Discretization, dt: f64, t_end: f64) -> Run<Se3> {
    let steps = (t_end / dt).round() as u64;
    run(
        reference(),
        helix(),
        &helix_tree(),
        law(kind, discretization),
        timing(dt),
        steps,
    )
}

/// The Lie bracket `vee(hat(a) hat(b) - hat(b) hat(a))` of se(3).
fn bracket(a: Twist3, b: Twist3) -> Twist3 {
    let (x, y) = (a.hat(), b.hat());
    let m: [[f64; 4]; 4] = std::array::from_fn(|r| {
        std::array::from_fn(|c| (0..4).map(|k| x[r][k] * y[k][c] - y[r][k] * x[k][c]).sum())
    });
    Twist3::vee(&m)
}

/// `L0 = log(e* e(t0)^-1)`, the plan of eq. 20.
fn plan(r: &Run<Se3>, k: usize) -> Twist3 {
    r.vehicles[k]
        .desired
        .compose(&r.relative(k, 0).inverse())
        .log()
}

/// The laws meant to land on e* at tf (all but eq. 24).
const FINITE_TIME_LAWS: [LawKind; 3] = [LawKind::Switching, LawKind::OpenLoop, LawKind::Geodesic];

#[test]
fn exact_discretization_lands_on_e_star_at_tf_on_se3() {
    for kind in FINITE_TIME_LAWS {
        for dt in [0.1, 0.01] {
            let r = helix_run(kind, Discretization::Exact, dt, 6.0);
            for k in 0..r.vehicles.len() {
                let (start, end) = (r.error(k, 0), r.terminal_error(k));
                assert!(start > 0.5, "{kind:?} v{}: starts at {start}", k + 1);
                assert!(end < 1e-9, "{kind:?} dt = {dt} v{}: terminal {end}", k + 1);
            }
        }
    }
}

/// The zero-order hold's miss at tf, to leading order in dt, from the last hold.
///
/// Over the last step the relative configuration moves as
/// `e_N = exp(-X) e exp(Ad_{e^-1} X + Y) = exp(-X) exp(X + Ad_e Y) e`, with
/// `X = xi_j dt` the parent's motion and `Y` the law's correction; by
/// Baker-Campbell-Hausdorff `exp(-X) exp(X + Z) = exp(Z - [X, Z] / 2 + O(dt^3))`.
/// - eq. 21: `Ad_e Y = log(e* e^-1) = L`, so `e_N = exp(-[X, L] / 2) e*` and the
///   error is `|Ad_{e*^-1} [X, L]| / 2`;
/// - geodesic: `Y = g = geodesic_log(e, e*)`, so that
///   `e*^-1 e_N = exp(g - log(e^-1 e*) - [Ad_{e^-1} X, g] / 2)`: the bracket and the
///   second-order gap between the geodesic's log and the group's (both O(dt^2) at
///   one step from tf).
fn last_hold_miss(r: &Run<Se3>, k: usize, kind: LawKind) -> f64 {
    let n = r.timing.steps_to_tf as usize;
    let (d, e) = (r.vehicles[k].desired, r.relative(k, n - 1));
    let x = r.twists[r.vehicles[k].parent][n - 1] * r.timing.dt;
    match kind {
        LawKind::Switching => {
            let l = d.compose(&e.inverse()).log();
            d.adjoint_inv(bracket(x, l) * 0.5).norm()
        }
        LawKind::Geodesic => {
            let g = e.geodesic_log(&d);
            (g - e.between(&d).log() - bracket(e.adjoint_inv(x), g) * 0.5).norm()
        }
        _ => unreachable!("feedback laws only"),
    }
}

#[test]
fn feedback_laws_under_zoh_miss_by_the_last_holds_bracket_on_se3() {
    for kind in [LawKind::Switching, LawKind::Geodesic] {
        for dt in [0.01, 0.005] {
            let r = helix_run(kind, Discretization::Zoh, dt, 6.0);
            for k in 0..r.vehicles.len() {
                let (miss, predicted) = (r.terminal_error(k), last_hold_miss(&r, k, kind));
                assert!(
                    (miss / predicted - 1.0).abs() < 1e-2,
                    "{kind:?} dt = {dt} v{}: miss {miss:e}, predicted {predicted:e}",
                    k + 1
                );
                assert!(miss < 1e-3, "{kind:?} dt = {dt} v{}: {miss}", k + 1);
            }
        }
    }
}

#[test]
fn open_loop_under_zoh_misses_by_the_sum_of_its_holds_brackets_on_se3() {
    // Eq. 20 never looks at the state again: every step adds the hold's defect
    // exp(-X) exp(X + c dt) = exp(c dt - [X, c dt] / 2), which the rest of the plan
    // carries to tf by Ad_{exp(c (tf - t_{i+1}))}; the miss is O(dt).
    for dt in [0.01, 0.005] {
        let r = helix_run(LawKind::OpenLoop, Discretization::Zoh, dt, 6.0);
        let n = r.timing.steps_to_tf as usize;
        for k in 0..r.vehicles.len() {
            let c = plan(&r, k) * (1.0 / TF);
            let defects = (0..n).fold(Twist3::ZERO, |sum, i| {
                let x = r.twists[r.vehicles[k].parent][i] * dt;
                let carry = Se3::exp(c * (TF - (i + 1) as f64 * dt));
                sum + carry.adjoint(bracket(x, c * dt) * -0.5)
            });
            let predicted = r.vehicles[k].desired.adjoint_inv(defects).norm();
            let miss = r.terminal_error(k);
            assert!(
                (miss / predicted - 1.0).abs() < 1e-2,
                "dt = {dt} v{}: miss {miss:e}, predicted {predicted:e}",
                k + 1
            );
        }
    }
}

/// Eq. 24's error at tf by design: it plans for tf + tau, so
/// `e* e(tf)^-1 = exp(s L0)` with `s = tau / (tf - t0 + tau)`, and the error is
/// `|log(e*^-1 exp(-s L0) e*)|`.
fn smooth_residual(r: &Run<Se3>, k: usize) -> f64 {
    let d = r.vehicles[k].desired;
    let s = TAU / (TF + TAU);
    d.inverse()
        .compose(&Se3::exp(plan(r, k) * -s))
        .compose(&d)
        .log()
        .norm()
}

#[test]
fn smooth_law_leaves_its_planned_residual_at_tf_and_decays_after_on_se3() {
    let dt = 0.01;
    let exact = helix_run(LawKind::Smooth, Discretization::Exact, dt, 8.0);
    let tf = exact.timing.steps_to_tf as usize;
    let last = exact.poses[0].len() - 1;
    for k in 0..exact.vehicles.len() {
        let residual = smooth_residual(&exact, k);
        let at_tf = exact.terminal_error(k);
        assert!(residual > 0.1, "v{}: residual {residual}", k + 1);
        assert!(
            (at_tf - residual).abs() < 1e-9 * residual,
            "v{}: {at_tf} vs {residual}",
            k + 1
        );
        // After tf the error log shrinks by exp(-dt / tau) per step (eq. 22, gain 1/tau).
        for step in [tf + 50, tf + 150, last] {
            let expected = at_tf * (-((step - tf) as f64) * dt / TAU).exp();
            let got = exact.error(k, step);
            assert!(
                (got - expected).abs() < 1e-9 * at_tf,
                "v{} step {step}: {got} vs {expected}",
                k + 1
            );
        }
    }
    // The zero-order hold approaches the same residual at first order in dt, and
    // decays after tf at the held rate.
    let zoh = |dt| helix_run(LawKind::Smooth, Discretization::Zoh, dt, 8.0);
    let (coarse, fine) = (zoh(0.01), zoh(0.005));
    for k in 0..coarse.vehicles.len() {
        let residual = smooth_residual(&coarse, k);
        let gap = |r: &Run<Se3>| (r.terminal_error(k) - residual).abs();
        let ratio = gap(&coarse) / gap(&fine);
        assert!((1.8..2.2).contains(&ratio), "v{}: gap ratio {ratio}", k + 1);
        let (at_tf, end) = (coarse.terminal_error(k), coarse.error(k, last));
        // Held over a step, eq. 22's twist shrinks the error log by 1 - dt / tau.
        let held = at_tf * (1.0 - 0.01 / TAU).powi((last - tf) as i32);
        assert!(
            (end / held - 1.0).abs() < 2e-2,
            "v{}: {end} at t = 8 from {at_tf}, expected {held}",
            k + 1
        );
    }
}

#[test]
fn geodesic_moves_on_the_chord_and_the_rotations_geodesic_on_se3() {
    let r = helix_run(LawKind::Geodesic, Discretization::Exact, 0.01, TF);
    let n = r.timing.steps_to_tf as usize;
    for k in 0..r.vehicles.len() {
        let (e0, d) = (r.relative(k, 0), r.vehicles[k].desired);
        let turn = e0.between(&d).rotation_log();
        for step in 0..=n {
            let e = r.relative(k, step);
            let u = step as f64 / n as f64;
            let on_chord: [f64; 3] = std::array::from_fn(|i| e0.p[i] + u * (d.p[i] - e0.p[i]));
            let off = (0..3).map(|i| (e.p[i] - on_chord[i]).powi(2)).sum::<f64>();
            let rotation = e0.compose(&Se3::exp(Twist3::new([0.0; 3], turn.map(|c| u * c))));
            let twist = rotation.between(&e).rotation_log();
            let off_turn = twist.iter().map(|c| c * c).sum::<f64>();
            assert!(
                off.sqrt() < 1e-9 && off_turn.sqrt() < 1e-9,
                "v{} step {step}: {} off the chord, {} off the rotation",
                k + 1,
                off.sqrt(),
                off_turn.sqrt()
            );
        }
    }
}

// ----- Cost (9): the geodesic's closed form against the paper's screw motion -----

/// One vehicle at `initial` relative to the reference (on `parent_twist`), driven
/// to `desired` by `kind`; its cost (9).
fn cost(
    (initial, desired): (Se3, Se3),
    parent_twist: Twist3,
    kind: LawKind,
    discretization: Discretization,
    dt: f64,
) -> f64 {
    let vehicle = Vehicle {
        parent: 0,
        pose: reference().compose(&initial),
        desired,
    };
    let t = timing(dt);
    let r = run(
        reference(),
        parent_twist,
        &[vehicle],
        law(kind, discretization),
        t,
        t.steps_to_tf,
    );
    let miss = r.terminal_error(0);
    assert!(
        miss < 1e-3,
        "{kind:?} {discretization:?}: {miss} from e* at tf"
    );
    r.cost(0)
}

const DISCRETIZATIONS: [Discretization; 2] = [Discretization::Zoh, Discretization::Exact];

fn squared(v: [f64; 3]) -> f64 {
    v.iter().map(|c| c * c).sum()
}

/// The geodesic's cost `(|dp|^2 + phi^2) / (2T)`, phi the angle of `R_e(t0)^T R*`.
fn geodesic_closed_form(initial: &Se3, desired: &Se3) -> f64 {
    let dp: [f64; 3] = std::array::from_fn(|i| desired.p[i] - initial.p[i]);
    (squared(dp) + squared(initial.between(desired).rotation_log())) / (2.0 * TF)
}

/// The paper's screw motion `e(t) = exp(c t) e0`, `c = L / T` with `L = log(e* e0^-1)`:
/// the relative position turns about the screw axis at a constant speed
/// `|c_w x p0 + c_v|` and the rotation at `|c_w|`, so (9) is
/// `(|L_w x p0 + L_v|^2 + |L_w|^2) / (2T)`.
fn screw_closed_form(initial: &Se3, desired: &Se3) -> f64 {
    let l = desired.compose(&initial.inverse()).log();
    let (w, p) = (l.w, initial.p);
    let wxp = [
        w[1] * p[2] - w[2] * p[1],
        w[2] * p[0] - w[0] * p[2],
        w[0] * p[1] - w[1] * p[0],
    ];
    let speed: [f64; 3] = std::array::from_fn(|i| wxp[i] + l.v[i]);
    (squared(speed) + squared(w)) / (2.0 * TF)
}

/// Starts with roll and pitch errors, and offsets with a part across the rotation axis.
fn crossing_cases() -> Vec<(Se3, Se3)> {
    vec![
        (
            Se3::new([-4.0, 4.0, 1.5], 0.4, -0.3, 0.2),
            Se3::new([-1.0, 2.0, 0.5], 0.0, 0.0, 0.0),
        ),
        (
            Se3::new([5.0, -5.0, -2.0], -0.6, 0.5, FRAC_PI_2),
            Se3::new([-1.0, -2.0, 0.0], 0.1, 0.0, -0.2),
        ),
    ]
}

/// Offsets along the rotation axis (then the screw is the geodesic), zero offset,
/// and no rotation.
fn aligned_cases() -> Vec<(&'static str, Se3, Se3)> {
    let initial = Se3::new([-4.0, 4.0, 1.5], 0.4, -0.3, 0.2);
    let n = (0.09f64 + 0.25 + 0.64).sqrt();
    let axis = [0.3 / n, -0.5 / n, 0.8 / n];
    let turned = initial.compose(&Se3::exp(Twist3::new([0.0; 3], axis.map(|c| 0.8 * c))));
    let axis_in_parent = initial.rotate(axis);
    let along: [f64; 3] = std::array::from_fn(|i| initial.p[i] + 2.0 * axis_in_parent[i]);
    let moved = [initial.p[0] + 3.0, initial.p[1] - 1.0, initial.p[2] + 0.5];
    vec![
        ("along the axis", initial, turned.with_translation(along)),
        ("zero offset", initial, turned.with_translation(initial.p)),
        ("no rotation", initial, initial.with_translation(moved)),
    ]
}

#[test]
fn geodesic_cost_tends_to_its_closed_form_on_se3() {
    let dts = [0.01, 0.005, 0.0025];
    for case in crossing_cases() {
        let closed = geodesic_closed_form(&case.0, &case.1);
        let gap = |j: f64| (j - closed).abs() / closed;
        for discretization in DISCRETIZATIONS {
            let costs = |parent_twist| -> Vec<f64> {
                dts.iter()
                    .map(|&dt| cost(case, parent_twist, LawKind::Geodesic, discretization, dt))
                    .collect()
            };
            // The relative motion alone (parent at rest): O(dt^2), from the one-step
            // logs of a path whose body twist turns.
            let at_rest = costs(Twist3::ZERO);
            for w in at_rest.windows(2) {
                let ratio = gap(w[0]) / gap(w[1]);
                assert!(
                    (3.6..4.4).contains(&ratio),
                    "{discretization:?} at rest: {at_rest:?} vs {closed}"
                );
            }
            assert!(gap(at_rest[2]) < 1e-6, "{discretization:?}: {at_rest:?}");
            // Under the helix the cost samples the feed-forward Ad_{e^-1} xi_j at the
            // start of each step, which adds a first-order term; Richardson's
            // 2 J(dt/2) - J(dt) removes it and leaves O(dt^2).
            let helix = costs(helix());
            let ratio = gap(helix[0]) / gap(helix[1]);
            assert!(
                (1.8..2.2).contains(&ratio),
                "{discretization:?} helix: {helix:?} vs {closed}"
            );
            let (r0, r1) = (2.0 * helix[1] - helix[0], 2.0 * helix[2] - helix[1]);
            let ratio = gap(r0) / gap(r1);
            assert!(
                (3.0..5.0).contains(&ratio),
                "{discretization:?} helix, extrapolated: {r0} {r1} vs {closed}"
            );
            assert!(gap(r1) < 1e-5, "{discretization:?} helix: {r1} vs {closed}");
        }
    }
}

#[test]
fn the_papers_law_costs_more_when_the_offset_crosses_the_rotation_axis_on_se3() {
    for case in crossing_cases() {
        let (geodesic, screw) = (
            geodesic_closed_form(&case.0, &case.1),
            screw_closed_form(&case.0, &case.1),
        );
        assert!(
            screw > geodesic * 1.001,
            "screw {screw} vs geodesic {geodesic}"
        );
        for discretization in DISCRETIZATIONS {
            // At rest both discretizations follow the screw's one-parameter subgroup
            // exactly.
            let paper = cost(case, Twist3::ZERO, LawKind::Switching, discretization, 0.01);
            assert!(
                (paper - screw).abs() < 1e-9 * screw,
                "{discretization:?} at rest: {paper} vs {screw}"
            );
            for parent_twist in [Twist3::ZERO, helix()] {
                let p = cost(
                    case,
                    parent_twist,
                    LawKind::Switching,
                    discretization,
                    0.005,
                );
                let g = cost(case, parent_twist, LawKind::Geodesic, discretization, 0.005);
                assert!(
                    p - g > 0.5 * (screw - geodesic),
                    "{discretization:?} {parent_twist:?}: paper {p} vs geodesic {g}"
                );
            }
        }
    }
}

#[test]
fn both_laws_cost_the_same_when_the_offset_lies_along_the_rotation_axis_on_se3() {
    for (case, initial, desired) in aligned_cases() {
        let closed = geodesic_closed_form(&initial, &desired);
        assert!(
            (screw_closed_form(&initial, &desired) - closed).abs() < 1e-12 * closed,
            "{case}: the closed forms differ"
        );
        for discretization in DISCRETIZATIONS {
            for parent_twist in [Twist3::ZERO, helix()] {
                let j = |kind, dt| cost((initial, desired), parent_twist, kind, discretization, dt);
                let difference = |dt| {
                    let (p, g) = (j(LawKind::Switching, dt), j(LawKind::Geodesic, dt));
                    (p - g).abs() / g
                };
                let coarse = difference(0.01);
                if discretization == Discretization::Exact || parent_twist == Twist3::ZERO {
                    // The two laws put the vehicle on the same points.
                    assert!(coarse < 1e-9, "{case} {discretization:?}: {coarse:e}");
                } else {
                    // The holds leave the common path by O(dt^2), where the two
                    // feedbacks differ: so do the costs.
                    let ratio = coarse / difference(0.005);
                    assert!(
                        coarse < 1e-6 && (coarse < 1e-12 || (3.5..4.5).contains(&ratio)),
                        "{case} zoh helix: {coarse:e}, ratio {ratio}"
                    );
                }
                if parent_twist == Twist3::ZERO {
                    let g = j(LawKind::Geodesic, 0.01);
                    assert!(
                        (g - closed).abs() < 1e-9 * closed,
                        "{case} {discretization:?}: {g} vs {closed}"
                    );
                }
            }
        }
    }
}

// ----- One law for both groups -----

fn planar_twist(xi: Twist) -> Twist3 {
    Twist3::new([xi.vx, xi.vy, 0.0], [0.0, 0.0, xi.omega])
}

fn planar_pose(g: Se2) -> Se3 {
    Se3::new([g.x, g.y, 0.0], 0.0, 0.0, g.theta())
}

#[test]
fn the_se3_laws_restricted_to_the_plane_are_the_se2_laws() {
    let (parent, own) = (Se2::new(0.5, 0.3, 1.0), Se2::new(-2.0, 3.0, -0.4));
    let (desired, initial) = (Se2::new(-1.5, 1.2, 0.2), Se2::new(-4.0, 4.0, 2.0));
    let parent_twist = Twist::new(1.0, 0.1, -0.15);
    for kind in [
        LawKind::Switching,
        LawKind::OpenLoop,
        LawKind::Smooth,
        LawKind::Geodesic,
    ] {
        for discretization in [Discretization::Zoh, Discretization::Exact] {
            let law = law(kind, discretization);
            let plane = Controller::new(law, timing(0.01), desired, initial);
            let space = Controller::new(
                law,
                timing(0.01),
                planar_pose(desired),
                planar_pose(initial),
            );
            for step in [0, 250, 499, 500, 700] {
                let a = planar_twist(plane.twist(step, &own, &parent, parent_twist));
                let b = space.twist(
                    step,
                    &planar_pose(own),
                    &planar_pose(parent),
                    planar_twist(parent_twist),
                );
                assert!(
                    (a - b).norm() < 1e-12 * a.norm().max(1.0),
                    "{kind:?} {discretization:?} step {step}: {a:?} vs {b:?}"
                );
            }
        }
    }
}

fn bits(g: Se2, xi: Twist) -> [u64; 7] {
    [g.cos, g.sin, g.x, g.y, xi.vx, xi.vy, xi.omega].map(f64::to_bits)
}

#[test]
fn the_generic_loop_on_se2_is_the_simulator() {
    let folder = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let mut checked = 0;
    for entry in std::fs::read_dir(folder).unwrap() {
        let path = entry.unwrap().path();
        let s = match load_any(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display())) {
            AnyScenario::Se2(s) => s,
            // Compared here on SE(2); SE(3) files are run by runtime/record/tests/sim_se3.rs.
            AnyScenario::Se3(_) => continue,
        };
        if s.has_plants() {
            continue; // vehicles with bodies: tests/plant.rs
        }
        let vehicles: Vec<Vehicle<Se2>> = s
            .vehicles
            .iter()
            .map(|v| Vehicle {
                parent: v.parent.agent(),
                pose: v.pose,
                desired: v.desired,
            })
            .collect();
        let ours = run(
            s.reference.pose,
            s.reference.twist,
            &vehicles,
            s.law,
            s.timing(),
            s.steps_total,
        );
        let theirs = simulate(&s);
        for (agent, states) in theirs.agents().enumerate() {
            for (step, state) in states.iter().enumerate() {
                assert_eq!(
                    bits(ours.poses[agent][step], ours.twists[agent][step]),
                    bits(state.pose, state.twist),
                    "{} agent {agent} step {step}",
                    path.display()
                );
            }
        }
        checked += 1;
    }
    assert!(checked >= 5, "only {checked} scenario files");
}
