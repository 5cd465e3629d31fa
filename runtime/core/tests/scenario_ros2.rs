//! A vehicle's `ros2` key: its defaults, its full form on both groups, and every
//! mistake told at its place with nothing else accepted.

use formation_core::plant::{CmdType, KeyStyle, PoseType};
use formation_core::scenario::{AnyScenario, parse_any};
use formation_lie::{LieGroup, Se2};
use std::path::Path;

const EXAMPLE_3: &str = include_str!("../../../scenarios/paper-example-3.toml");
const SE3_HELIX: &str = include_str!("../../../scenarios/se3-helix-4.toml");

/// `text` with `line` added to the vehicle whose `id = "<id>"` line it finds.
fn with_key(text: &str, id: &str, line: &str) -> String {
    let marker = format!("id = \"{id}\"\n");
    let at = text.find(&marker).expect("the vehicle") + marker.len();
    format!("{}{line}\n{}", &text[..at], &text[at..])
}

fn error_of(text: &str) -> String {
    match parse_any(text, Path::new("robots.toml")) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_bare_ros2_key_takes_every_default() {
    let text = with_key(EXAMPLE_3, "v1", "ros2 = {}");
    let AnyScenario::Se2(s) = parse_any(&text, Path::new("robots.toml")).unwrap() else {
        panic!("SE(2)")
    };
    let r = s.vehicles[0].ros2.as_ref().expect("a robot");
    assert_eq!(r.namespace, "/v1");
    assert_eq!(r.cmd_topic(), "/v1/cmd_vel");
    assert_eq!(r.pose_topic(), "/v1/odom");
    assert_eq!(
        (r.cmd_type, r.pose_type),
        (CmdType::Twist, PoseType::Odometry)
    );
    assert_eq!((r.domain, r.stale_after, r.start_tolerance), (0, 0.2, 0.5));
    assert_eq!(r.frame, Se2::IDENTITY);
    assert_eq!(r.keys, KeyStyle::RmwZenoh);
    assert!(s.vehicles[1..].iter().all(|v| v.ros2.is_none()));
    assert_eq!(s.robots().count(), 1);
}

#[test]
fn the_full_form_is_read_on_both_groups() {
    let full = "ros2 = { namespace = \"/robot1\", cmd = \"/drive\", cmd_type = \"TwistStamped\", \
        pose = \"pose\", pose_type = \"PoseStamped\", domain = 7, frame = { x = 1.0, y = -2.0, theta = 0.5 }, \
        stale_after = 0.5, start_tolerance = 0.1, keys = \"ros2dds\" }";
    let text = with_key(EXAMPLE_3, "v2", full);
    let AnyScenario::Se2(s) = parse_any(&text, Path::new("robots.toml")).unwrap() else {
        panic!("SE(2)")
    };
    let r = s.vehicles[1].ros2.as_ref().unwrap();
    assert_eq!(r.cmd_topic(), "/drive");
    assert_eq!(r.pose_topic(), "/robot1/pose");
    assert_eq!(
        (r.cmd_type, r.pose_type),
        (CmdType::TwistStamped, PoseType::PoseStamped)
    );
    assert_eq!((r.domain, r.stale_after, r.start_tolerance), (7, 0.5, 0.1));
    assert_eq!(r.keys, KeyStyle::Ros2Dds);
    assert!(Se2::norm(r.frame.between(&Se2::new(1.0, -2.0, 0.5)).log()) < 1e-15);

    let first = SE3_HELIX
        .split("id = \"")
        .nth(1)
        .and_then(|rest| rest.split('"').next())
        .expect("a vehicle id");
    let text = with_key(
        SE3_HELIX,
        first,
        "ros2 = { frame = { x = 1.0, y = 0.0, z = 2.0, roll = 0.0, pitch = 0.0, yaw = 0.3 } }",
    );
    let AnyScenario::Se3(s) = parse_any(&text, Path::new("robots.toml")).unwrap() else {
        panic!("SE(3)")
    };
    let r = s.vehicles[0].ros2.as_ref().unwrap();
    assert_eq!(r.frame.p, [1.0, 0.0, 2.0]);
}

#[test]
fn every_mistake_is_told_at_its_place() {
    let cases = [
        (
            "ros2 = { namespace = \"robot1\" }",
            "ros2.namespace = \"robot1\" must start with '/'",
        ),
        ("ros2 = { namespace = \"/robot-1\" }", "contains '-'"),
        (
            "ros2 = { cmd = \"cmd//vel\" }",
            "ros2.cmd = \"cmd//vel\" must not contain '//'",
        ),
        (
            "ros2 = { pose = \"9odom\" }",
            "ros2.pose = \"9odom\" has a part starting with a digit",
        ),
        (
            "ros2 = { domain = 233 }",
            "ros2.domain = 233 must lie from 0 to 232",
        ),
        (
            "ros2 = { domain = -1 }",
            "ros2.domain = -1 must lie from 0 to 232",
        ),
        (
            "ros2 = { stale_after = 0.0 }",
            "ros2.stale_after = 0.0 must lie above 0",
        ),
        (
            "ros2 = { stale_after = 60.0 }",
            "ros2.stale_after = 60.0 must lie above 0",
        ),
        (
            "ros2 = { start_tolerance = -1.0 }",
            "ros2.start_tolerance = -1.0 must not be negative",
        ),
        (
            "ros2 = { cmd_type = \"Twist3\" }",
            "unknown variant `Twist3`",
        ),
        ("ros2 = { pose_type = \"Pose\" }", "unknown variant `Pose`"),
        ("ros2 = { frame = { x = 1.0, y = 0.0 } }", "theta"),
        (
            "ros2 = { frame = { x = 1.0, y = 0.0, z = 1.0, theta = 0.0 } }",
            "z",
        ),
        ("ros2 = { speed = 1.0 }", "unknown key `speed`"),
        ("ros2 = { keys = \"dds\" }", "unknown variant `dds`"),
    ];
    for (line, expected) in cases {
        let text = with_key(EXAMPLE_3, "v1", line);
        let e = error_of(&text);
        assert!(e.contains(expected), "{line}: {e}");
        // At its place: the file, a line and a column.
        assert!(e.starts_with("robots.toml:"), "{line}: {e}");
        let place: Vec<&str> = e.splitn(4, ':').collect();
        assert!(
            place.len() == 4
                && place[1].parse::<usize>().is_ok()
                && place[2].parse::<usize>().is_ok(),
            "{line}: {e}"
        );
    }
}

#[test]
fn two_robots_on_one_command_topic_are_refused_but_other_domains_may_share_it() {
    let text = with_key(EXAMPLE_3, "v1", "ros2 = { namespace = \"/r\" }");
    let text = with_key(&text, "v2", "ros2 = { namespace = \"/r\" }");
    let e = error_of(&text);
    assert!(
        e.contains(
            "vehicle \"v2\": ros2 command topic /r/cmd_vel (domain 0) is vehicle \"v1\"'s too"
        ),
        "{e}"
    );
    let text = with_key(EXAMPLE_3, "v1", "ros2 = { namespace = \"/r\" }");
    let text = with_key(&text, "v2", "ros2 = { namespace = \"/r\", domain = 1 }");
    assert!(parse_any(&text, Path::new("robots.toml")).is_ok());
}

#[test]
fn an_id_that_is_no_ros_2_name_needs_a_namespace() {
    let text = EXAMPLE_3.replace("\"v1\"", "\"v-1\"");
    let text = with_key(&text, "v-1", "ros2 = {}");
    let e = error_of(&text);
    assert!(
        e.contains("the default namespace \"/v-1\" contains '-'"),
        "{e}"
    );
    assert!(
        e.contains("; give ros2.namespace") && e.starts_with("robots.toml:22:"),
        "{e}"
    );
    let text = EXAMPLE_3.replace("\"v1\"", "\"v-1\"");
    let text = with_key(&text, "v-1", "ros2 = { namespace = \"/v1\" }");
    assert!(parse_any(&text, Path::new("robots.toml")).is_ok());
}
