//! Finite is not enough: every number of a scenario is bounded so that every value a
//! run computes stays finite (positions, angles, twists, e*, times, dt, gains), each
//! refusal naming the place, the key and the bound; and the bounds admit the paper's
//! examples and the generated trees unchanged.

// In a module named `scenario` so that `cargo test -p formation-runtime scenario` runs them all.
mod scenario {
    use formation_core::scenario::generate::generate_in;
    use formation_core::scenario::{
        AnyScenario, MAX_ANGLE, MAX_GAIN, MAX_POSITION, MAX_SPEED, MAX_TIME, MIN_DT, Shape, parse,
        parse_any,
    };
    use formation_lie::GroupKind;
    use std::path::Path;

    const SOURCE: &str = "cases/bounds.toml";

    /// A small valid scenario; tests put one number out of bounds at a time.
    const BASE: &str = r#"name = "bounds"
t0 = 0.0
tf = 5.0
t_end = 10.0
dt = 0.01

[law]
kind = "switching"
alpha = 0.6

[reference]
pose = { x = 0.0, y = 0.0, theta = 1.0 }
twist = { vx = 1.0, vy = 0.0, omega = -0.15 }

[[vehicles]]
id = "v1"
parent = "reference"
pose = { x = -4.0, y = 4.0, theta = 0.0 }
desired = { x = -1.0, y = 2.0, theta = 0.0 }

[[faults]]
stop = "v1"
at = 1.0
duration = 0.5
"#;

    /// The same scenario on SE(3).
    const BASE3: &str = r#"name = "bounds3"
group = "SE3"
t0 = 0.0
tf = 5.0
dt = 0.01

[law]
kind = "switching"

[reference]
pose = { x = 0.0, y = 0.0, z = 0.0, roll = 0.0, pitch = 0.0, yaw = 0.0 }
twist = { vx = 1.0, vy = 0.0, vz = 0.1, wx = 0.0, wy = 0.0, wz = 0.2 }

[[vehicles]]
id = "v1"
parent = "reference"
pose = { x = -4.0, y = 4.0, z = 1.0, qw = 1.0, qx = 0.0, qy = 0.0, qz = 0.0 }
desired = { x = -1.0, y = 2.0, z = 0.5, roll = 0.1, pitch = 0.0, yaw = 0.0 }
"#;

    fn edit(text: &str, from: &str, to: &str) -> String {
        assert_eq!(text.matches(from).count(), 1, "{from:?} must occur once");
        text.replacen(from, to, 1)
    }

    /// The error of `text`, which must be refused.
    fn refused(text: &str) -> String {
        match parse_any(text, Path::new(SOURCE)) {
            Ok(_) => panic!("expected an error for:\n{text}"),
            Err(e) => e.to_string(),
        }
    }

    /// `text` is refused with one message at the line of `needle`, holding every part.
    fn assert_refused_at(text: &str, needle: &str, parts: &[&str]) {
        let e = refused(text);
        let line = 1 + text[..text.find(needle).expect("needle")]
            .matches('\n')
            .count();
        assert!(
            e.starts_with(&format!("{SOURCE}:{line}:")),
            "expected the place {SOURCE}:{line}: {e}"
        );
        for part in parts {
            assert!(e.contains(part), "expected {part:?} in: {e}");
        }
    }

    #[test]
    fn a_position_beyond_its_bound_is_refused_naming_the_vehicle_the_table_the_key_and_the_bound() {
        let text = edit(BASE, "x = -4.0, y = 4.0", "x = 1e300, y = 4.0");
        assert_refused_at(
            &text,
            "x = 1e300",
            &[
                "vehicle \"v1\": pose.x = 1e300 is out of bounds",
                "a position must lie within ±1e9 m",
                "stays finite",
            ],
        );
        // The bound itself is admitted, one step beyond it is not.
        let at = edit(BASE, "x = -4.0, y = 4.0", "x = -1e9, y = 4.0");
        assert!(parse(&at, Path::new(SOURCE)).is_ok());
        let beyond = edit(BASE, "x = -4.0, y = 4.0", "x = -1.0000000001e9, y = 4.0");
        assert_refused_at(&beyond, "x = -1.0000000001e9", &["pose.x"]);
        assert_eq!(MAX_POSITION, 1e9);
    }

    #[test]
    fn e_star_the_reference_angles_and_twists_are_bounded() {
        let cases = [
            (
                edit(BASE, "desired = { x = -1.0", "desired = { x = -1e12"),
                "x = -1e12",
                "vehicle \"v1\": desired.x = -1000000000000.0 is out of bounds",
            ),
            (
                edit(
                    BASE,
                    "desired = { x = -1.0, y = 2.0, theta = 0.0 }",
                    "desired = { x = -1.0, y = 2.0, theta = 1e7 }",
                ),
                "theta = 1e7",
                "vehicle \"v1\": desired.theta = 10000000.0 is out of bounds: an angle must lie within ±1e6 rad",
            ),
            (
                edit(BASE, "theta = 1.0 }", "theta = -1e300 }"),
                "theta = -1e300",
                "reference.pose.theta = -1e300",
            ),
            (
                edit(BASE, "vx = 1.0", "vx = 2e6"),
                "vx = 2e6",
                "reference.twist.vx = 2000000.0 is out of bounds: a twist's component must lie within ±1e6",
            ),
            (
                edit(BASE, "omega = -0.15", "omega = -1e200"),
                "omega = -1e200",
                "reference.twist.omega = -1e200",
            ),
        ];
        for (text, needle, part) in &cases {
            assert_refused_at(text, needle, &[part]);
        }
        assert_eq!((MAX_ANGLE, MAX_SPEED), (1e6, 1e6));
    }

    #[test]
    fn se3_positions_attitudes_and_twists_are_bounded() {
        let ok = parse_any(BASE3, Path::new(SOURCE)).expect("valid");
        assert!(matches!(ok, AnyScenario::Se3(_)));
        for (from, to, part) in [
            (
                "z = 1.0",
                "z = 1e300",
                "vehicle \"v1\": pose.z = 1e300 is out of bounds",
            ),
            (
                "roll = 0.1",
                "roll = 1e20",
                "vehicle \"v1\": desired.roll = 1e20 is out of bounds",
            ),
            (
                "wz = 0.2",
                "wz = 1e17",
                "reference.twist.wz = 1e17 is out of bounds",
            ),
        ] {
            let text = edit(BASE3, from, to);
            assert_refused_at(&text, to, &[part]);
        }
    }

    #[test]
    fn times_and_the_step_are_bounded() {
        assert_refused_at(
            &edit(BASE, "t_end = 10.0", "t_end = 1e300"),
            "t_end = 1e300",
            &["t_end = 1e300 is out of bounds: a time must lie within ±1e9 s"],
        );
        assert_refused_at(
            &edit(BASE, "t0 = 0.0", "t0 = -2e9"),
            "t0 = -2e9",
            &["t0 = -2000000000.0 is out of bounds"],
        );
        assert_refused_at(
            &edit(BASE, "duration = 0.5", "duration = 1e300"),
            "duration = 1e300",
            &["fault #1: duration = 1e300 is out of bounds: a time must lie within ±1e9 s"],
        );
        // A step below 1 ns, in a horizon short enough for the step count.
        let text = edit(
            &edit(
                &edit(BASE, "tf = 5.0", "tf = 1e-12"),
                "t_end = 10.0",
                "t_end = 1e-12",
            ),
            "dt = 0.01",
            "dt = 1e-13",
        );
        let text = text.replace("[[faults]]\nstop = \"v1\"\nat = 1.0\nduration = 0.5\n", "");
        assert_refused_at(
            &text,
            "dt = 1e-13",
            &["dt = 1e-13 is out of bounds: a step must be at least 1e-9 s"],
        );
        assert_eq!((MAX_TIME, MIN_DT), (1e9, 1e-9));
    }

    #[test]
    fn a_gain_is_bounded_and_with_zero_order_hold_it_must_shrink_the_error_every_step() {
        assert_refused_at(
            &edit(BASE, "alpha = 0.6", "alpha = 1e300"),
            "alpha = 1e300",
            &["law.alpha = 1e300 is out of bounds: a gain must lie within ±1e6 1/s"],
        );
        // alpha dt = 2.1: the error grew every step after tf until it overflowed.
        assert_refused_at(
            &edit(BASE, "alpha = 0.6", "alpha = 210.0"),
            "alpha = 210.0",
            &[
                "law.alpha = 210.0 with dt = 0.01",
                "must be less than 2.0",
                "discretization = \"exact\"",
            ],
        );
        // Below 2 it shrinks; the exact discretization shrinks with any gain.
        assert!(
            parse(
                &edit(BASE, "alpha = 0.6", "alpha = 199.0"),
                Path::new(SOURCE)
            )
            .is_ok()
        );
        let exact = edit(
            BASE,
            "alpha = 0.6",
            "alpha = 210.0\ndiscretization = \"exact\"",
        );
        assert!(parse(&exact, Path::new(SOURCE)).is_ok());
        // Nothing after tf: no step holds alpha.
        let no_tail = edit(
            &edit(BASE, "alpha = 0.6", "alpha = 210.0"),
            "t_end = 10.0\n",
            "",
        );
        assert!(parse(&no_tail, Path::new(SOURCE)).is_ok());
        // The smooth law's gain after tf is 1 / tau.
        let smooth = edit(
            BASE,
            "kind = \"switching\"\nalpha = 0.6",
            "kind = \"smooth\"\ntau = 0.004",
        );
        assert_refused_at(
            &smooth,
            "tau = 0.004",
            &["law.tau = 0.004 with dt = 0.01", "more than dt / 2.0"],
        );
        let smooth = edit(
            BASE,
            "kind = \"switching\"\nalpha = 0.6",
            "kind = \"smooth\"\ntau = 0.006",
        );
        assert!(parse(&smooth, Path::new(SOURCE)).is_ok());
        assert_eq!(MAX_GAIN, 1e6);
    }

    #[test]
    fn the_paper_examples_and_generated_trees_are_within_every_bound() {
        let dir = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios"));
        let mut read = 0;
        for entry in std::fs::read_dir(dir).expect("scenarios/") {
            let path = entry.expect("entry").path();
            if path.extension().is_some_and(|e| e == "toml") {
                let text = std::fs::read_to_string(&path).expect("read");
                if let Err(e) = parse_any(&text, &path) {
                    panic!("{e}");
                }
                read += 1;
            }
        }
        assert!(read >= 3, "{read} scenario files");
        for shape in [Shape::Chain, Shape::Star, Shape::Binary, Shape::Random] {
            for group in [GroupKind::Se2, GroupKind::Se3] {
                let text = generate_in(group, shape, 64, 7, 1);
                let parsed = parse_any(&text, Path::new("generated.toml"));
                assert!(
                    matches!(parsed, Ok(AnyScenario::Se2(_) | AnyScenario::Se3(_))),
                    "{shape:?} {group:?}: {parsed:?}"
                );
            }
        }
    }
}
