//! The `host` keys of scenario files (issue 9): defaults, placement, cross-host edges,
//! every bad host name at its position, the reserved `gateway-` ids, and fuzzed names.

// Named `scenario_*` so that `cargo test -p formation-runtime scenario` runs them too.
mod scenario_hosts {

    use formation_core::scenario::{
        Agent, DEFAULT_HOST, Edge, Placement, Position, Scenario, check_host_name, load, parse,
    };
    use formation_lie::Se2;
    use proptest::prelude::*;
    use std::path::Path;

    const EXAMPLE_3: &str = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/paper-example-3.toml"
    );
    const TWO_HOSTS: &str = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/two-hosts.toml"
    );

    const SOURCE: &str = "cases/hosts.toml";

    /// reference -> v1 -> v2, with a `[monitor]` table; tests add `host` keys to it.
    const BASE: &str = r#"name = "base"
t0 = 0.0
tf = 5.0
dt = 0.01

[law]
kind = "switching"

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

[monitor]
tolerance = 1e-3
"#;

    /// Where a `host = ...` line goes: after the named agent's table header or id.
    #[derive(Debug, Clone, Copy)]
    enum Slot {
        Reference,
        V1,
        V2,
        Monitor,
    }

    impl Slot {
        const ALL: [Slot; 4] = [Slot::Reference, Slot::V1, Slot::V2, Slot::Monitor];

        fn anchor(self) -> &'static str {
            match self {
                Slot::Reference => "[reference]\n",
                Slot::V1 => "id = \"v1\"\n",
                Slot::V2 => "id = \"v2\"\n",
                Slot::Monitor => "[monitor]\n",
            }
        }

        fn agent(self) -> Agent {
            match self {
                Slot::Reference => Agent::Reference,
                Slot::V1 => Agent::Vehicle(0),
                Slot::V2 => Agent::Vehicle(1),
                Slot::Monitor => Agent::Monitor,
            }
        }

        /// How the error message names the key.
        fn key(self) -> &'static str {
            match self {
                Slot::Reference => "reference.host",
                Slot::V1 => "vehicle \"v1\": host",
                Slot::V2 => "vehicle \"v2\": host",
                Slot::Monitor => "monitor.host",
            }
        }
    }

    /// BASE with `host = <value>` (`value` is TOML, e.g. `"alpha"`) in each slot given.
    fn with_hosts(hosts: &[(Slot, &str)]) -> String {
        let mut text = BASE.to_owned();
        for (slot, value) in hosts {
            let anchor = slot.anchor();
            assert_eq!(text.matches(anchor).count(), 1, "{anchor:?}");
            text = text.replacen(anchor, &format!("{anchor}host = {value}\n"), 1);
        }
        text
    }

    /// A TOML string literal holding `s` exactly.
    fn quoted(s: &str) -> String {
        toml::Value::String(s.to_owned()).to_string()
    }

    fn ok(text: &str) -> Scenario<Se2> {
        parse(text, Path::new(SOURCE)).unwrap_or_else(|e| panic!("{e}\n--- text ---\n{text}"))
    }

    fn err(text: &str) -> String {
        match parse(text, Path::new(SOURCE)) {
            Ok(_) => panic!("expected an error for:\n{text}"),
            Err(e) => e.to_string(),
        }
    }

    /// The 1-based line and column of the (single) occurrence of `needle`.
    fn position_of(text: &str, needle: &str) -> Position {
        assert_eq!(
            text.matches(needle).count(),
            1,
            "{needle:?} must occur once"
        );
        Position::of_offset(text, text.find(needle).unwrap_or(0))
    }

    /// Asserts that one line of `message` starts with `SOURCE:line:column:` and has every needle.
    #[track_caller]
    fn assert_at(message: &str, at: Position, needles: &[&str]) {
        let prefix = format!("{SOURCE}:{}:{}: ", at.line, at.column);
        let found = message
            .lines()
            .any(|l| l.starts_with(&prefix) && needles.iter().all(|n| l.contains(n)));
        assert!(
            found,
            "no line starting with {prefix:?} containing {needles:?} in:\n{message}"
        );
    }

    fn hosts(s: &Scenario<Se2>) -> Vec<&str> {
        s.placement.hosts().iter().map(String::as_str).collect()
    }

    // ---- defaults ------------------------------------------------------------------------------

    #[test]
    fn without_host_keys_everyone_is_on_the_default_host() {
        let s = ok(BASE);
        assert_eq!(s.placement, Placement::default());
        assert_eq!(DEFAULT_HOST, "local");
        assert!(!s.placement.is_explicit() && !s.is_multi_host());
        assert!(s.agents().all(|a| s.host_of(a) == "local"));
        assert!(s.cross_host_edges().is_empty());
    }

    #[test]
    fn agents_without_a_host_live_on_the_references() {
        let s = ok(&with_hosts(&[(Slot::Reference, "\"alpha\"")]));
        assert_eq!(hosts(&s), ["alpha"]);
        assert!(s.placement.is_explicit() && !s.is_multi_host());
        assert!(s.agents().all(|a| s.host_of(a) == "alpha"));
        assert!(s.cross_host_edges().is_empty());
        assert_eq!(
            s.describe_placement(),
            "hosts: alpha (reference, v1, v2, monitor); no edge crosses hosts"
        );
    }

    #[test]
    fn a_reference_without_a_host_is_on_local() {
        let s = ok(&with_hosts(&[(Slot::V2, "\"bravo\"")]));
        assert_eq!(hosts(&s), ["local", "bravo"]);
        assert_eq!(s.host_of(Agent::Reference), "local");
        assert_eq!(s.host_of(Agent::Vehicle(0)), "local");
        assert_eq!(s.host_of(Agent::Vehicle(1)), "bravo");
        assert_eq!(s.host_of(Agent::Monitor), "local");
        let v2 = Agent::Vehicle(1);
        assert_eq!(
            s.cross_host_edges(),
            [
                Edge {
                    from: Agent::Vehicle(0),
                    to: v2
                },
                Edge {
                    from: v2,
                    to: Agent::Monitor
                },
            ]
        );
        assert_eq!(
            s.describe_placement(),
            "hosts: local (reference, v1, monitor), bravo (v2); 2 edges cross hosts: v1->v2, v2->monitor"
        );
    }

    #[test]
    fn hosts_are_listed_reference_first_then_by_first_appearance() {
        let s = ok(&with_hosts(&[
            (Slot::Monitor, "\"m\""),
            (Slot::V2, "\"b\""),
            (Slot::V1, "\"c\""),
        ]));
        assert_eq!(hosts(&s), ["local", "c", "b", "m"]);
        let s = ok(&with_hosts(&[
            (Slot::Monitor, "\"a\""),
            (Slot::V1, "\"a\""),
            (Slot::Reference, "\"z\""),
            (Slot::V2, "\"z\""),
        ]));
        assert_eq!(hosts(&s), ["z", "a"]);
        assert_eq!(s.placement.host_index(Agent::Vehicle(1)), 0);
        // The monitor shares v1's host: only the tree's edges and the reference's cross.
        let edges: Vec<(&str, &str)> = s
            .cross_host_edges()
            .iter()
            .map(|e| (s.agent_id(e.from), s.agent_id(e.to)))
            .collect();
        assert_eq!(
            edges,
            [
                ("reference", "v1"),
                ("v1", "v2"),
                ("reference", "monitor"),
                ("v2", "monitor")
            ]
        );
    }

    #[test]
    fn host_keys_change_nothing_but_the_placement() {
        let plain = load(Path::new(EXAMPLE_3)).unwrap_or_else(|e| panic!("{e}"));
        let split = load(Path::new(TWO_HOSTS)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(plain.placement, Placement::default());
        let mut same = split.clone();
        same.name = plain.name.clone();
        same.source = plain.source.clone();
        same.placement = Placement::default();
        assert_eq!(same, plain);
    }

    // ---- scenarios/two-hosts.toml ----------------------------------------------------------------

    #[test]
    fn two_hosts_splits_example_3_with_edges_crossing_both_ways() {
        let s = load(Path::new(TWO_HOSTS)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(hosts(&s), ["alpha", "bravo"]);
        assert!(s.is_multi_host() && s.placement.is_explicit());
        let on: Vec<(&str, &str)> = s.agents().map(|a| (s.agent_id(a), s.host_of(a))).collect();
        assert_eq!(
            on,
            [
                ("reference", "alpha"),
                ("v1", "alpha"),
                ("v2", "bravo"),
                ("v3", "bravo"),
                ("v4", "alpha"),
                ("monitor", "alpha"),
            ]
        );
        let edges: Vec<(&str, &str)> = s
            .cross_host_edges()
            .iter()
            .map(|e| (s.agent_id(e.from), s.agent_id(e.to)))
            .collect();
        assert_eq!(
            edges,
            [
                ("v1", "v2"),
                ("v1", "v3"),
                ("v3", "v4"),
                ("v2", "monitor"),
                ("v3", "monitor")
            ]
        );
        // At least one tree edge each way.
        let tree_crossing = |from: &str, to: &str| {
            s.cross_host_edges().iter().any(|e| {
                matches!(e.to, Agent::Vehicle(_))
                    && s.host_of(e.from) == from
                    && s.host_of(e.to) == to
            })
        };
        assert!(tree_crossing("alpha", "bravo") && tree_crossing("bravo", "alpha"));
        let text = std::fs::read_to_string(TWO_HOSTS).unwrap_or_default();
        assert!(text.contains("v3 -> v4") && text.contains("v1 -> v2"));
    }

    // ---- bad host names ----------------------------------------------------------------------------

    #[test]
    fn every_bad_host_name_is_an_error_at_its_value() {
        let long = "h".repeat(33);
        let cases: [(&str, &str); 7] = [
            ("", "it is empty"),
            ("Alpha", "it contains 'A'"),
            ("a_b", "it contains '_'"),
            ("-a", "it starts with '-'"),
            (&long, "it is longer than 32 characters"),
            ("caf\u{e9}", "it contains '\u{e9}'"),
            ("a.b", "it contains '.'"),
        ];
        for slot in Slot::ALL {
            for (name, why) in cases {
                let value = quoted(name);
                let text = with_hosts(&[(slot, value.as_str())]);
                let m = err(&text);
                let at = position_of(&text, &format!("host = {value}"));
                let at = Position {
                    column: at.column + "host = ".len(),
                    ..at
                };
                assert_at(
                    &m,
                    at,
                    &[slot.key(), "is not a host name", why, "1 to 32 characters"],
                );
                assert_eq!(m.lines().count(), 1, "{m}");
            }
        }
        // The longest name is fine.
        let s = ok(&with_hosts(&[(Slot::V1, &quoted(&"h".repeat(32)))]));
        assert_eq!(s.host_of(Agent::Vehicle(0)).len(), 32);
    }

    #[test]
    fn a_host_that_is_not_a_string_is_a_type_error_naming_the_key() {
        let text = with_hosts(&[(Slot::V2, "3")]);
        let at = position_of(&text, "host = 3");
        assert_at(
            &err(&text),
            Position {
                column: at.column + "host = ".len(),
                ..at
            },
            &["host: invalid type"],
        );
    }

    #[test]
    fn bad_hosts_are_reported_with_the_other_problems_in_file_order() {
        let text = with_hosts(&[(Slot::Reference, "\"R\""), (Slot::Monitor, "\"-m\"")]).replacen(
            "dt = 0.01",
            "dt = -0.01",
            1,
        );
        let m = err(&text);
        let lines: Vec<&str> = m.lines().collect();
        assert_eq!(lines.len(), 3, "{m}");
        assert!(lines[0].contains("dt = -0.01"), "{m}");
        assert!(lines[1].contains("reference.host = \"R\""), "{m}");
        assert!(lines[2].contains("monitor.host = \"-m\""), "{m}");
    }

    #[test]
    fn a_vehicle_without_an_id_is_named_by_its_number() {
        let text = with_hosts(&[(Slot::V2, "\"B\"")]).replacen("id = \"v2\"", "id = \"\"", 1);
        assert_at(
            &err(&text),
            Position {
                column: 8,
                ..position_of(&text, "host = \"B\"")
            },
            &["vehicle #2: host = \"B\""],
        );
    }

    // ---- the reserved prefix -------------------------------------------------------------------

    #[test]
    fn gateway_ids_are_reserved() {
        for id in ["gateway-alpha", "gateway-", "gateway-x-1"] {
            let text = BASE.replace("\"v2\"", &quoted(id));
            let at = position_of(&text, &format!("id = {}", quoted(id)));
            assert_at(
                &err(&text),
                Position {
                    column: at.column + "id = ".len(),
                    ..at
                },
                &[
                    "vehicle #2",
                    &format!("id {}", quoted(id)),
                    "reserved for the per-host gateway agents",
                ],
            );
        }
        for id in ["gateway", "gateways-1", "my-gateway-1", "Gateway-a"] {
            let s = ok(&BASE.replace("\"v2\"", &quoted(id)));
            assert_eq!(s.vehicles[1].id, id);
        }
    }

    // ---- never a panic -----------------------------------------------------------------------------

    /// A name in `slot`: valid iff `check_host_name` accepts it; otherwise exactly one
    /// diagnostic, at the value, naming the key.
    fn check_random_host(slot: Slot, name: &str) -> Result<(), TestCaseError> {
        let value = quoted(name);
        let text = with_hosts(&[(slot, value.as_str())]);
        let needle = format!("host = {value}");
        let at = text.find(&needle).map(|i| i + "host = ".len()).unwrap_or(0);
        match parse(&text, Path::new(SOURCE)) {
            Ok(s) => {
                prop_assert!(check_host_name(name).is_ok(), "accepted {:?}", name);
                prop_assert_eq!(s.host_of(slot.agent()), name);
                prop_assert_eq!(
                    s.placement.is_multi_host(),
                    name != "local" && !matches!(slot, Slot::Reference)
                );
            }
            Err(e) => {
                prop_assert!(check_host_name(name).is_err(), "rejected {:?}: {}", name, e);
                let d = e.diagnostics();
                prop_assert_eq!(d.len(), 1, "{}", e);
                prop_assert_eq!(d[0].position, Some(Position::of_offset(&text, at)));
                prop_assert!(d[0].message.starts_with(slot.key()), "{}", e);
                prop_assert!(d[0].message.contains("is not a host name"), "{}", e);
            }
        }
        Ok(())
    }

    fn slot() -> impl Strategy<Value = Slot> {
        prop::sample::select(Slot::ALL.to_vec())
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

        #[test]
        fn host_like_names_validate_or_fail_at_their_value(
            slot in slot(),
            name in "[a-z0-9A-Z_.-]{0,40}",
        ) {
            check_random_host(slot, &name)?;
        }

        #[test]
        fn valid_looking_names_validate(slot in slot(), name in "[a-z0-9][a-z0-9-]{0,31}") {
            prop_assert!(check_host_name(&name).is_ok());
            check_random_host(slot, &name)?;
        }

        #[test]
        fn arbitrary_names_never_panic(slot in slot(), name in any::<String>()) {
            check_random_host(slot, &name)?;
        }
    }
}
