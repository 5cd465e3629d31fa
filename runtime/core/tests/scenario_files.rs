//! Scenario files end to end: the paper's examples, every validation error, generated trees, fuzzing.

// In a module named `scenario` so that `cargo test -p formation-runtime scenario` runs them all.
mod scenario {

    use formation_core::control::nonholonomic;
    use formation_core::scenario::{
        Discretization, LawKind, Model, Parent, Scenario, ScenarioError, Shape, Vehicle, generate,
        load, parse,
    };
    use formation_lie::{Se2, Twist};
    use proptest::prelude::*;
    use std::path::{Path, PathBuf};

    const EXAMPLE_1: &str = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/paper-example-1.toml"
    );
    const EXAMPLE_2: &str = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/paper-example-2.toml"
    );
    const EXAMPLE_3: &str = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/paper-example-3.toml"
    );

    /// The path every test text is "read from".
    const SOURCE: &str = "cases/bad.toml";

    /// A small valid scenario; tests break it one way at a time.
    const BASE: &str = r#"name = "base"
t0 = 0.0
tf = 5.0
t_end = 10.0
dt = 0.01

[law]
kind = "switching"
alpha = 0.6

[reference]
pose = { x = 0.0, y = 0.0, theta = 1.0471975511965976 }
twist = { vx = 1.0, vy = 0.0, omega = -0.15 }

[[vehicles]]
id = "v1"
parent = "reference"
pose = { x = -4.0, y = 4.0, theta = 0.0 }
desired = { x = -1.0, y = 2.0, theta = 0.0 }

[[vehicles]]
id = "v2"
parent = "v1"
pose = { x = 5.0, y = -5.0, theta = 1.5707963267948966 }
desired = { x = -1.0, y = -2.0, theta = 0.0 }
"#;

    fn ok(text: &str) -> Scenario<Se2> {
        match parse(text, Path::new(SOURCE)) {
            Ok(s) => s,
            Err(e) => panic!("expected a valid scenario, got:\n{e}\n--- text ---\n{text}"),
        }
    }

    fn err(text: &str) -> String {
        match parse(text, Path::new(SOURCE)) {
            Ok(_) => panic!("expected an error for:\n{text}"),
            Err(e) => e.to_string(),
        }
    }

    /// `text` with `from` replaced (exactly once) by `to`.
    fn edit(text: &str, from: &str, to: &str) -> String {
        assert_eq!(text.matches(from).count(), 1, "{from:?} must occur once");
        text.replacen(from, to, 1)
    }

    /// The 1-based line of the (single) occurrence of `needle` in `text`.
    fn line_of(text: &str, needle: &str) -> usize {
        assert_eq!(
            text.matches(needle).count(),
            1,
            "{needle:?} must occur once"
        );
        let at = text.find(needle).unwrap_or(0);
        1 + text[..at].matches('\n').count()
    }

    /// A vehicle table (ids and parents vary, the numbers do not matter).
    fn vehicle(id: &str, parent: &str) -> String {
        format!(
            "\n[[vehicles]]\nid = \"{id}\"\nparent = \"{parent}\"\npose = {{ x = 1.0, y = 2.0, theta = 0.5 }}\ndesired = {{ x = -1.0, y = 0.5, theta = 0.1 }}\n"
        )
    }

    /// Asserts that one line of `message` is at `line` of the source and contains every needle.
    #[track_caller]
    fn assert_problem(message: &str, line: usize, needles: &[&str]) {
        let prefix = format!("{SOURCE}:{line}:");
        let found = message
            .lines()
            .any(|l| l.starts_with(&prefix) && needles.iter().all(|n| l.contains(n)));
        assert!(
            found,
            "no line starting with {prefix:?} containing {needles:?} in:\n{message}"
        );
    }

    /// Asserts that one line of `message` has no position and contains every needle.
    #[track_caller]
    fn assert_general_problem(message: &str, needles: &[&str]) {
        let prefix = format!("{SOURCE}: ");
        let found = message
            .lines()
            .any(|l| l.starts_with(&prefix) && needles.iter().all(|n| l.contains(n)));
        assert!(
            found,
            "no line starting with {prefix:?} containing {needles:?} in:\n{message}"
        );
    }

    // ---- the paper's examples -------------------------------------------------------------

    #[test]
    fn base_is_valid() {
        let s = ok(BASE);
        assert_eq!(s.vehicles.len(), 2);
        assert_eq!(s.vehicles[1].parent, Parent::Vehicle(0));
        assert_eq!(s.vehicles[1].depth, 2);
        assert_eq!(s.source, PathBuf::from(SOURCE));
    }

    #[test]
    fn example_1_is_the_papers() {
        let s = load(Path::new(EXAMPLE_1)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(s.name, "paper-example-1");
        assert_eq!((s.t0, s.tf, s.t_end, s.dt), (0.0, 5.0, 10.0, 0.01));
        assert_eq!((s.steps_to_tf, s.steps_total), (500, 1000));
        assert_eq!(s.law.kind, LawKind::Switching);
        assert_eq!(s.law.alpha, 0.6);
        assert_eq!(s.law.discretization, Discretization::Zoh);
        assert_eq!(s.tolerance, 1e-3);
        assert_eq!(s.reference.twist, Twist::new(1.0, 0.0, -0.15));
        // hat(xi_d) = [[0, 0.15, 1], [-0.15, 0, 0], [0, 0, 0]] as printed in the paper.
        assert_eq!(
            s.reference.twist.hat(),
            [[0.0, 0.15, 1.0], [-0.15, 0.0, 0.0], [0.0, 0.0, 0.0]]
        );
        // g_d(0) = [[1/2, -sqrt(3)/2, 0], [sqrt(3)/2, 1/2, 0]].
        assert!((s.reference.pose.cos - 0.5).abs() < 1e-15);
        assert!((s.reference.pose.sin - 3f64.sqrt() / 2.0).abs() < 1e-15);
        let [v1, v2] = [&s.vehicles[0], &s.vehicles[1]];
        assert_eq!((v1.id.as_str(), v2.id.as_str()), ("v1", "v2"));
        assert_eq!(v1.pose, Se2::new(-4.0, 4.0, 0.0));
        assert_eq!(v2.pose, Se2::new(5.0, -5.0, std::f64::consts::FRAC_PI_2));
        assert_eq!(v1.desired, Se2::new(-1.0, 2.0, 0.0));
        assert_eq!(v2.desired, Se2::new(-1.0, -2.0, 0.0));
        assert!(
            s.vehicles
                .iter()
                .all(|v| v.parent == Parent::Reference && v.depth == 1)
        );
        assert!(
            s.vehicles
                .iter()
                .all(|v| v.model == Model::Holonomic && !v.nonholonomic_heading)
        );
        assert_eq!(s.order, vec![0, 1]);
    }

    #[test]
    fn example_2_resolves_the_papers_headings() {
        let s = load(Path::new(EXAMPLE_2)).unwrap_or_else(|e| panic!("{e}"));
        let headings: Vec<String> = s
            .vehicles
            .iter()
            .map(|v| format!("{:.4}", v.desired.theta()))
            .collect();
        assert_eq!(headings, ["0.1149", "0.2111"]);
        for v in &s.vehicles {
            assert!(v.nonholonomic_heading);
            assert_eq!(v.model, Model::Unicycle);
            assert!(nonholonomic::lateral_velocity(s.reference.twist, &v.desired).abs() < 1e-15);
        }
        assert_eq!(
            (s.vehicles[0].desired.x, s.vehicles[0].desired.y),
            (-1.0, 2.0)
        );
        assert_eq!(
            (s.vehicles[1].desired.x, s.vehicles[1].desired.y),
            (-1.0, -2.0)
        );
    }

    #[test]
    fn example_3_is_the_tree_of_fig_5() {
        let s = load(Path::new(EXAMPLE_3)).unwrap_or_else(|e| panic!("{e}"));
        let parents: Vec<&str> = s.vehicles.iter().map(|v| s.parent_id(v.parent)).collect();
        assert_eq!(parents, ["reference", "v1", "v1", "v3"]);
        let depths: Vec<usize> = s.vehicles.iter().map(|v| v.depth).collect();
        assert_eq!(depths, [1, 2, 2, 3]);
        assert_eq!(s.order, vec![0, 1, 2, 3]);
        assert!(s.vehicles.iter().all(|v| v.desired == Se2::IDENTITY));
        // g_2(0)'s rotation [[0, 1], [-1, 0]].
        let g2 = s.vehicles[1].pose;
        assert!(g2.cos.abs() < 1e-15 && (g2.sin + 1.0).abs() < 1e-15);
        assert_eq!((g2.x, g2.y), (-2.0, 15.0));
        let g4 = s.vehicles[3].pose;
        assert!((g4.cos - 3f64.sqrt() / 2.0).abs() < 1e-15 && (g4.sin - 0.5).abs() < 1e-15);
    }

    #[test]
    fn example_files_say_which_example_they_reproduce() {
        for (path, n) in [(EXAMPLE_1, 1), (EXAMPLE_2, 2), (EXAMPLE_3, 3)] {
            let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
            let first = text.lines().next().unwrap_or_default();
            assert!(
                first.starts_with('#') && first.contains(&format!("Example {n}")),
                "{path}: {first}"
            );
        }
    }

    // ---- defaults, order and resolution ----------------------------------------------------

    #[test]
    fn defaults_apply_when_keys_are_left_out() {
        let text = edit(&edit(BASE, "t_end = 10.0\n", ""), "alpha = 0.6\n", "");
        let s = ok(&text);
        assert_eq!(s.t_end, 5.0);
        assert_eq!(s.steps_total, s.steps_to_tf);
        assert_eq!(s.law.alpha, 0.6);
        assert_eq!(s.law.discretization, Discretization::Zoh);
        assert_eq!(s.tolerance, 1e-3);
        assert!(s.vehicles.iter().all(|v| v.model == Model::Holonomic));
    }

    #[test]
    fn integers_are_accepted_as_numbers() {
        let s = ok(&edit(
            BASE,
            "pose = { x = -4.0, y = 4.0, theta = 0.0 }",
            "pose = { x = -4, y = 4, theta = 0 }",
        ));
        assert_eq!(s.vehicles[0].pose, Se2::new(-4.0, 4.0, 0.0));
    }

    #[test]
    fn every_law_and_discretization_parses() {
        for (kind, tau, want) in [
            ("switching", "", LawKind::Switching),
            ("open-loop", "", LawKind::OpenLoop),
            ("smooth", "tau = 0.5\n", LawKind::Smooth),
            ("geodesic", "", LawKind::Geodesic),
        ] {
            for (disc, want_disc) in [
                ("zoh", Discretization::Zoh),
                ("exact", Discretization::Exact),
            ] {
                let text = edit(
                    BASE,
                    "kind = \"switching\"\n",
                    &format!("kind = \"{kind}\"\n{tau}discretization = \"{disc}\"\n"),
                );
                let s = ok(&text);
                assert_eq!((s.law.kind, s.law.discretization), (want, want_disc));
                if want == LawKind::Smooth {
                    assert_eq!(s.law.tau, 0.5);
                }
            }
        }
    }

    #[test]
    fn order_puts_parents_first_and_otherwise_keeps_file_order() {
        // File order: a (parent c), b (reference), c (parent b), d (reference), e (parent a).
        let mut text = BASE
            .split("[[vehicles]]")
            .next()
            .unwrap_or_default()
            .to_owned();
        for (id, parent) in [
            ("a", "c"),
            ("b", "reference"),
            ("c", "b"),
            ("d", "reference"),
            ("e", "a"),
        ] {
            text.push_str(&vehicle(id, parent));
        }
        let s = ok(&text);
        let order: Vec<&str> = s.order.iter().map(|&k| s.vehicles[k].id.as_str()).collect();
        assert_eq!(order, ["b", "c", "a", "d", "e"]);
        let depths: Vec<usize> = s.vehicles.iter().map(|v| v.depth).collect();
        assert_eq!(depths, [3, 1, 2, 1, 4]);
        assert_eq!(s.vehicles[0].parent, Parent::Vehicle(2));
        assert_eq!(s.depth(), 4);
    }

    #[test]
    fn deep_nonholonomic_headings_use_the_parents_steady_twist() {
        let text = edit(
            &edit(
                BASE,
                "desired = { x = -1.0, y = 2.0, theta = 0.0 }",
                "desired = { x = -1.0, y = 2.0, theta = \"nonholonomic\" }",
            ),
            "desired = { x = -1.0, y = -2.0, theta = 0.0 }",
            "desired = { x = -1.0, y = -2.0, theta = \"nonholonomic\" }\nmodel = \"unicycle\"",
        );
        let s = ok(&text);
        let xi = s.reference.twist;
        let e1 = Se2::new(-1.0, 2.0, nonholonomic::heading(xi, -1.0, 2.0));
        assert_eq!(s.vehicles[0].desired, e1);
        let xi1 = nonholonomic::steady_twist(xi, &e1);
        let e2 = Se2::new(-1.0, -2.0, nonholonomic::heading(xi1, -1.0, -2.0));
        assert_eq!(s.vehicles[1].desired, e2);
        // Not the reference's heading: the parent's own steady twist is used.
        assert!((e2.theta() - nonholonomic::heading(xi, -1.0, -2.0)).abs() > 1e-3);
        assert!(nonholonomic::steady_twist(xi1, &e2).vy.abs() < 1e-12);
    }

    // ---- syntax, types and keys --------------------------------------------------------------

    #[test]
    fn a_syntax_error_keeps_the_line_and_column() {
        let text = edit(BASE, "dt = 0.01\n", "dt = = 0.01\n");
        assert_eq!(
            err(&text),
            format!("{SOURCE}:5:6: extra `=`, expected nothing")
        );
        let text = edit(BASE, "[law]", "[law");
        assert_eq!(line_of(&text, "[law"), 7);
        assert_eq!(
            err(&text),
            format!("{SOURCE}:7:5: unclosed table, expected `]`")
        );
    }

    #[test]
    fn a_type_error_names_the_key() {
        let text = edit(BASE, "dt = 0.01\n", "dt = \"small\"\n");
        let m = err(&text);
        assert!(
            m.starts_with(&format!("{SOURCE}:5:6: dt: invalid type")),
            "{m}"
        );
        assert!(m.contains("expected a number"), "{m}");
    }

    #[test]
    fn an_unknown_law_kind_is_a_type_error() {
        let text = edit(BASE, "kind = \"switching\"", "kind = \"pid\"");
        let m = err(&text);
        assert_problem(
            &m,
            line_of(&text, "kind = \"pid\""),
            &["kind", "pid", "switching"],
        );
    }

    #[test]
    fn unknown_keys_are_rejected_everywhere() {
        for (from, to, key) in [
            ("dt = 0.01\n", "dt = 0.01\ngain = 2.0\n", "gain"),
            ("alpha = 0.6\n", "alpha = 0.6\nbeta = 1.0\n", "beta"),
            ("twist = { vx = 1.0,", "twist = { vz = 0.0, vx = 1.0,", "vz"),
            ("id = \"v2\"\n", "id = \"v2\"\ncolour = \"red\"\n", "colour"),
            (
                "pose = { x = -4.0, y = 4.0, theta = 0.0 }",
                "pose = { x = -4.0, y = 4.0, theta = 0.0, z = 1.0 }",
                "z",
            ),
        ] {
            let text = edit(BASE, from, to);
            let m = err(&text);
            let needle = to.lines().find(|l| l.contains(key)).unwrap_or(to);
            assert_problem(
                &m,
                line_of(&text, needle),
                &["unknown key", &format!("`{key}`")],
            );
        }
        let text = format!("{BASE}\n[monitor]\ntolerance = 1e-3\nspeed = 3.0\n");
        assert_problem(
            &err(&text),
            line_of(&text, "speed"),
            &["unknown key `speed`"],
        );
    }

    #[test]
    fn missing_required_keys_are_named() {
        let m = err(&edit(BASE, "tf = 5.0\n", ""));
        assert_general_problem(&m, &["missing key `tf`"]);

        let text = edit(BASE, "parent = \"v1\"\n", "");
        let m = err(&text);
        // Reported at the vehicle's table header.
        let header = text
            .match_indices("[[vehicles]]")
            .nth(1)
            .map_or(0, |(i, _)| i);
        let line = 1 + text[..header].matches('\n').count();
        assert_problem(&m, line, &["missing key `parent`", "[[vehicles]]"]);

        let text = edit(
            BASE,
            "pose = { x = -4.0, y = 4.0, theta = 0.0 }",
            "pose = { x = -4.0, y = 4.0 }",
        );
        assert_problem(
            &err(&text),
            line_of(&text, "pose = { x = -4.0, y = 4.0 }"),
            &["missing key `theta`", "`pose`"],
        );

        let text = edit(BASE, "kind = \"switching\"\n", "");
        assert_problem(
            &err(&text),
            line_of(&text, "[law]"),
            &["missing key `kind`", "[law]"],
        );
    }

    #[test]
    fn a_duplicate_key_is_named() {
        let text = edit(BASE, "t0 = 0.0\n", "t0 = 0.0\nt0 = 1.0\n");
        let m = err(&text);
        assert_problem(&m, line_of(&text, "t0 = 1.0"), &["duplicate key `t0`"]);
    }

    // ---- numbers and the clock --------------------------------------------------------------

    #[test]
    fn non_finite_numbers_are_rejected() {
        for (from, to, key) in [
            ("dt = 0.01", "dt = nan", "dt = NaN"),
            ("t0 = 0.0", "t0 = -inf", "t0 = -inf"),
            ("vx = 1.0", "vx = inf", "reference.twist.vx = inf"),
            (
                "theta = 1.0471975511965976",
                "theta = nan",
                "reference.pose.theta = NaN",
            ),
            (
                "pose = { x = -4.0,",
                "pose = { x = +inf,",
                "vehicle \"v1\": pose.x = inf",
            ),
            (
                "desired = { x = -1.0, y = -2.0, theta = 0.0 }",
                "desired = { x = -1.0, y = -2.0, theta = nan }",
                "vehicle \"v2\": desired.theta = NaN",
            ),
            ("alpha = 0.6", "alpha = inf", "law.alpha = inf"),
        ] {
            let text = edit(BASE, from, to);
            let m = err(&text);
            assert_problem(&m, line_of(&text, to), &[key, "not a finite number"]);
        }
    }

    #[test]
    fn dt_must_be_positive() {
        for dt in ["0.0", "-0.01"] {
            let text = edit(BASE, "dt = 0.01", &format!("dt = {dt}"));
            assert_problem(&err(&text), 5, &["dt = ", "must be greater than 0"]);
        }
    }

    #[test]
    fn tf_must_follow_t0() {
        let text = edit(BASE, "t0 = 0.0", "t0 = 5.0");
        assert_problem(
            &err(&text),
            line_of(&text, "tf = 5.0"),
            &["tf = 5.0 must be greater than t0 = 5.0"],
        );
    }

    #[test]
    fn t_end_must_not_precede_tf() {
        let text = edit(BASE, "t_end = 10.0", "t_end = 4.0");
        assert_problem(
            &err(&text),
            line_of(&text, "t_end = 4.0"),
            &["t_end = 4.0", "tf = 5.0"],
        );
    }

    #[test]
    fn the_horizons_must_be_whole_numbers_of_steps() {
        let text = edit(BASE, "dt = 0.01", "dt = 0.03");
        assert_problem(
            &err(&text),
            line_of(&text, "tf = 5.0"),
            &["(tf - t0) / dt", "not a whole number", "0.03"],
        );
        let text = edit(BASE, "t_end = 10.0", "t_end = 10.005");
        assert_problem(
            &err(&text),
            line_of(&text, "t_end = 10.005"),
            &["(t_end - t0) / dt", "not a whole number"],
        );
        // Rounding in the last bits is fine: (0.4 - 0.1) / 0.1 = 3.0000000000000004 and
        // (0.7 - 0.1) / 0.1 = 5.999999999999999.
        assert_ne!((0.4 - 0.1) / 0.1, 3.0);
        assert_ne!((0.7 - 0.1) / 0.1, 6.0);
        let text = edit(&edit(BASE, "t0 = 0.0", "t0 = 0.1"), "tf = 5.0", "tf = 0.4");
        let s = ok(&edit(
            &edit(&text, "t_end = 10.0", "t_end = 0.7"),
            "dt = 0.01",
            "dt = 0.1",
        ));
        assert_eq!((s.steps_to_tf, s.steps_total), (3, 6));
        // Both horizons are checked.
        let text = edit(
            &edit(BASE, "dt = 0.01", "dt = 0.3"),
            "t_end = 10.0",
            "t_end = 10.1",
        );
        let m = err(&text);
        assert_problem(
            &m,
            line_of(&text, "tf = 5.0"),
            &["(tf - t0) / dt", "not a whole number"],
        );
        assert_problem(
            &m,
            line_of(&text, "t_end = 10.1"),
            &["(t_end - t0) / dt", "not a whole number"],
        );
    }

    #[test]
    fn too_many_steps_is_an_error() {
        let text = edit(BASE, "dt = 0.01", "dt = 1e-7");
        assert_problem(
            &err(&text),
            line_of(&text, "dt = 1e-7"),
            &["dt = 1e-7", "more than the limit of 10000000"],
        );
        let s = ok(&edit(BASE, "dt = 0.01", "dt = 1e-6"));
        assert_eq!(s.steps_total, 10_000_000);
    }

    // ---- law and monitor ---------------------------------------------------------------------

    #[test]
    fn alpha_must_be_positive() {
        let text = edit(BASE, "alpha = 0.6", "alpha = -0.6");
        assert_problem(
            &err(&text),
            line_of(&text, "alpha = -0.6"),
            &["law.alpha = -0.6 must be greater than 0"],
        );
    }

    #[test]
    fn tau_belongs_to_the_smooth_law_only() {
        let text = edit(BASE, "alpha = 0.6", "alpha = 0.6\ntau = 0.5");
        assert_problem(
            &err(&text),
            line_of(&text, "tau = 0.5"),
            &["law.tau is only used by law.kind = \"smooth\""],
        );

        let text = edit(BASE, "kind = \"switching\"", "kind = \"smooth\"");
        assert_problem(
            &err(&text),
            line_of(&text, "[law]"),
            &["law.tau is required", "smooth"],
        );

        for tau in ["0.0", "5.0", "7.5"] {
            let text = edit(
                BASE,
                "kind = \"switching\"",
                &format!("kind = \"smooth\"\ntau = {tau}"),
            );
            assert_problem(
                &err(&text),
                line_of(&text, "tau = "),
                &[&format!("law.tau = {tau}")],
            );
        }
    }

    #[test]
    fn tolerance_must_be_positive() {
        let text = format!("{BASE}\n[monitor]\ntolerance = 0.0\n");
        assert_problem(
            &err(&text),
            line_of(&text, "tolerance = 0.0"),
            &["monitor.tolerance = 0.0 must be greater than 0"],
        );
    }

    // ---- the tree ----------------------------------------------------------------------------

    fn with_vehicles(vehicles: &[(&str, &str)]) -> String {
        let mut text = BASE
            .split("[[vehicles]]")
            .next()
            .unwrap_or_default()
            .to_owned();
        for (id, parent) in vehicles {
            text.push_str(&vehicle(id, parent));
        }
        text
    }

    #[test]
    fn no_vehicles_is_an_error() {
        let text = with_vehicles(&[]);
        assert_general_problem(&err(&text), &["no vehicles"]);
    }

    #[test]
    fn duplicate_ids_are_an_error() {
        let text = with_vehicles(&[("a", "reference"), ("b", "a"), ("a", "reference")]);
        let m = err(&text);
        let second = text.rfind("id = \"a\"").unwrap_or(0);
        let first_line = 1 + text[..text.find("id = \"a\"").unwrap_or(0)]
            .matches('\n')
            .count();
        let line = 1 + text[..second].matches('\n').count();
        assert_problem(
            &m,
            line,
            &[
                "duplicate vehicle id \"a\"",
                &format!("first defined at line {first_line}"),
            ],
        );
    }

    #[test]
    fn bad_ids_are_an_error() {
        for (id, needle) in [
            ("reference", "id \"reference\" is reserved"),
            ("", "vehicle #2: id is empty"),
            ("a b", "id \"a b\" contains ' '"),
            ("x/y", "contains '/'"),
            ("caf\u{e9}", "contains '\u{e9}'"),
        ] {
            let text = with_vehicles(&[("ok", "reference"), (id, "ok")]);
            let m = err(&text);
            assert_problem(&m, line_of(&text, &format!("id = \"{id}\"")), &[needle]);
        }
        let long = "v".repeat(65);
        let text = with_vehicles(&[(&long, "reference")]);
        assert_problem(
            &err(&text),
            line_of(&text, "id = \"vvv"),
            &["longer than 64 characters"],
        );
    }

    #[test]
    fn an_unknown_parent_is_an_error() {
        let text = with_vehicles(&[("a", "reference"), ("b", "ghost")]);
        assert_problem(
            &err(&text),
            line_of(&text, "parent = \"ghost\""),
            &["vehicle \"b\"", "parent \"ghost\""],
        );
    }

    #[test]
    fn a_vehicle_cannot_be_its_own_parent() {
        let text = with_vehicles(&[("a", "reference"), ("b", "b")]);
        assert_problem(
            &err(&text),
            line_of(&text, "parent = \"b\""),
            &["vehicle \"b\" is its own parent"],
        );
    }

    #[test]
    fn cycles_name_their_vehicles() {
        let text = with_vehicles(&[
            ("a", "reference"),
            ("x", "z"),
            ("y", "x"),
            ("z", "y"),
            ("w", "x"),
        ]);
        let m = err(&text);
        // Reported once, at the first vehicle of the cycle in file order.
        assert_problem(
            &m,
            line_of(&text, "parent = \"z\""),
            &["parent cycle \"x\" -> \"z\" -> \"y\" -> \"x\""],
        );
        assert_eq!(m.lines().count(), 1, "{m}");
    }

    #[test]
    fn two_disjoint_cycles_are_both_reported() {
        let text = with_vehicles(&[
            ("a", "b"),
            ("b", "a"),
            ("c", "reference"),
            ("d", "e"),
            ("e", "d"),
        ]);
        let m = err(&text);
        assert_problem(
            &m,
            line_of(&text, "parent = \"b\""),
            &["\"a\" -> \"b\" -> \"a\""],
        );
        assert_problem(
            &m,
            line_of(&text, "parent = \"e\""),
            &["\"d\" -> \"e\" -> \"d\""],
        );
    }

    // ---- headings ----------------------------------------------------------------------------

    #[test]
    fn an_unknown_heading_word_is_an_error() {
        let text = edit(
            BASE,
            "desired = { x = -1.0, y = 2.0, theta = 0.0 }",
            "desired = { x = -1.0, y = 2.0, theta = \"holonomic\" }",
        );
        assert_problem(
            &err(&text),
            line_of(&text, "theta = \"holonomic\""),
            &[
                "vehicle \"v1\"",
                "desired.theta = \"holonomic\"",
                "\"nonholonomic\"",
            ],
        );
    }

    #[test]
    fn a_unicycle_must_satisfy_eq_30() {
        let text = edit(
            BASE,
            "desired = { x = -1.0, y = 2.0, theta = 0.0 }",
            "desired = { x = -1.0, y = 2.0, theta = 0.0 }\nmodel = \"unicycle\"",
        );
        let m = err(&text);
        // Phi = (vy + omega x*) cos 0 - (vx - omega y*) sin 0 = 0.15.
        assert_problem(
            &m,
            line_of(&text, "desired = { x = -1.0, y = 2.0"),
            &[
                "vehicle \"v1\"",
                "unicycle",
                "Phi = 1.500000e-1",
                "theta = \"nonholonomic\"",
                "resolves to 0.11487",
            ],
        );
        // The same desired configuration is fine for a holonomic vehicle.
        ok(BASE);
        // And the suggested heading, as printed, works.
        let fix = format!(
            "{:?}",
            nonholonomic::heading(Twist::new(1.0, 0.0, -0.15), -1.0, 2.0)
        );
        assert!(m.contains(&format!("resolves to {fix}")), "{m}");
        ok(&text.replace("theta = 0.0 }\nmodel", &format!("theta = {fix} }}\nmodel")));
    }

    // ---- reporting ----------------------------------------------------------------------------

    #[test]
    fn every_semantic_problem_is_reported_in_file_order() {
        let text = edit(
            &edit(
                &edit(BASE, "dt = 0.01", "dt = -1.0"),
                "alpha = 0.6",
                "alpha = 0.0",
            ),
            "parent = \"v1\"",
            "parent = \"nobody\"",
        );
        let m = err(&text);
        let lines: Vec<&str> = m.lines().collect();
        assert_eq!(lines.len(), 3, "{m}");
        assert!(
            lines[0].starts_with(&format!("{SOURCE}:{}:", line_of(&text, "dt = -1.0"))),
            "{m}"
        );
        assert!(lines[1].contains("law.alpha"), "{m}");
        assert!(lines[2].contains("\"nobody\""), "{m}");
        match parse(&text, Path::new(SOURCE)) {
            Err(e @ ScenarioError::Invalid { .. }) => {
                assert_eq!(e.diagnostics().len(), 3);
                assert_eq!(e.path(), Path::new(SOURCE));
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn an_unreadable_file_is_an_error_naming_it() {
        let missing = Path::new("/nonexistent/dir/scenario.toml");
        let m = load(missing).map(|_| ()).unwrap_err().to_string();
        assert!(
            m.starts_with("/nonexistent/dir/scenario.toml: cannot read"),
            "{m}"
        );
        assert!(matches!(
            load(missing),
            Err(ScenarioError::Read(
                formation_core::bounded_read::ReadError::Unreadable { .. }
            ))
        ));
    }

    #[test]
    fn a_file_that_is_not_utf8_is_an_error_with_its_place() {
        let file = tempfile::Builder::new()
            .prefix("formation-test-latin1-")
            .suffix(".toml")
            .tempfile()
            .unwrap_or_else(|e| panic!("{e}"));
        let path = file.path();
        std::fs::write(path, b"name = \"x\"\nt0 = 0.0 # caf\xe9\n")
            .unwrap_or_else(|e| panic!("{e}"));
        let m = load(path).map(|_| ()).unwrap_err().to_string();
        assert!(m.starts_with(&format!("{}:2:15: ", path.display())), "{m}");
        assert!(m.contains("not valid UTF-8"), "{m}");
    }

    #[test]
    fn deep_nesting_is_an_error_not_a_crash() {
        let deep = format!("name = {}{}", "[".repeat(100_000), "]".repeat(100_000));
        let m = err(&deep);
        assert!(m.starts_with(SOURCE), "{m}");
    }

    // ---- generated scenarios -----------------------------------------------------------------

    fn generated(shape: Shape, n: usize, seed: u64) -> Scenario<Se2> {
        let text = generate(shape, n, seed);
        match parse(&text, Path::new("generated.toml")) {
            Ok(s) => s,
            Err(e) => panic!("{shape} {n} {seed}:\n{e}"),
        }
    }

    #[test]
    fn generated_scenarios_are_valid_for_every_size() {
        for shape in Shape::ALL {
            for n in (1..=40).chain([63, 64, 100, 255, 256, 512, 1000, 1024]) {
                let s = generated(shape, n, n as u64 * 31 + 7);
                assert_eq!(s.vehicles.len(), n);
                let ids: Vec<String> = (1..=n).map(|i| format!("v{i}")).collect();
                assert!(s.vehicles.iter().map(|v| &v.id).eq(ids.iter()));
                assert_eq!(
                    (s.t0, s.tf, s.t_end, s.dt, s.tolerance),
                    (0.0, 5.0, 6.0, 0.01, 1e-3)
                );
                assert_eq!((s.steps_to_tf, s.steps_total), (500, 600));
                assert_eq!(s.law.kind, LawKind::Switching);
                assert_eq!(s.reference.twist, Twist::new(1.0, 0.0, -0.15));
                assert!(s.vehicles.iter().all(|v| v.desired != Se2::IDENTITY));
                let depth = s.depth();
                match shape {
                    Shape::Chain => assert_eq!(depth, n),
                    Shape::Star => assert_eq!(depth, 1),
                    Shape::Binary => assert_eq!(depth, n.ilog2() as usize + 1),
                    Shape::Random => assert!(depth >= 1 && depth <= n),
                }
            }
        }
    }

    #[test]
    fn generated_poses_are_scattered_and_headings_varied() {
        let s = generated(Shape::Star, 50, 3);
        let distinct = |f: &dyn Fn(&Vehicle<Se2>) -> f64| {
            let mut v: Vec<f64> = s.vehicles.iter().map(f).collect();
            v.sort_by(f64::total_cmp);
            v.dedup();
            v.len()
        };
        assert!(distinct(&|v| v.pose.x) > 40);
        assert!(distinct(&|v| v.pose.theta()) > 40);
        assert!(distinct(&|v| v.desired.theta()) > 40);
        assert!(
            s.vehicles.iter().all(|v| v.desired.x < 0.0),
            "desired offsets are behind the parent"
        );
    }

    #[test]
    fn a_random_tree_of_64_is_deep() {
        for seed in [0, 1, 42, 2024] {
            let s = generated(Shape::Random, 64, seed);
            assert!(s.depth() >= 5, "seed {seed}: depth {}", s.depth());
        }
        // Different seeds, different trees.
        assert_ne!(
            generate(Shape::Random, 64, 1),
            generate(Shape::Random, 64, 2)
        );
        assert_eq!(
            generate(Shape::Random, 64, 1),
            generate(Shape::Random, 64, 1)
        );
    }

    #[test]
    fn random_trees_branch() {
        let s = generated(Shape::Random, 64, 42);
        let parents_with_two = (0..64)
            .filter(|&k| s.children(Parent::Vehicle(k)).count() >= 2)
            .count();
        assert!(parents_with_two > 0, "a random tree is not just a chain");
    }

    #[test]
    fn shapes_parse_from_their_names() {
        for shape in Shape::ALL {
            assert_eq!(shape.to_string().parse::<Shape>(), Ok(shape));
        }
        assert_eq!("random".parse::<Shape>(), Ok(Shape::Random));
        let e = "ring".parse::<Shape>().map(|_| ()).unwrap_err().to_string();
        assert!(e.contains("\"ring\"") && e.contains("chain"), "{e}");
    }

    #[test]
    fn zero_generated_vehicles_is_rejected_by_validation() {
        let m = parse(&generate(Shape::Chain, 0, 0), Path::new("g.toml"))
            .map(|_| ())
            .unwrap_err()
            .to_string();
        assert!(m.contains("no vehicles"), "{m}");
    }

    // ---- never a panic -----------------------------------------------------------------------

    fn examples() -> Vec<String> {
        [EXAMPLE_1, EXAMPLE_2, EXAMPLE_3]
            .iter()
            .map(|p| std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{p}: {e}")))
            .chain([BASE.to_owned(), generate(Shape::Random, 6, 9)])
            .collect()
    }

    #[derive(Debug, Clone)]
    enum Mutation {
        FlipByte { at: usize, bits: u8 },
        Truncate { at: usize },
        DeleteLine { line: usize },
        DuplicateLine { line: usize },
        InsertByte { at: usize, byte: u8 },
    }

    fn mutation() -> impl Strategy<Value = Mutation> {
        prop_oneof![
            (any::<usize>(), 1u8..=255).prop_map(|(at, bits)| Mutation::FlipByte { at, bits }),
            any::<usize>().prop_map(|at| Mutation::Truncate { at }),
            any::<usize>().prop_map(|line| Mutation::DeleteLine { line }),
            any::<usize>().prop_map(|line| Mutation::DuplicateLine { line }),
            (
                any::<usize>(),
                prop::sample::select(b"=[]{}\"'#.,-+0123456789enaif \n\t\\".to_vec())
            )
                .prop_map(|(at, byte)| Mutation::InsertByte { at, byte }),
        ]
    }

    fn mutate(text: &str, mutations: &[Mutation]) -> String {
        let mut bytes = text.as_bytes().to_vec();
        for m in mutations {
            match *m {
                Mutation::FlipByte { at, bits } => {
                    if !bytes.is_empty() {
                        let i = at % bytes.len();
                        bytes[i] ^= bits;
                    }
                }
                Mutation::Truncate { at } => bytes.truncate(at % (bytes.len() + 1)),
                Mutation::DeleteLine { line } | Mutation::DuplicateLine { line } => {
                    let mut lines: Vec<Vec<u8>> =
                        bytes.split(|&b| b == b'\n').map(<[u8]>::to_vec).collect();
                    let i = line % lines.len();
                    if matches!(m, Mutation::DeleteLine { .. }) {
                        lines.remove(i);
                    } else {
                        let copy = lines[i].clone();
                        lines.insert(i, copy);
                    }
                    bytes = lines.join(&b'\n');
                }
                Mutation::InsertByte { at, byte } => bytes.insert(at % (bytes.len() + 1), byte),
            }
        }
        String::from_utf8_lossy(&bytes).into_owned()
    }

    /// Parses without panicking; an error's every line starts with the source path.
    fn check_total(text: &str) -> Result<(), TestCaseError> {
        let source = Path::new("fuzz/case.toml");
        match parse(text, source) {
            Ok(s) => {
                prop_assert!(!s.vehicles.is_empty());
                prop_assert_eq!(s.order.len(), s.vehicles.len());
            }
            Err(e) => {
                let shown = e.to_string();
                prop_assert!(!shown.is_empty());
                for line in shown.lines() {
                    prop_assert!(line.starts_with("fuzz/case.toml"), "{}", line);
                }
            }
        }
        Ok(())
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

        #[test]
        fn arbitrary_strings_never_panic(text in any::<String>()) {
            check_total(&text)?;
        }

        #[test]
        fn toml_like_strings_never_panic(text in "[a-z_0-9=\\[\\]{}\"'., \n#+-]{0,300}") {
            check_total(&text)?;
        }

        #[test]
        fn mutated_examples_never_panic(
            which in 0usize..5,
            mutations in prop::collection::vec(mutation(), 1..6),
        ) {
            let examples = examples();
            let text = mutate(&examples[which % examples.len()], &mutations);
            check_total(&text)?;
        }
    }
}
