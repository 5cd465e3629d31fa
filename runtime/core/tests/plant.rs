//! Vehicles with bodies: each step of the plant against a closed form or a hand
//! computation, the noise's statistics, the scenario keys and their errors, and the
//! paper's Remark 4 (feedback laws absorb an input disturbance, the open-loop law does
//! not), on SE(2) and SE(3).

use formation_core::control::kinematics::{formation_error, propagate};
use formation_core::plant::{Actuator, Body, PlantSpec};
use formation_core::scenario::{AnyScenario, Scenario, parse, parse_any};
use formation_core::sim::{simulate, try_simulate_bodies};
use formation_core::trajectory::BodyRecord;
use formation_lie::{LieGroup, Se2, Se3, Twist, Twist3};
use std::path::Path;

const EXAMPLE_1: &str = include_str!("../../../scenarios/paper-example-1.toml");
const OPEN_LOOP: &str = include_str!("../../../scenarios/paper-example-1-open-loop.toml");
const SE3_HELIX: &str = include_str!("../../../scenarios/se3-helix-4.toml");

fn scenario(text: &str) -> Scenario<Se2> {
    parse(text, Path::new("plant.toml")).unwrap_or_else(|e| panic!("{e}"))
}

fn scenario3(text: &str) -> Scenario<Se3> {
    match parse_any(text, Path::new("plant.toml")).unwrap_or_else(|e| panic!("{e}")) {
        AnyScenario::Se3(s) => s,
        AnyScenario::Se2(_) => panic!("an SE(2) scenario"),
    }
}

/// `text` with `[plant]` (its lines) before the first `[[vehicles]]`.
fn with_plant(text: &str, plant: &str) -> String {
    let at = text.find("[[vehicles]]").expect("a vehicle");
    format!("{}[plant]\n{plant}\n\n{}", &text[..at], &text[at..])
}

fn error_of(text: &str) -> String {
    match parse_any(text, Path::new("plant.toml")) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

const DT: f64 = 0.01;

fn spec<G: LieGroup>() -> PlantSpec<G> {
    PlantSpec::default()
}

fn twist<G: LieGroup>(c: &[f64]) -> G::Tangent {
    G::tangent_from_fn(|i| c[i % c.len()])
}

#[test]
fn the_lag_is_a_first_order_step_response() {
    fn check<G: LieGroup>() {
        let lag = 0.3;
        let body_spec = PlantSpec { lag, ..spec::<G>() };
        let xi = twist::<G>(&[1.0, -0.5, 0.25]);
        let mut body = Body::new(body_spec, "v1", G::identity(), DT);
        for i in 0..200u64 {
            let b = body.step(|_| xi);
            // u_i = xi (1 - exp(-(i + 1) dt / lag)): the step response at t = (i + 1) dt.
            let expect = 1.0 - (-((i + 1) as f64) * DT / lag).exp();
            for c in 0..G::DIM {
                let got = G::tangent_coord(b.applied, c) / G::tangent_coord(xi, c);
                assert!((got - expect).abs() < 1e-12, "step {i}: {got} vs {expect}");
            }
            assert!(!b.saturated);
        }
    }
    check::<Se2>();
    check::<Se3>();
}

#[test]
fn saturation_clamps_each_component_and_says_so() {
    fn check<G: LieGroup>() {
        let max = twist::<G>(&[1.0, 0.0, 0.5]);
        let body_spec = PlantSpec {
            max_twist: max,
            ..spec::<G>()
        };
        let mut body = Body::new(body_spec, "v1", G::identity(), DT);
        let b = body.step(|_| twist::<G>(&[3.0, 0.2, -0.1]));
        assert!(b.saturated);
        for c in 0..G::DIM {
            let want = [1.0, 0.0, -0.1][c % 3];
            assert_eq!(G::tangent_coord(b.applied, c), want, "component {c}");
        }
        // The pose moved with the applied twist, not the commanded one.
        assert_eq!(body.pose(), propagate(&G::identity(), b.applied, DT));
        let b = body.step(|_| twist::<G>(&[-0.5, 0.0, 0.5]));
        assert!(!b.saturated, "at the limit is not beyond it");
    }
    check::<Se2>();
    check::<Se3>();
}

#[test]
fn a_constant_disturbance_adds_to_the_applied_twist() {
    fn check<G: LieGroup>() {
        let d = twist::<G>(&[0.05, -0.02, 0.03]);
        let body_spec = PlantSpec {
            disturbance: d,
            ..spec::<G>()
        };
        let mut body = Body::new(body_spec, "v1", G::identity(), DT);
        let mut expect = G::identity();
        for _ in 0..100 {
            let b = body.step(|_| G::Tangent::default());
            assert_eq!(b.applied, G::Tangent::default());
            expect = propagate(&expect, d, DT);
            assert_eq!(body.pose(), expect);
        }
    }
    check::<Se2>();
    check::<Se3>();
}

#[test]
fn a_delay_measures_an_old_pose_and_compensation_carries_it_forward_exactly() {
    fn check<G: LieGroup>() {
        let delay = 3;
        let law = |i: u64| twist::<G>(&[1.0 + 0.1 * i as f64, -0.3, 0.2 * (i as f64).sin()]);
        let start = G::exp(twist::<G>(&[0.4, -1.0, 0.7]));
        let mut plain = Body::new(
            PlantSpec {
                delay_steps: delay,
                ..spec::<G>()
            },
            "v1",
            start,
            DT,
        );
        let mut carried = Body::new(
            PlantSpec {
                delay_steps: delay,
                compensate_delay: true,
                ..spec::<G>()
            },
            "v1",
            start,
            DT,
        );
        let mut truth = Vec::new();
        for i in 0..50u64 {
            let a = plain.step(|_| law(i));
            let b = carried.step(|_| law(i));
            truth.push(a.pose);
            // Without compensation: g_{i-L}, g_0 before.
            let old = truth[(i as usize).saturating_sub(delay as usize)];
            assert_eq!(a.measured, old, "step {i}");
            // With it, and nothing else disturbing: the true pose, to the bit.
            assert_eq!(b.measured, b.pose, "step {i}");
        }
    }
    check::<Se2>();
    check::<Se3>();
}

#[test]
fn compensated_delay_alone_reproduces_the_ideal_run_bit_for_bit() {
    let ideal = simulate(&scenario(EXAMPLE_1));
    let delayed = scenario(&with_plant(
        EXAMPLE_1,
        "delay_steps = 4\ncompensate_delay = true",
    ));
    assert!(delayed.has_plants());
    assert_eq!(simulate(&delayed), ideal);
    // And uncompensated, the delay costs accuracy at tf.
    let late = scenario(&with_plant(EXAMPLE_1, "delay_steps = 4"));
    let (run, _) = try_simulate_bodies(&late).expect("memory");
    let tf = late.steps_to_tf as usize;
    let v = &late.vehicles[0];
    let e = formation_error(&v.desired, &run[0][tf].pose, &run[1][tf].pose);
    assert!(e > 1e-3, "a 4-step delay left the error at {e}");
}

#[test]
fn an_all_default_plant_is_the_ideal_body_and_changes_no_bit() {
    let ideal = simulate(&scenario(EXAMPLE_1));
    let explicit = scenario(&with_plant(
        EXAMPLE_1,
        "lag = 0.0\ndelay_steps = 0\ndropout = 0.0\nseed = 7\ncompensate_delay = false\ndisturbance = { vx = 0.0, vy = 0.0, omega = 0.0 }",
    ));
    assert!(!explicit.has_plants());
    assert_eq!(simulate(&explicit), ideal);
}

#[test]
fn a_vehicle_with_an_ideal_body_beside_others_moves_exactly_as_without_plants() {
    let ideal = simulate(&scenario(EXAMPLE_1));
    let text = EXAMPLE_1.replacen(
        "id = \"v2\"",
        "id = \"v2\"\nplant = { lag = 0.2, pose_noise = { x = 0.01, y = 0.01, theta = 0.01 } }",
        1,
    );
    let mixed = scenario(&text);
    assert!(mixed.has_plants() && mixed.vehicles[0].plant.is_ideal());
    let run = simulate(&mixed);
    assert_eq!(run[1], ideal[1], "v1 (ideal body) changed");
    assert_ne!(run[2], ideal[2], "v2's body changed nothing");
}

#[test]
fn exact_sensors_keep_the_applied_twists_alone_and_measure_the_true_pose() {
    const ACTUATORS: &str = "lag = 0.1\nmax_twist = { vx = 1.5, vy = 1.5, omega = 2.0 }\n\
                             disturbance = { vx = 0.05, vy = -0.02, omega = 0.03 }";
    let s = scenario(&with_plant(EXAMPLE_1, ACTUATORS));
    assert!(s.has_plants() && s.has_exact_sensors());
    let (run, bodies) = try_simulate_bodies(&s).expect("memory");
    let bodies = bodies.expect("a bodies' record");
    assert!(matches!(bodies.record, BodyRecord::Applied(_)));
    for (k, v) in s.vehicles.iter().enumerate() {
        let a = k + 1;
        let commands = run[a].iter().map(|state| state.twist);
        let replayed = Actuator::replay(v.plant, &v.id, v.pose, s.dt, commands);
        for (i, done) in replayed.enumerate() {
            let state = bodies.state(&run, a, i);
            assert_eq!(state.pose, run[a][i].pose, "{} step {i}: measured", v.id);
            assert_eq!(state.pose, done.pose, "{} step {i}: true pose", v.id);
            assert_eq!(state.twist, done.applied, "{} step {i}: applied", v.id);
        }
    }
    assert!(
        (0..run.len()).any(|i| bodies.state(&run, 1, i).twist != run[1][i].twist),
        "the lag applied every command as it was"
    );

    // One vehicle that measures makes the record keep every measured pose.
    let text = with_plant(EXAMPLE_1, ACTUATORS).replacen(
        "id = \"v2\"",
        "id = \"v2\"\nplant = { pose_noise = { x = 0.01, y = 0.01, theta = 0.01 } }",
        1,
    );
    let s = scenario(&text);
    assert!(!s.has_exact_sensors());
    let (run, bodies) = try_simulate_bodies(&s).expect("memory");
    let bodies = bodies.expect("a bodies' record");
    assert!(matches!(bodies.record, BodyRecord::Measured(_)));
    for i in 0..run.len() {
        assert_eq!(
            *bodies.measured_pose(&run, 1, i),
            run[1][i].pose,
            "v1 step {i}"
        );
    }
    assert!((1..run.len()).all(|i| *bodies.measured_pose(&run, 2, i) != run[2][i].pose));
}

/// Each component's root mean square, `sqrt(sums[c] / n)`, within 5 % of `std`'s.
fn assert_std_within_5_percent<G: LieGroup>(sums: &[f64], n: usize, std: G::Tangent) {
    for (c, sum) in sums.iter().enumerate() {
        let got = (sum / n as f64).sqrt();
        let want = G::tangent_coord(std, c);
        assert!(
            (got / want - 1.0).abs() < 0.05,
            "component {c}: std {got} for {want}"
        );
    }
}

#[test]
fn measurement_noise_has_the_standard_deviation_asked_for() {
    fn check<G: LieGroup>(std: &[f64]) {
        let noise = twist::<G>(std);
        let mut body = Body::new(
            PlantSpec {
                pose_noise: noise,
                seed: 11,
                ..spec::<G>()
            },
            "v7",
            G::identity(),
            DT,
        );
        let n = 40_000;
        let mut sums = vec![0.0; G::DIM];
        for i in 0..n {
            let b = body.step(|_| twist::<G>(&[0.5, 0.1, 0.3 * (i as f64 * 0.01).cos()]));
            let residual = b.pose.between(&b.measured).log();
            for (c, sum) in sums.iter_mut().enumerate() {
                *sum += G::tangent_coord(residual, c).powi(2);
            }
        }
        assert_std_within_5_percent::<G>(&sums, n, noise);
    }
    check::<Se2>(&[0.01, 0.02, 0.005]);
    check::<Se3>(&[0.01, 0.02, 0.005]);
}

#[test]
fn process_noise_is_the_residual_between_applied_and_actual_motion() {
    fn check<G: LieGroup>(std: &[f64]) {
        let noise = twist::<G>(std);
        let d = twist::<G>(&[0.05, 0.0, -0.02]);
        let mut body = Body::new(
            PlantSpec {
                process_noise: noise,
                disturbance: d,
                seed: 3,
                ..spec::<G>()
            },
            "v2",
            G::identity(),
            DT,
        );
        let n = 40_000;
        let mut sums = vec![0.0; G::DIM];
        for _ in 0..n {
            let b = body.step(|_| twist::<G>(&[0.7, -0.2, 0.1]));
            let moved = b.pose.between(&body.pose()).log() * (1.0 / DT);
            let w = moved - b.applied - d;
            for (c, sum) in sums.iter_mut().enumerate() {
                *sum += G::tangent_coord(w, c).powi(2);
            }
        }
        assert_std_within_5_percent::<G>(&sums, n, noise);
    }
    check::<Se2>(&[0.02, 0.01, 0.05]);
    check::<Se3>(&[0.02, 0.01, 0.05]);
}

#[test]
fn a_lost_measurement_is_predicted_from_the_last_one_at_the_rate_asked_for() {
    let p = 0.3;
    let mut body = Body::new(
        PlantSpec {
            dropout: p,
            pose_noise: Twist::new(0.01, 0.01, 0.01),
            ..spec::<Se2>()
        },
        "v1",
        Se2::IDENTITY,
        DT,
    );
    let n = 20_000;
    let mut dropped = 0;
    let mut last: Option<(Se2, Twist)> = None;
    for i in 0..n {
        let xi = Twist::new(1.0, 0.0, 0.1 * (i as f64).cos());
        let b = body.step(|_| xi);
        if i == 0 {
            assert!(!b.dropped, "step 0 is always measured");
        }
        if b.dropped {
            dropped += 1;
            let (m, xi) = last.expect("a measurement before");
            assert_eq!(b.measured, propagate(&m, xi, DT));
        }
        last = Some((b.measured, b.commanded));
    }
    let rate = f64::from(dropped) / f64::from(n);
    assert!((rate - p).abs() < 0.015, "dropped {rate}");
}

#[test]
fn noise_depends_on_seed_vehicle_and_step_alone() {
    let noisy = |seed: u64, id: &str| {
        let mut body = Body::new(
            PlantSpec {
                pose_noise: Twist::new(0.1, 0.1, 0.1),
                process_noise: Twist::new(0.1, 0.1, 0.1),
                seed,
                ..spec::<Se2>()
            },
            id,
            Se2::IDENTITY,
            DT,
        );
        (0..20)
            .map(|_| body.step(|_| Twist::new(1.0, 0.0, 0.0)))
            .collect::<Vec<_>>()
    };
    assert_eq!(noisy(1, "v1"), noisy(1, "v1"));
    assert_ne!(noisy(1, "v1"), noisy(2, "v1"));
    assert_ne!(noisy(1, "v1"), noisy(1, "v2"));
    // The same seed in a whole run: the same bits, whichever order it is asked in.
    let s = scenario(&with_plant(
        EXAMPLE_1,
        "seed = 5\npose_noise = { x = 0.01, y = 0.01, theta = 0.01 }",
    ));
    assert_eq!(simulate(&s), simulate(&s));
}

#[test]
fn remark_4_feedback_absorbs_an_input_disturbance_and_open_loop_does_not() {
    let d = "disturbance = { vx = 0.05, vy = -0.02, omega = 0.03 }";
    let d_norm = (0.05f64.powi(2) + 0.02f64.powi(2) + 0.03f64.powi(2)).sqrt();
    let terminal = |text: &str| {
        let s = scenario(&with_plant(text, d));
        let run = simulate(&s);
        let tf = s.steps_to_tf as usize;
        s.vehicles
            .iter()
            .enumerate()
            .map(|(k, v)| {
                let p = v.parent.agent();
                formation_error(&v.desired, &run[p][tf].pose, &run[k + 1][tf].pose)
            })
            .fold(0.0, f64::max)
    };
    let feedback = terminal(EXAMPLE_1);
    let open_loop = terminal(OPEN_LOOP);
    let s = scenario(EXAMPLE_1);
    let (dt, span) = (s.dt, s.tf - s.t0);
    // The feedback law's last step alone: about |d| dt.
    assert!(
        feedback < 3.0 * d_norm * dt,
        "feedback: {feedback} vs |d| dt = {}",
        d_norm * dt
    );
    // The open-loop law integrates it: about |d| (tf - t0).
    assert!(
        open_loop > 0.3 * d_norm * span,
        "open loop: {open_loop} vs |d| (tf - t0) = {}",
        d_norm * span
    );
}

#[test]
fn se3_scenarios_take_a_plant_of_six_components() {
    let text = with_plant(
        SE3_HELIX,
        "lag = 0.05\nmax_twist = { vx = 5.0, vy = 5.0, vz = 5.0, wx = 3.0, wy = 3.0, wz = 3.0 }\n\
         pose_noise = { x = 0.001, y = 0.001, z = 0.001, roll = 0.001, pitch = 0.001, yaw = 0.001 }",
    );
    let s = scenario3(&text);
    assert!(s.has_plants());
    assert_eq!(
        s.vehicles[0].plant.max_twist,
        Twist3::new([5.0; 3], [3.0; 3])
    );
    let (run, bodies) = try_simulate_bodies(&s).expect("memory");
    let bodies = bodies.expect("a bodies' record");
    assert_ne!(*bodies.measured_pose(&run, 1, 5), run[1][5].pose);
}

#[test]
fn a_vehicles_plant_overrides_the_defaults_key_by_key_and_component_by_component() {
    let text = with_plant(
        EXAMPLE_1,
        "lag = 0.1\nmax_twist = { vx = 1.5, vy = 1.5, omega = 2.0 }\nseed = 9",
    )
    .replacen(
        "id = \"v1\"",
        "id = \"v1\"\nplant = { lag = 0.3, max_twist = { vy = 0.0 } }",
        1,
    );
    let s = scenario(&text);
    let (v1, v2) = (&s.vehicles[0].plant, &s.vehicles[1].plant);
    assert_eq!(v1.lag, 0.3);
    assert_eq!(v1.max_twist, Twist::new(1.5, 0.0, 2.0));
    assert_eq!(v1.seed, 9);
    assert_eq!(v2.lag, 0.1);
    assert_eq!(v2.max_twist, Twist::new(1.5, 1.5, 2.0));
}

#[test]
fn bad_plant_keys_are_named_with_their_place() {
    for (plant, expect) in [
        ("lag = -0.1", "plant.lag = -0.1 must lie from 0"),
        ("dropout = 1.0", "plant.dropout = 1.0 is a probability"),
        ("dropout = -0.5", "plant.dropout = -0.5 is a probability"),
        (
            "delay_steps = 2.5",
            "plant.delay_steps = 2.5 must be a whole number",
        ),
        (
            "delay_steps = -1",
            "plant.delay_steps = -1.0 must be a whole number",
        ),
        ("seed = -3", "plant.seed = -3 must not be negative"),
        (
            "max_twist = { vx = -1.0 }",
            "plant.max_twist.vx = -1.0 must lie from 0",
        ),
        (
            "pose_noise = { x = -0.01 }",
            "plant.pose_noise.x = -0.01 is a standard deviation",
        ),
        (
            "process_noise = { wz = 0.1 }",
            "unknown key `wz` in `plant.process_noise` for this group",
        ),
        (
            "pose_noise = { qw = 0.1 }",
            "unknown key `qw` in `plant.pose_noise` for this group",
        ),
        ("gain = 2.0", "unknown key `gain`"),
    ] {
        let message = error_of(&with_plant(EXAMPLE_1, plant));
        assert!(message.contains(expect), "{plant}: {message}");
        assert!(
            message.contains("plant.toml:"),
            "{plant}: no place: {message}"
        );
    }
    let per_vehicle = EXAMPLE_1.replacen("id = \"v2\"", "id = \"v2\"\nplant = { lag = -1.0 }", 1);
    let message = error_of(&per_vehicle);
    assert!(
        message.contains("vehicle \"v2\": plant.lag = -1.0"),
        "{message}"
    );
    // SE(3) components on SE(2) and the reverse.
    let message = error_of(&with_plant(EXAMPLE_1, "max_twist = { vz = 1.0 }"));
    assert!(message.contains("unknown key `vz`"), "{message}");
    let message = error_of(&with_plant(SE3_HELIX, "pose_noise = { theta = 0.1 }"));
    assert!(message.contains("unknown key `theta`"), "{message}");
}
