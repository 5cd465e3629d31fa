//! The laws reproduce the paper's claims and closed forms: finite-time arrival at
//! e* (eq. 20-24), the O(dt^2) miss of the zero-order hold, the exact
//! discretization's rounding-level arrival, the cost of the paper's screw motion
//! against the straight-line minimiser, and the directed tree (eq. 25).
//!
//! Scenarios are built in code from the paper's Example 1 data so that these tests
//! exercise the maths alone (the file format has its own tests).

#![allow(clippy::needless_range_loop)] // k indexes several per-vehicle arrays at once

use formation_core::control::kinematics::formation_error;
use formation_core::control::{Discretization, Law, LawKind};
use formation_core::scenario::{Model, Parent, Reference, Scenario, Vehicle};
use formation_core::sim::simulate;
use formation_core::trajectory::Trajectory;
use formation_lie::{Se2, Twist, wrap_angle};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_3};

fn vehicle(id: &str, parent: Parent, pose: Se2, desired: Se2, depth: usize) -> Vehicle<Se2> {
    Vehicle {
        id: id.into(),
        parent,
        pose,
        desired,
        nonholonomic_heading: false,
        model: Model::Holonomic,
        depth,
        plant: Default::default(),
        ros2: None,
    }
}

/// The paper's Example 1 (t0 = 0, tf = 5, alpha = 0.6) with the given law and step.
fn example_1(kind: LawKind, discretization: Discretization, dt: f64, t_end: f64) -> Scenario<Se2> {
    let vehicles = vec![
        vehicle(
            "v1",
            Parent::Reference,
            Se2::new(-4.0, 4.0, 0.0),
            Se2::new(-1.0, 2.0, 0.0),
            1,
        ),
        vehicle(
            "v2",
            Parent::Reference,
            Se2::new(5.0, -5.0, FRAC_PI_2),
            Se2::new(-1.0, -2.0, 0.0),
            1,
        ),
    ];
    scenario("paper-example-1", kind, discretization, dt, t_end, vehicles)
}

/// The paper's Example 3 tree: v1 under the reference, v2 and v3 under v1, v4 under v3.
/// Desired configurations are made non-identity here to exercise composition.
fn example_3_tree(discretization: Discretization, dt: f64) -> Scenario<Se2> {
    let vehicles = vec![
        vehicle(
            "v1",
            Parent::Reference,
            Se2::new(1.0, -6.0, 0.0),
            Se2::new(-1.0, 1.0, 0.2),
            1,
        ),
        vehicle(
            "v2",
            Parent::Vehicle(0),
            Se2::new(-2.0, 15.0, -FRAC_PI_2),
            Se2::new(-1.0, 1.0, 0.0),
            2,
        ),
        vehicle(
            "v3",
            Parent::Vehicle(0),
            Se2::new(-10.0, 8.0, FRAC_PI_3),
            Se2::new(-1.0, -1.0, -0.3),
            2,
        ),
        vehicle(
            "v4",
            Parent::Vehicle(2),
            Se2::new(-15.0, 0.0, FRAC_PI_3 / 2.0),
            Se2::new(-2.0, 0.0, 0.0),
            3,
        ),
    ];
    scenario(
        "tree",
        LawKind::Switching,
        discretization,
        dt,
        8.0,
        vehicles,
    )
}

fn scenario(
    name: &str,
    kind: LawKind,
    discretization: Discretization,
    dt: f64,
    t_end: f64,
    vehicles: Vec<Vehicle<Se2>>,
) -> Scenario<Se2> {
    let (t0, tf) = (0.0, 5.0);
    let order = (0..vehicles.len()).collect();
    Scenario {
        name: name.into(),
        source: "built-in-test".into(),
        t0,
        tf,
        t_end,
        dt,
        steps_to_tf: ((tf - t0) / dt).round() as u64,
        steps_total: ((t_end - t0) / dt).round() as u64,
        law: Law {
            kind,
            alpha: 0.6,
            tau: 0.5,
            discretization,
        },
        reference: Reference {
            pose: Se2::new(0.0, 0.0, FRAC_PI_3),
            twist: Twist::new(1.0, 0.0, -0.15),
        },
        vehicles,
        order,
        tolerance: 1e-3,
        faults: Vec::new(),
        supervision: Default::default(),
        placement: Default::default(),
    }
}

/// The vehicles' ids in file order.
fn ids(s: &Scenario<Se2>) -> impl Iterator<Item = &str> {
    s.vehicles.iter().map(|v| v.id.as_str())
}

fn terminal_errors(s: &Scenario<Se2>) -> Vec<f64> {
    simulate(s)
        .vehicle_errors(s)
        .iter()
        .map(|v| v.terminal_error)
        .collect()
}

/// The laws that feed the current relative configuration back (eq. 21, geodesic).
const FEEDBACK_LAWS: [LawKind; 2] = [LawKind::Switching, LawKind::Geodesic];
/// Every law that is meant to land exactly at tf (all but eq. 24).
const FINITE_TIME_LAWS: [LawKind; 3] = [LawKind::Switching, LawKind::OpenLoop, LawKind::Geodesic];

#[test]
fn feedback_laws_reach_the_formation_at_tf_under_zoh() {
    for kind in FEEDBACK_LAWS {
        let errors = terminal_errors(&example_1(kind, Discretization::Zoh, 0.01, 10.0));
        for e in errors {
            assert!(e < 1e-3 && e > 1e-12, "{kind:?}: terminal error {e}");
        }
    }
}

#[test]
fn exact_discretization_lands_at_rounding_level() {
    for kind in FINITE_TIME_LAWS {
        for dt in [0.1, 0.01] {
            for e in terminal_errors(&example_1(kind, Discretization::Exact, dt, 10.0)) {
                assert!(e < 1e-9, "{kind:?} dt = {dt}: terminal error {e}");
            }
        }
    }
    for e in terminal_errors(&example_3_tree(Discretization::Exact, 0.01)) {
        assert!(e < 1e-9, "tree: terminal error {e}");
    }
}

#[test]
fn open_loop_under_zoh_misses_by_order_dt() {
    // Eq. 20 never looks at the state again, so the hold's per-step error
    // exp(-A dt) exp((A + C) dt) != exp(C dt) accumulates: halving dt halves the miss.
    let coarse = terminal_errors(&example_1(
        LawKind::OpenLoop,
        Discretization::Zoh,
        0.02,
        5.0,
    ));
    let fine = terminal_errors(&example_1(
        LawKind::OpenLoop,
        Discretization::Zoh,
        0.01,
        5.0,
    ));
    for (c, f) in coarse.iter().zip(&fine) {
        assert!(
            (1.8..2.2).contains(&(c / f)),
            "open-loop error ratio {} ({c} / {f})",
            c / f
        );
    }
}

#[test]
fn zoh_misses_by_order_dt_squared() {
    // Halving dt must quarter the terminal error of the zero-order hold.
    for kind in FEEDBACK_LAWS {
        let coarse = terminal_errors(&example_1(kind, Discretization::Zoh, 0.02, 5.0));
        let fine = terminal_errors(&example_1(kind, Discretization::Zoh, 0.01, 5.0));
        for (c, f) in coarse.iter().zip(&fine) {
            let ratio = c / f;
            assert!(
                (3.6..4.4).contains(&ratio),
                "{kind:?}: error ratio {ratio} ({c} / {f})"
            );
        }
    }
}

/// e(t0) = g_d(t0)^-1 g_k(t0) and the flat distances the cost (9) measures.
fn gap(s: &Scenario<Se2>, k: usize) -> (f64, f64) {
    let e0 = s.reference.pose.between(&s.vehicles[k].pose);
    let d = &s.vehicles[k].desired;
    let chord = (d.x - e0.x).hypot(d.y - e0.y);
    let turn = wrap_angle(d.theta() - e0.theta());
    (chord, turn)
}

fn costs(s: &Scenario<Se2>) -> Vec<f64> {
    simulate(s)
        .vehicle_errors(s)
        .iter()
        .map(|v| v.cost)
        .collect()
}

#[test]
fn geodesic_cost_is_the_flat_closed_form_and_beats_the_paper() {
    let horizon = 5.0;
    let mut previous_gap = f64::INFINITY;
    for dt in [0.01, 0.005, 0.0025] {
        let s = example_1(LawKind::Geodesic, Discretization::Exact, dt, 5.0);
        let geodesic = costs(&s);
        let paper = costs(&example_1(
            LawKind::Switching,
            Discretization::Exact,
            dt,
            5.0,
        ));
        let mut worst = 0.0f64;
        for k in 0..2 {
            let (chord, turn) = gap(&s, k);
            let closed_form = (chord * chord + turn * turn) / (2.0 * horizon);
            worst = worst.max((geodesic[k] - closed_form).abs() / closed_form);
            assert!(
                geodesic[k] < paper[k],
                "v{}: geodesic {} >= paper {}",
                k + 1,
                geodesic[k],
                paper[k]
            );
        }
        assert!(
            worst < previous_gap,
            "the cost gap must shrink with dt: {worst} at dt = {dt}"
        );
        previous_gap = worst;
    }
    assert!(
        previous_gap < 2e-3,
        "relative gap to the closed form at dt = 0.0025: {previous_gap}"
    );
}

#[test]
fn the_papers_law_costs_the_arc_not_the_chord() {
    // The paper's law moves the relative position on a circular arc whose length is
    // chord * (phi / sin phi), phi = |dtheta| / 2 (see docs/maths.md, "The optimality gap").
    let s = example_1(LawKind::Switching, Discretization::Exact, 0.001, 5.0);
    let paper = costs(&s);
    for k in 0..2 {
        let (chord, turn) = gap(&s, k);
        let phi = turn.abs() / 2.0;
        let arc = if phi > 0.0 {
            chord * phi / phi.sin()
        } else {
            chord
        };
        let closed_form = (arc * arc + turn * turn) / (2.0 * 5.0);
        let rel = (paper[k] - closed_form).abs() / closed_form;
        assert!(
            rel < 1e-3,
            "v{}: cost {} vs arc closed form {closed_form}",
            k + 1,
            paper[k]
        );
    }
}

#[test]
fn geodesic_moves_the_relative_position_on_a_straight_line() {
    let s = example_1(LawKind::Geodesic, Discretization::Exact, 0.01, 5.0);
    let traj = simulate(&s);
    for k in 0..2 {
        let e0 = s.reference.pose.between(&s.vehicles[k].pose);
        let d = s.vehicles[k].desired;
        let (ux, uy) = (d.x - e0.x, d.y - e0.y);
        let len = ux.hypot(uy);
        for step in 0..=s.steps_to_tf as usize {
            let e = traj[0][step].pose.between(&traj[k + 1][step].pose);
            let off_line = ((e.x - e0.x) * uy - (e.y - e0.y) * ux).abs() / len;
            assert!(
                off_line < 1e-9,
                "v{} step {step}: {off_line} off the segment",
                k + 1
            );
        }
    }
}

#[test]
fn open_loop_and_feedback_agree_without_disturbance() {
    let a = simulate(&example_1(
        LawKind::OpenLoop,
        Discretization::Exact,
        0.01,
        5.0,
    ));
    let b = simulate(&example_1(
        LawKind::Switching,
        Discretization::Exact,
        0.01,
        5.0,
    ));
    for (sa, sb) in a.agents().flatten().zip(b.agents().flatten()) {
        assert!((sa.pose.x - sb.pose.x).abs() < 1e-9 && (sa.pose.y - sb.pose.y).abs() < 1e-9);
    }
}

#[test]
fn asymptotic_law_holds_the_formation_after_tf() {
    let s = example_1(LawKind::Switching, Discretization::Zoh, 0.01, 10.0);
    for (id, v) in ids(&s).zip(simulate(&s).vehicle_errors(&s)) {
        assert!(
            v.final_error < v.terminal_error,
            "{}: {} then {}",
            id,
            v.terminal_error,
            v.final_error
        );
    }
    let exact = example_1(LawKind::Switching, Discretization::Exact, 0.01, 10.0);
    for (id, v) in ids(&exact).zip(simulate(&exact).vehicle_errors(&exact)) {
        assert!(
            v.final_error < 1e-9,
            "{}: final error {}",
            id,
            v.final_error
        );
    }
}

#[test]
fn smooth_law_leaves_the_closed_form_residual_at_tf() {
    // Eq. 24 plans for tf + tau, so at tf a fraction tau / (tf - t0 + tau) of the
    // initial error log remains: e*^-1 e(tf) = Ad_{e*^-1} exp(-s L0), L0 = log(e* e0^-1).
    let s = example_1(LawKind::Smooth, Discretization::Exact, 0.01, 10.0);
    let traj = simulate(&s);
    let frac = 0.5 / (5.0 + 0.5);
    for k in 0..2 {
        let e0 = s.reference.pose.between(&s.vehicles[k].pose);
        let d = s.vehicles[k].desired;
        let l0 = d.compose(&e0.inverse()).log();
        let expected = d
            .inverse()
            .compose(&Se2::exp(l0 * -frac))
            .compose(&d)
            .log()
            .norm();
        let tf = s.steps_to_tf as usize;
        let got = formation_error(&d, &traj[0][tf].pose, &traj[k + 1][tf].pose);
        assert!(
            (got - expected).abs() < 1e-9 * expected.max(1.0),
            "v{}: {got} vs {expected}",
            k + 1
        );
    }
}

#[test]
fn smooth_law_is_continuous_at_tf_where_switching_jumps() {
    let jump = |kind| {
        let s = example_1(kind, Discretization::Zoh, 0.001, 6.0);
        let traj = simulate(&s);
        let tf = s.steps_to_tf as usize;
        (1..=2)
            .map(|a| (traj[a][tf].twist - traj[a][tf - 1].twist).norm())
            .fold(0.0, f64::max)
    };
    let (smooth, switching) = (jump(LawKind::Smooth), jump(LawKind::Switching));
    assert!(smooth < 0.01, "smooth jumps by {smooth}");
    assert!(
        switching > 10.0 * smooth,
        "switching {switching} vs smooth {smooth}"
    );
}

#[test]
fn directed_tree_tracks_each_parent() {
    let s = example_3_tree(Discretization::Zoh, 0.01);
    let traj = simulate(&s);
    for (id, v) in ids(&s).zip(traj.vehicle_errors(&s)) {
        assert!(v.terminal_error < 1e-3, "{}: {}", id, v.terminal_error);
    }
    // v4 ends where its chain of desired configurations puts it relative to the reference.
    let tf = s.steps_to_tf as usize;
    let chain = s.vehicles[0].desired * s.vehicles[2].desired * s.vehicles[3].desired;
    let err = formation_error(&chain, &traj[0][tf].pose, &traj[4][tf].pose);
    assert!(err < 3e-3, "v4 against the composed formation: {err}");
}

#[test]
fn trajectory_has_a_state_for_every_agent_and_step() {
    let s = example_3_tree(Discretization::Zoh, 0.01);
    let traj: Trajectory<Se2> = simulate(&s);
    assert_eq!(traj.ids, ["reference", "v1", "v2", "v3", "v4"]);
    assert_eq!(traj.len(), 801);
    // The reference follows its constant twist exactly: a circle of radius 1/0.15.
    let centre = traj[0][0].pose.compose(&Se2::new(0.0, 1.0 / -0.15, 0.0));
    for s in &traj[0] {
        let r = (s.pose.x - centre.x).hypot(s.pose.y - centre.y);
        assert!((r - 1.0 / 0.15).abs() < 1e-9);
    }
}
