//! SE(3) scenario files: the `group` key, the two pose forms, twists, e*, and every
//! rule that keeps one group's keys out of the other's files, each with its position.

use formation_core::scenario::{AnyScenario, Model, Scenario, parse, parse_any};
use formation_lie::{LieGroup, Se3};
use proptest::prelude::*;
use std::path::Path;

const SOURCE: &str = "cases/se3.toml";

/// A small valid SE(3) scenario; tests break it one way at a time.
const BASE: &str = r#"group = "SE3"
name = "base3"
t0 = 0.0
tf = 5.0
dt = 0.01

[law]
kind = "switching"

[reference]
pose = { x = 0.0, y = 0.0, z = 0.0, roll = 0.0, pitch = 0.0, yaw = 1.0 }
twist = { vx = 1.0, vy = 0.0, vz = 0.2, wx = 0.0, wy = 0.0, wz = -0.15 }

[[vehicles]]
id = "v1"
parent = "reference"
pose = { x = 1.0, y = 2.0, z = 3.0, roll = 0.3, pitch = -0.2, yaw = 0.1 }
desired = { x = -1.0, y = 2.0, z = 0.5, qw = 1.0, qx = 0.0, qy = 0.0, qz = 0.0 }
"#;

/// The SE(2) scenario every rule about SE(3) keys is tested against.
const BASE2: &str = r#"name = "base2"
t0 = 0.0
tf = 5.0
dt = 0.01

[law]
kind = "switching"

[reference]
pose = { x = 0.0, y = 0.0, theta = 1.0 }
twist = { vx = 1.0, vy = 0.0, omega = -0.15 }

[[vehicles]]
id = "v1"
parent = "reference"
pose = { x = 1.0, y = 2.0, theta = 0.5 }
desired = { x = -1.0, y = 2.0, theta = 0.0 }
"#;

fn se3(text: &str) -> Scenario<Se3> {
    match parse_any(text, Path::new(SOURCE)) {
        Ok(AnyScenario::Se3(s)) => s,
        Ok(AnyScenario::Se2(_)) => panic!("read as SE(2):\n{text}"),
        Err(e) => panic!("expected a valid SE(3) scenario, got:\n{e}\n--- text ---\n{text}"),
    }
}

fn err(text: &str) -> String {
    match parse_any(text, Path::new(SOURCE)) {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e.to_string(),
    }
}

/// `text` with `from` replaced (exactly once) by `to`.
fn edit(text: &str, from: &str, to: &str) -> String {
    assert_eq!(text.matches(from).count(), 1, "{from:?} must occur once");
    text.replacen(from, to, 1)
}

/// `path:line:column` of the (single) occurrence of `needle`, 1-based.
fn at(text: &str, needle: &str) -> String {
    assert_eq!(
        text.matches(needle).count(),
        1,
        "{needle:?} must occur once"
    );
    let offset = text.find(needle).unwrap_or(0);
    let line = 1 + text[..offset].matches('\n').count();
    let column = 1 + text[..offset]
        .rsplit('\n')
        .next()
        .map_or(0, |l| l.chars().count());
    format!("{SOURCE}:{line}:{column}")
}

#[test]
fn the_base_file_is_valid_and_reads_every_form() {
    let s = se3(BASE);
    assert_eq!(s.vehicles.len(), 1);
    let v = &s.vehicles[0];
    assert_eq!(v.pose.p, [1.0, 2.0, 3.0]);
    assert_eq!(
        v.pose.matrix(),
        Se3::new([1.0, 2.0, 3.0], 0.3, -0.2, 0.1).matrix()
    );
    assert_eq!(v.desired, Se3::from_translation([-1.0, 2.0, 0.5]));
    assert_eq!(v.model, Model::Holonomic);
    assert!(!v.nonholonomic_heading);
    assert_eq!(s.reference.twist.v, [1.0, 0.0, 0.2]);
    assert_eq!(s.reference.twist.w, [0.0, 0.0, -0.15]);
}

#[test]
fn without_a_group_and_with_se2_a_file_is_planar_and_the_same() {
    let default = parse_any(BASE2, Path::new(SOURCE)).expect("valid");
    let named = parse_any(&format!("group = \"SE2\"\n{BASE2}"), Path::new(SOURCE)).expect("valid");
    match (default, named) {
        (AnyScenario::Se2(a), AnyScenario::Se2(b)) => {
            assert_eq!(a, b);
            assert_eq!(a, parse(BASE2, Path::new(SOURCE)).expect("valid"));
        }
        other => panic!("not SE(2): {other:?}"),
    }
}

#[test]
fn parse_refuses_an_se3_file_at_its_group_key() {
    let e = parse(BASE, Path::new(SOURCE))
        .expect_err("SE(2) only")
        .to_string();
    assert_eq!(
        e,
        format!(
            "{}: group = \"SE3\": this command runs SE(2) scenarios only (formation check, simulate, launch, export, replay and top take SE(3) files)",
            at(BASE, "\"SE3\"")
        )
    );
}

#[test]
fn the_two_pose_forms_give_the_same_rotation() {
    let cases = [
        (0.3, -0.2, 0.1),
        (0.0, 0.0, 0.0),
        (-1.2, 0.7, 2.9),
        (3.0, -1.5, -3.1),
    ];
    for (roll, pitch, yaw) in cases {
        let q = Se3::from_rpy(roll, pitch, yaw).q;
        let rpy =
            format!("x = 1.0, y = 2.0, z = 3.0, roll = {roll:?}, pitch = {pitch:?}, yaw = {yaw:?}");
        let quaternion = format!(
            "x = 1.0, y = 2.0, z = 3.0, qw = {:?}, qx = {:?}, qy = {:?}, qz = {:?}",
            q[0], q[1], q[2], q[3]
        );
        let from = "x = 1.0, y = 2.0, z = 3.0, roll = 0.3, pitch = -0.2, yaw = 0.1";
        let a = se3(&edit(BASE, from, &rpy)).vehicles[0].pose;
        let b = se3(&edit(BASE, from, &quaternion)).vehicles[0].pose;
        let (ma, mb) = (a.matrix(), b.matrix());
        for (ra, rb) in ma.iter().zip(&mb) {
            for (x, y) in ra.iter().zip(rb) {
                assert!(
                    (x - y).abs() <= 1e-15,
                    "{roll} {pitch} {yaw}: {ma:?} vs {mb:?}"
                );
            }
        }
        // R = Rz(yaw) Ry(pitch) Rx(roll): the first column is (cy cp, sy cp, -sp).
        let (sp, cp) = pitch.sin_cos();
        let (sy, cy) = yaw.sin_cos();
        let first = [ma[0][0], ma[1][0], ma[2][0]];
        for (x, y) in first.iter().zip([cy * cp, sy * cp, -sp]) {
            assert!((x - y).abs() <= 1e-15, "{first:?}");
        }
    }
}

#[test]
fn a_quaternion_within_1e_9_of_unit_norm_is_accepted_and_scaled() {
    let s = se3(&edit(
        BASE,
        "qw = 1.0, qx = 0.0",
        "qw = 1.0000000005, qx = 0.0",
    ));
    assert_eq!(s.vehicles[0].desired.quaternion_norm(), 1.0);
}

/// One error case: `base` with `from` replaced by `to` (appended when `from` is empty)
/// fails with exactly `message`, at the (single) occurrence of `place` in the edited text.
struct Case {
    what: &'static str,
    base: &'static str,
    from: &'static str,
    to: &'static str,
    place: &'static str,
    message: &'static str,
}

const CASES: &[Case] = &[
    Case {
        what: "an unknown group",
        base: BASE,
        from: "group = \"SE3\"",
        to: "group = \"SO3\"",
        place: "\"SO3\"",
        message: "group: unknown variant `SO3`, expected `SE2` or `SE3`",
    },
    Case {
        what: "a quaternion off by 1e-6",
        base: BASE,
        from: "qw = 1.0, qx = 0.0",
        to: "qw = 1.000001, qx = 0.0",
        place: "{ x = -1.0",
        message: "vehicle \"v1\": desired: the quaternion (qw, qx, qy, qz) has norm 1.000001; it must be 1 within 1e-9",
    },
    Case {
        what: "both attitude forms in one pose",
        base: BASE,
        from: "yaw = 0.1 }",
        to: "yaw = 0.1, qw = 1.0 }",
        place: "{ x = 1.0, y = 2.0, z = 3.0",
        message: "vehicle \"v1\": pose mixes roll/pitch/yaw with qw/qx/qy/qz: write the attitude in one form only",
    },
    Case {
        what: "a pose without attitude",
        base: BASE,
        from: ", roll = 0.3, pitch = -0.2, yaw = 0.1",
        to: "",
        place: "{ x = 1.0, y = 2.0, z = 3.0 }",
        message: "vehicle \"v1\": pose has no attitude: with group = \"SE3\" write roll, pitch, yaw (radians) or qw, qx, qy, qz",
    },
    Case {
        what: "half an attitude",
        base: BASE,
        from: ", pitch = -0.2",
        to: "",
        place: "{ x = 1.0, y = 2.0, z = 3.0",
        message: "vehicle \"v1\": missing key `pitch` in `pose`",
    },
    Case {
        what: "a pose without z",
        base: BASE,
        from: "z = 0.0, roll",
        to: "roll",
        place: "{ x = 0.0, y = 0.0, roll",
        message: "missing key `z` in `reference.pose`",
    },
    Case {
        what: "a twist of five components",
        base: BASE,
        from: ", wy = 0.0",
        to: "",
        place: "{ vx = 1.0",
        message: "missing key `wy` in `reference.twist`",
    },
    Case {
        what: "theta on SE(3)",
        base: BASE,
        from: "yaw = 0.1 }",
        to: "yaw = 0.1, theta = 0.5 }",
        place: "0.5 }",
        message: "vehicle \"v1\": unknown key `theta` in `pose` for this group: with group = \"SE3\" a pose is { x, y, z, roll, pitch, yaw } or { x, y, z, qw, qx, qy, qz }",
    },
    Case {
        what: "omega on SE(3)",
        base: BASE,
        from: "wz = -0.15 }",
        to: "wz = -0.15, omega = 2.0 }",
        place: "2.0 }",
        message: "unknown key `omega` in `reference.twist` for this group: with group = \"SE3\" a twist is { vx, vy, vz, wx, wy, wz }",
    },
    Case {
        what: "z on SE(2)",
        base: BASE2,
        from: "theta = 0.5 }",
        to: "theta = 0.5, z = 7.0 }",
        place: "7.0 }",
        message: "vehicle \"v1\": unknown key `z` in `pose` for this group: with group = \"SE2\" (the default) a pose is { x, y, theta }",
    },
    Case {
        what: "qw in an SE(2) e*",
        base: BASE2,
        from: "theta = 0.0 }",
        to: "theta = 0.0, qw = 4.0 }",
        place: "4.0 }",
        message: "vehicle \"v1\": unknown key `qw` in `desired` for this group: with group = \"SE2\" (the default) a pose is { x, y, theta }",
    },
    Case {
        what: "wz on SE(2)",
        base: BASE2,
        from: "omega = -0.15 }",
        to: "omega = -0.15, wz = 3.0 }",
        place: "3.0 }",
        message: "unknown key `wz` in `reference.twist` for this group: with group = \"SE2\" (the default) a twist is { vx, vy, omega }",
    },
    Case {
        what: "the non-holonomic heading on SE(3)",
        base: BASE,
        from: "z = 0.5, qw = 1.0, qx = 0.0, qy = 0.0, qz = 0.0 }",
        to: "z = 0.5, roll = 0.0, pitch = 0.0, yaw = 0.0, theta = \"nonholonomic\" }",
        place: "\"nonholonomic\"",
        message: "vehicle \"v1\": desired.theta = \"nonholonomic\": the non-holonomic heading (eq. 30, Theorem 3) is planar and not available with group = \"SE3\"; give e*'s attitude as roll, pitch, yaw or qw, qx, qy, qz",
    },
    Case {
        what: "the unicycle on SE(3)",
        base: BASE,
        from: "",
        to: "model = \"unicycle\"\n",
        place: "\"unicycle\"",
        message: "vehicle \"v1\": model = \"unicycle\" is planar (eq. 6, Theorem 3) and not available with group = \"SE3\"; use model = \"holonomic\"",
    },
    Case {
        what: "a NaN in a twist",
        base: BASE,
        from: "vz = 0.2",
        to: "vz = nan",
        place: "nan",
        message: "reference.twist.vz = NaN is not a finite number",
    },
    Case {
        what: "an infinite angle",
        base: BASE,
        from: "roll = 0.3",
        to: "roll = inf",
        place: "inf",
        message: "vehicle \"v1\": pose.roll = inf is not a finite number",
    },
];

#[test]
fn each_error_is_one_line_naming_its_place_and_problem() {
    assert!(CASES.len() >= 16);
    for case in CASES {
        let text = if case.from.is_empty() {
            format!("{}{}", case.base, case.to)
        } else {
            edit(case.base, case.from, case.to)
        };
        assert_eq!(
            err(&text),
            format!("{}: {}", at(&text, case.place), case.message),
            "case: {}",
            case.what
        );
    }
}

#[test]
fn the_scenarios_of_the_repository_validate() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    for name in ["se3-helix-4.toml", "se3-geodesic.toml"] {
        let path = dir.join(name);
        let text = std::fs::read_to_string(&path).expect("read");
        let s = se3(&text);
        assert_eq!(s.tf, 5.0, "{name}");
        for v in &s.vehicles {
            assert!(v.pose.is_rigid(1e-15), "{name} {}", v.id);
        }
    }
    let helix = se3(&std::fs::read_to_string(dir.join("se3-helix-4.toml")).expect("read"));
    assert_eq!(helix.depth(), 3);
    assert_eq!(helix.reference.twist.v, [1.0, 0.0, 0.2]);
    assert_eq!(helix.reference.twist.w, [0.0, 0.0, -0.15]);
    assert!(helix.vehicles.iter().all(|v| v.desired == Se3::identity()));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    /// Any value, or none, in each SE(3) key of a pose, twist or e*: an answer, never a panic.
    #[test]
    fn se3_keys_never_panic(
        key in prop::sample::select(vec![
            "x", "y", "z", "theta", "roll", "pitch", "yaw", "qw", "qx", "qy", "qz",
            "vx", "vz", "wx", "wz", "omega", "group",
        ]),
        value in prop::sample::select(vec![
            "0.0", "1e308", "-1e308", "nan", "inf", "\"nonholonomic\"", "\"SE2\"", "\"SE3\"",
            "1", "[]", "{}", "0.7071067811865476",
        ]),
        table in 0usize..4,
        drop in any::<bool>(),
    ) {
        let targets = [
            "x = 1.0, y = 2.0, z = 3.0, roll = 0.3",
            "x = -1.0, y = 2.0, z = 0.5, qw = 1.0",
            "vx = 1.0, vy = 0.0, vz = 0.2",
            "group = \"SE3\"\n",
        ];
        let from = targets[table];
        let to = if drop {
            from.replacen(&format!("{key} = "), &format!("{key}_gone = "), 1)
        } else if table == 3 {
            format!("group = {value}\n")
        } else {
            format!("{from}, {key} = {value}")
        };
        let text = BASE.replacen(from, &to, 1);
        let _ = parse_any(&text, Path::new(SOURCE));
        let _ = parse(&text, Path::new(SOURCE));
        let planar = BASE2.replacen("x = 1.0, y = 2.0, theta = 0.5", &format!("x = 1.0, {key} = {value}"), 1);
        let _ = parse_any(&planar, Path::new(SOURCE));
    }
}
