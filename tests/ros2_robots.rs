//! Robots over ROS 2 (rmw_zenoh's wire format on real Zenoh sessions, real
//! processes, real signals): a realtime launch drives `formation robot` and an
//! independent Python robot (rosbags + eclipse-zenoh) to the formation and judges
//! their measured poses; a robot that goes silent is stopped and its outage
//! recorded; every ending of a launch stops the robots, and a SIGKILLed vehicle's
//! robot is stopped on its behalf; a silent robot, a robot far from its pose, bad
//! payloads and wrong types are each told or counted, never applied.
//!
//! The Python robot is `FORMATION_PYTHON` (else `target/python/bin/python`) with the
//! packages of runtime/ros2/tests/requirements.txt; without them its tests say so
//! and pass, unless `FORMATION_REQUIRE_PYTHON=1` (as `.ci/run` sets).

mod common;

use common::*;
use formation_runtime::transport::monotonic_ns;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Realtime runs of this file take turns: each is paced by the wall clock, and two
/// at once on two cores would measure each other.
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

fn turn() -> std::sync::MutexGuard<'static, ()> {
    ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner())
}

/// Example 3's four robots (lag 0.05 s) until `t_end`, written in `dir`, with
/// `extra` lines added to the top level.
fn example_3_robots(dir: &TestDir, t_end: &str, extra: &str) -> PathBuf {
    let text = std::fs::read_to_string(scenario("ros2-example-3.toml")).expect("scenario");
    let text = text.replace("t_end = 10.0", &format!("t_end = {t_end}"));
    let at = text.find("[reference]").expect("[reference]");
    let text = format!("{}{extra}\n{}", &text[..at], &text[at..]);
    let path = dir.path("robots.toml");
    std::fs::write(&path, text).expect("writing the scenario");
    path
}

/// One robot, `v1` at (-2, 1, 0) following the reference, with `ros2` as given.
fn one_robot(dir: &TestDir, t_end: &str, ros2: &str) -> PathBuf {
    let text = format!(
        r#"name = "one-robot"
t0 = 0.0
tf = 3.0
t_end = {t_end}
dt = 0.01
[law]
kind = "switching"
alpha = 0.6
[reference]
pose = {{ x = 0.0, y = 0.0, theta = 0.0 }}
twist = {{ vx = 0.5, vy = 0.0, omega = 0.1 }}
[[vehicles]]
id = "v1"
parent = "reference"
pose = {{ x = -2.0, y = 1.0, theta = 0.0 }}
desired = {{ x = -1.0, y = 0.0, theta = 0.0 }}
ros2 = {ros2}
[monitor]
tolerance = 0.05
"#
    );
    let path = dir.path("one-robot.toml");
    std::fs::write(&path, text).expect("writing the scenario");
    path
}

/// `formation robot FILE --listen tcp/127.0.0.1:PORT --report REPORT`, once it says
/// it serves.
fn formation_robot(file: &Path, port: u16, report: &Path) -> Child {
    let mut child = Command::new(FORMATION)
        .args(["robot", file.to_str().unwrap()])
        .args(["--listen", &format!("tcp/127.0.0.1:{port}")])
        .arg("--report")
        .arg(report)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starting formation robot");
    let err = child.stderr.take().expect("stderr");
    let mut line = String::new();
    std::io::BufRead::read_line(&mut std::io::BufReader::new(err), &mut line).expect("a line");
    assert!(line.starts_with("formation robot: "), "{line}");
    child
}

/// Sends `signal` to `child` (a process this test started and has not reaped).
fn signal(child: &Child, signal: i32) {
    // SAFETY: kill(2) of a child this test started and still holds.
    unsafe { libc::kill(child.id() as i32, signal) };
}

/// Ends a robot with SIGINT and reads its report.
fn robot_report(mut child: Child, report: &Path) -> serde_json::Value {
    signal(&child, libc::SIGINT);
    let status = child.wait().expect("the robot ends");
    assert!(status.success(), "the robot exits 0 on SIGINT: {status}");
    json(report)
}

/// `formation launch FILE --mode realtime --out OUT --ros2-connect PORT EXTRA...`.
fn launch(file: &Path, out: &Path, port: u16, extra: &[&str]) -> Output {
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let mut args = vec![
        "launch",
        file.to_str().unwrap(),
        "--mode",
        "realtime",
        "--out",
        out.to_str().unwrap(),
        "--ros2-connect",
        &endpoint,
    ];
    args.extend_from_slice(extra);
    formation_within(&args, Duration::from_secs(120))
}

/// `formation launch FILE --mode realtime --out OUT --ros2-connect PORT` in the
/// background, handed back `running` after every agent was spawned (agents.json).
fn running_launch(file: &Path, out: &Path, port: u16, running: Duration) -> Child {
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let launcher = Command::new(FORMATION)
        .args([
            "launch",
            file.to_str().unwrap(),
            "--mode",
            "realtime",
            "--out",
        ])
        .arg(out)
        .args(["--ros2-connect", &endpoint])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("a launch");
    let began = Instant::now();
    while !out.join("agents.json").exists() {
        assert!(began.elapsed() < Duration::from_secs(30), "no agents.json");
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(running);
    launcher
}

fn robots_of(report: &serde_json::Value) -> Vec<serde_json::Value> {
    assert_eq!(report["robots"]["measured"], true, "{report}");
    report["robots"]["vehicles"]
        .as_array()
        .expect("robot records")
        .clone()
}

/// The robot record of vehicle `id` in a report.
fn record_of<'a>(robots: &'a [serde_json::Value], id: &str) -> &'a serde_json::Value {
    robots
        .iter()
        .find(|r| r["id"] == id)
        .unwrap_or_else(|| panic!("no robot record of {id}"))
}

#[test]
fn a_realtime_launch_drives_formation_robots_to_the_formation_and_judges_their_measured_poses() {
    let _turn = turn();
    let dir = TestDir::new("ros2-formation-robot");
    let file = example_3_robots(&dir, "6.0", "");
    let port = free_port();
    let robot_file = dir.path("robot.json");
    let robots = formation_robot(&file, port, &robot_file);
    let out = dir.path("run");
    let done = launch(&file, &out, port, &[]);
    let account = robot_report(robots, &robot_file);
    assert_eq!(code(&done), 0, "{}{}", stdout(&done), stderr(&done));
    let report = json(&out.join("report.json"));
    let records = robots_of(&report);
    assert_eq!(records.len(), 4);
    let steps = 601;
    for id in ["v1", "v2", "v3", "v4"] {
        let r = record_of(&records, id);
        // Every step commanded the robot; none was stopped for want of a pose.
        assert_eq!(r["commands"], steps, "{r}");
        assert_eq!(
            (r["stops"].as_u64(), r["outage_s"].as_f64()),
            (Some(0), Some(0.0))
        );
        // Odometry at 50 Hz for 6 s.
        assert!(r["poses"].as_u64().unwrap() > 250, "{r}");
        assert_eq!(
            (r["malformed"].as_u64(), r["wrong_type"].as_u64()),
            (Some(0), Some(0))
        );
        // Each measured pose was at most a few periods of the robot's old.
        let age = &r["pose_age"];
        assert!(age["p50_ms"].as_f64().unwrap() < 60.0, "{r}");
        let v = vehicle(&report, id);
        assert!(
            v["terminal_error"].as_f64().unwrap() < 0.05,
            "{id} reaches the formation: {v}"
        );
    }
    // Each robot vehicle's pose age at each step, in inputs.csv beside its parent's.
    let inputs = std::fs::read_to_string(out.join("inputs.csv")).expect("inputs.csv");
    let mut rows = inputs.lines();
    assert_eq!(
        rows.next(),
        Some("step,id,input,input_step,input_age_ns,received_ns,pose_age_ns")
    );
    let mut aged = 0;
    for row in rows {
        let (rest, age) = row.rsplit_once(',').expect("a row");
        if rest.contains(",reference,") {
            assert_eq!(age, "", "{row}");
        } else {
            let ns: u64 = age.parse().unwrap_or_else(|_| panic!("an age: {row}"));
            assert!(ns < 100_000_000, "{row}");
            aged += 1;
        }
    }
    assert_eq!(aged, 4 * steps, "every step of every robot vehicle");
    // The file reads back with its column (the MCAP export takes it).
    let r = formation_within(
        &["export", out.to_str().unwrap(), "--mcap"],
        Duration::from_secs(60),
    );
    assert_eq!(code(&r), 0, "{}", stderr(&r));
    // The robots took every command, and the last ones were a stop.
    for r in account.as_array().expect("robot accounts") {
        assert!(r["commands"].as_u64().unwrap() >= steps as u64, "{r}");
        assert_eq!(r["malformed"], 0, "{r}");
        assert!(!r["stops_ns"].as_array().unwrap().is_empty(), "{r}");
        let last_nonzero = r["last_nonzero_ns"][0].as_u64().unwrap();
        let stop = r["first_zero_after_ns"][0]
            .as_u64()
            .expect("a stop after the last command");
        assert!(stop > last_nonzero);
    }
    assert_nothing_left(&out);
}

/// The interpreter with rosbags and eclipse-zenoh, if any.
fn python() -> Option<PathBuf> {
    let required = std::env::var_os("FORMATION_REQUIRE_PYTHON").is_some_and(|v| v == "1");
    let candidate = std::env::var_os("FORMATION_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo().join("target/python/bin/python"));
    let probe = Command::new(&candidate)
        .args(["-c", "import rosbags, zenoh"])
        .output();
    if probe.as_ref().is_ok_and(|o| o.status.success()) {
        return Some(candidate);
    }
    let why = format!(
        "{}: no rosbags and zenoh packages (pip install -r runtime/ros2/tests/requirements.txt)",
        candidate.display()
    );
    assert!(!required, "{why}");
    eprintln!("skipped: {why}");
    None
}

/// The Python robot on `port` (it listens), one per namespace, in the background.
fn python_robot(
    python: &Path,
    port: u16,
    robots: &[(&str, &str)],
    extra: &[&str],
    report: &Path,
) -> Child {
    let mut command = Command::new(python);
    command
        .arg(repo().join("runtime/ros2/tests/python_robot.py"))
        .args(["--listen", &format!("tcp/127.0.0.1:{port}")])
        .arg("--report")
        .arg(report)
        .args(extra);
    for (namespace, pose) in robots {
        // `--pose=` since a pose may start with '-'.
        command
            .args(["--namespace", namespace])
            .arg(format!("--pose={pose}"));
    }
    let mut child = command
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("starting the Python robot");
    let out = child.stdout.take().expect("stdout");
    let mut line = String::new();
    std::io::BufRead::read_line(&mut std::io::BufReader::new(out), &mut line).expect("a line");
    assert_eq!(line.trim(), "ready");
    child
}

const EXAMPLE_3_POSES: [(&str, &str); 4] = [
    ("/robot1", "1.0,-6.0,0.0"),
    ("/robot2", "-2.0,15.0,-1.5707963267948966"),
    ("/robot3", "-10.0,8.0,1.0471975511965976"),
    ("/robot4", "-15.0,0.0,0.5235987755982988"),
];

#[test]
fn the_same_launch_drives_an_independent_python_robot_and_never_applies_its_junk() {
    let Some(python) = python() else { return };
    let _turn = turn();
    let dir = TestDir::new("ros2-python-robot");
    let file = example_3_robots(&dir, "6.0", "");
    let port = free_port();
    let report_file = dir.path("python.json");
    // It also publishes, ten times a second, a truncated Odometry and a PoseStamped
    // on each odometry topic.
    let robot = python_robot(
        &python,
        port,
        &EXAMPLE_3_POSES,
        &["--junk", "--graph-after", "3.0"],
        &report_file,
    );
    let out = dir.path("run");
    let done = launch(&file, &out, port, &[]);
    let account = robot_report(robot, &report_file);
    // Its robots integrate without lag: still within the tolerance.
    assert_eq!(code(&done), 0, "{}{}", stdout(&done), stderr(&done));
    let report = json(&out.join("report.json"));
    let records = robots_of(&report);
    for (k, id) in ["v1", "v2", "v3", "v4"].iter().enumerate() {
        let r = record_of(&records, id);
        assert_eq!(r["commands"], 601, "{r}");
        assert!(
            r["malformed"].as_u64().unwrap() >= 20,
            "truncated odometry counted: {r}"
        );
        assert!(
            r["wrong_type"].as_u64().unwrap() >= 20,
            "PoseStamped counted: {r}"
        );
        assert_eq!(r["stops"], 0, "{r}");
        let ns = EXAMPLE_3_POSES[k].0;
        let a = &account["robots"][ns];
        // Every command of ours had rmw_zenoh's attachment and read as a Twist.
        assert!(a["commands"].as_u64().unwrap() >= 601, "{a}");
        assert_eq!(a["malformed"], 0, "{a}");
        assert!(
            a["first_zero_command_after"].is_object(),
            "stopped at the end: {a}"
        );
        assert!(vehicle(&report, id)["terminal_error"].as_f64().unwrap() < 0.05);
    }
    // Mid-run the Python robot saw the formation's nodes and topics as `ros2 node
    // list` and `ros2 topic list` would: each vehicle's node in its robot's
    // namespace, publishing Twist on cmd_vel and subscribed to Odometry on odom.
    let graph: Vec<&str> = account["graph"]
        .as_array()
        .expect("the graph was read")
        .iter()
        .filter_map(|k| k.as_str())
        .collect();
    for n in 1..=4 {
        let node = format!("/NN/%/%robot{n}/formation_v{n}");
        let publisher = format!(
            "/MP/%/%robot{n}/formation_v{n}/%robot{n}%cmd_vel/geometry_msgs::msg::dds_::Twist_/\
             RIHS01_9c45bf16fe0983d80e3cfe750d6835843d265a9a6c46bd2e609fcddde6fb8d2a/"
        );
        let subscription = format!(
            "/MS/%/%robot{n}/formation_v{n}/%robot{n}%odom/nav_msgs::msg::dds_::Odometry_/"
        );
        for part in [&node, &publisher, &subscription] {
            assert!(
                graph
                    .iter()
                    .any(|k| k.starts_with("@ros2_lv/0/") && k.contains(part.as_str())),
                "{part} in {graph:#?}"
            );
        }
    }
    assert_nothing_left(&out);
}

#[test]
fn a_robot_that_goes_silent_is_stopped_within_stale_after_and_the_outage_recorded() {
    let Some(python) = python() else { return };
    let _turn = turn();
    let dir = TestDir::new("ros2-silent");
    let file = one_robot(
        &dir,
        "5.0",
        r#"{ namespace = "/robot1", stale_after = 0.2 }"#,
    );
    let port = free_port();
    let report_file = dir.path("python.json");
    let robot = python_robot(
        &python,
        port,
        &[("/robot1", "-2.0,1.0,0.0")],
        &["--silent-after", "3.0"],
        &report_file,
    );
    let out = dir.path("run");
    let done = launch(&file, &out, port, &[]);
    let account = robot_report(robot, &report_file);
    let report = json(&out.join("report.json"));
    let r = record_of(&robots_of(&report), "v1").clone();
    let outages = r["outages"].as_array().expect("outages");
    assert_eq!(outages.len(), 1, "{r}");
    // The poses stopped about 3 s after the robot started (before the run did), so
    // the outage runs from some time before t = 3 + stale_after to the end.
    let from = outages[0]["from_t"].as_f64().unwrap();
    assert!(from > 1.0 && from < 3.5, "{r}");
    assert_eq!(outages[0]["to_t"], 5.0);
    assert!(r["stops"].as_u64().unwrap() > 100, "{r}");
    // And a fault of the run, as the supervisor's are.
    let faults = json(&out.join("supervision.json"))["faults"].clone();
    let stale = faults
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["kind"] == "plant-stale")
        .unwrap_or_else(|| panic!("a plant-stale fault in {faults}"));
    assert_eq!(stale["agent"], "v1");
    assert_eq!(stale["outcome"], "stale to the end of the run");
    assert_eq!(stale["at"], outages[0]["from_t"]);
    assert_eq!(stale["duration_s"], outages[0]["duration_s"]);
    // The robot got its first zero twist within stale_after and a step (and the
    // transport) of its last pose; the number is printed, the bound is the test's.
    let a = &account["robots"]["/robot1"];
    let silent = a["silent_since_monotonic_ns"]
        .as_u64()
        .expect("it went silent");
    let stop = a["stops_monotonic_ns"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|s| s.as_u64())
        .find(|&s| s > silent)
        .expect("a stop after the silence");
    let ms = (stop - silent) as f64 * 1e-6;
    eprintln!("last pose published to the first zero twist received: {ms:.1} ms");
    assert!(ms > 150.0, "not before stale_after: {ms} ms");
    // Whatever its verdict, the run said why: the robot stood still.
    assert!(matches!(code(&done), 0 | 1), "{}", stderr(&done));
    assert_nothing_left(&out);
}

#[test]
fn every_ending_of_a_launch_stops_the_robots() {
    let _turn = turn();
    let dir = TestDir::new("ros2-endings");
    let file = example_3_robots(&dir, "30.0", "");
    for (sig, name) in [
        (libc::SIGINT, "SIGINT"),
        (libc::SIGTERM, "SIGTERM"),
        (libc::SIGHUP, "SIGHUP"),
    ] {
        let port = free_port();
        let robot_file = dir.path(&format!("robot-{name}.json"));
        let robots = formation_robot(&file, port, &robot_file);
        let out = dir.path(name);
        // Running: the robots are being commanded.
        let launcher = running_launch(&file, &out, port, Duration::from_millis(1500));
        let sent = monotonic_ns();
        signal(&launcher, sig);
        let done = launcher.wait_with_output().expect("the launch ends");
        assert_eq!(
            done.status.code(),
            Some(3),
            "{name}: {}",
            String::from_utf8_lossy(&done.stderr)
        );
        let account = robot_report(robots, &robot_file);
        for r in account.as_array().unwrap() {
            let stops: Vec<u64> = r["stops_ns"]
                .as_array()
                .unwrap()
                .iter()
                .filter_map(|s| s[0].as_u64())
                .collect();
            let after = stops.iter().find(|&&s| s > sent);
            assert!(
                after.is_some(),
                "{name}: robot {} stopped after the signal: {r}",
                r["id"]
            );
            let last = r["last_nonzero_ns"][0].as_u64().unwrap();
            assert!(
                last < *after.unwrap(),
                "{name}: nothing moved it after its stop: {r}"
            );
            eprintln!(
                "{name}: robot {} stopped {:.1} ms after the signal",
                r["id"],
                (*after.unwrap() - sent) as f64 * 1e-6
            );
        }
        assert_nothing_left(&out);
    }
}

#[test]
fn an_aborted_launch_and_a_sigkilled_vehicle_stop_their_robots() {
    let _turn = turn();
    let dir = TestDir::new("ros2-kills");
    // Restart (the default): v2 SIGKILLed by this test; the supervisor stops its
    // robot when it sees the death, then the new v2 commands it again.
    let file = example_3_robots(&dir, "6.0", "");
    let port = free_port();
    let robot_file = dir.path("robot.json");
    let robots = formation_robot(&file, port, &robot_file);
    let out = dir.path("restart");
    let launcher = running_launch(&file, &out, port, Duration::from_millis(2000));
    let agents = json(&out.join("agents.json"));
    let v2 = procs::pid_of(agents.as_array().unwrap(), "v2");
    // SAFETY: kill(2) of an agent of the launch this test started, by its pid.
    unsafe { libc::kill(v2, libc::SIGKILL) };
    let killed = monotonic_ns();
    let done = launcher.wait_with_output().expect("the launch ends");
    let account = robot_report(robots, &robot_file);
    let said = String::from_utf8_lossy(&done.stderr).to_string();
    assert!(matches!(done.status.code(), Some(0 | 1)), "{said}");
    let v2 = account
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["id"] == "v2")
        .expect("v2's robot");
    let stop = v2["stops_ns"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|s| s[0].as_u64())
        .find(|&s| s > killed)
        .expect("a stop after the kill");
    eprintln!(
        "SIGKILL of v2 to its robot's zero twist: {:.1} ms",
        (stop - killed) as f64 * 1e-6
    );
    // The restarted v2 drove it again before the run's end stopped it.
    let last = v2["last_nonzero_ns"][0].as_u64().unwrap();
    assert!(last > stop, "commanded again after the restart: {v2}");
    assert_nothing_left(&out);

    // Abort: every robot stops when the run is aborted.
    let file = example_3_robots(&dir, "20.0", "[supervision]\non_crash = \"abort\"\n");
    let port = free_port();
    let robot_file = dir.path("robot-abort.json");
    let robots = formation_robot(&file, port, &robot_file);
    let out = dir.path("abort");
    let done = launch(&file, &out, port, &["--kill", "v3@1.0"]);
    let account = robot_report(robots, &robot_file);
    assert_eq!(code(&done), 3, "{}", stderr(&done));
    for r in account.as_array().unwrap() {
        let last = r["last_nonzero_ns"][0].as_u64().expect("it was driven");
        let stop = r["first_zero_after_ns"][0].as_u64();
        assert!(
            stop.is_some_and(|s| s > last),
            "robot {} stopped: {r}",
            r["id"]
        );
    }
    assert_nothing_left(&out);
}

#[test]
fn a_silent_robot_a_robot_out_of_place_and_a_deterministic_launch_are_refused() {
    let _turn = turn();
    let dir = TestDir::new("ros2-refusals");
    let file = one_robot(&dir, "4.0", r#"{ namespace = "/robot1" }"#);
    // No robot at all: exit 3 naming it, after --join-timeout.
    let out = dir.path("silent");
    let began = Instant::now();
    let done = launch(&file, &out, free_port(), &["--join-timeout", "1.5"]);
    assert_eq!(code(&done), 3, "{}", stderr(&done));
    assert!(
        stderr(&done).contains(
            "robots that never answered within 1.5 s (--join-timeout): v1 (no pose on /robot1/odom)"
        ),
        "{}",
        stderr(&done)
    );
    assert!(began.elapsed() < Duration::from_secs(30));
    assert!(!out.join("report.json").exists());

    // Deterministic mode and another speed: exit 2 naming the robots.
    let det = formation(&[
        "launch",
        file.to_str().unwrap(),
        "--out",
        dir.path("det").to_str().unwrap(),
    ]);
    assert_eq!(code(&det), 2, "{}", stderr(&det));
    assert!(
        stderr(&det).contains("vehicles v1 are ROS 2 robots"),
        "{}",
        stderr(&det)
    );
    assert!(stderr(&det).contains("--mode realtime"), "{}", stderr(&det));
    let fast = formation(&[
        "launch",
        file.to_str().unwrap(),
        "--mode",
        "realtime",
        "--speed",
        "2",
    ]);
    assert_eq!(code(&fast), 2, "{}", stderr(&fast));
    assert!(
        stderr(&fast).contains("robots move in wall-clock time"),
        "{}",
        stderr(&fast)
    );
    // Listening beyond the loopback over plain TCP: refused.
    let open = formation(&[
        "launch",
        file.to_str().unwrap(),
        "--mode",
        "realtime",
        "--ros2-listen",
        "tcp/0.0.0.0:7447",
    ]);
    assert_eq!(code(&open), 2, "{}", stderr(&open));
    assert!(
        stderr(&open).contains("anyone who reaches it"),
        "{}",
        stderr(&open)
    );
    // `check` says what each robot is.
    let checked = formation(&["check", file.to_str().unwrap()]);
    assert_eq!(code(&checked), 0, "{}", stderr(&checked));
    assert!(
        stdout(&checked).contains(
            "v1: ROS 2 robot /robot1: Twist on /robot1/cmd_vel, Odometry from /robot1/odom, domain 0"
        ),
        "{}",
        stdout(&checked)
    );
    let nothing = formation(&["robot", scenario("paper-example-3.toml").to_str().unwrap()]);
    assert_eq!(code(&nothing), 2, "{}", stderr(&nothing));
    assert!(
        stderr(&nothing).contains("no vehicle has a ros2 key"),
        "{}",
        stderr(&nothing)
    );
}

#[test]
fn a_robot_far_from_its_scenario_pose_is_refused_unless_its_pose_is_taken() {
    let Some(python) = python() else { return };
    let _turn = turn();
    let dir = TestDir::new("ros2-far");
    let file = one_robot(
        &dir,
        "4.0",
        r#"{ namespace = "/robot1", start_tolerance = 0.5 }"#,
    );
    let port = free_port();
    let report_file = dir.path("python.json");
    // 1.0 m from where the scenario starts it.
    let robot = python_robot(
        &python,
        port,
        &[("/robot1", "-2.0,2.0,0.0")],
        &[],
        &report_file,
    );
    let out = dir.path("far");
    let done = launch(&file, &out, port, &[]);
    assert_eq!(code(&done), 2, "{}", stderr(&done));
    let said = stderr(&done);
    for part in [
        "robot v1 (/robot1/odom) is at (x, y, theta) = (-2.0000, 2.0000, 0.0000)",
        "1.0000 from its scenario pose (x, y, theta) = (-2.0000, 1.0000, 0.0000)",
        "(start_tolerance 0.5)",
        "--ros2-take-poses",
    ] {
        assert!(said.contains(part), "{part:?} in {said}");
    }
    assert!(!out.join("report.json").exists());
    // Taken: the run starts from where the robot is, and the report says so.
    let out = dir.path("taken");
    let done = launch(&file, &out, port, &["--ros2-take-poses"]);
    let _ = robot_report(robot, &report_file);
    assert_eq!(code(&done), 0, "{}{}", stdout(&done), stderr(&done));
    let report = json(&out.join("report.json"));
    assert_eq!(report["robots"]["poses_taken"], serde_json::json!(["v1"]));
    // step,t,id,x,y,theta,...: v1's step 0 is where the robot was.
    let trajectory = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let row: Vec<&str> = trajectory
        .lines()
        .find(|l| l.starts_with("0,0,v1,"))
        .expect("v1 at step 0")
        .split(',')
        .collect();
    let (x, y): (f64, f64) = (row[3].parse().unwrap(), row[4].parse().unwrap());
    assert!((x + 2.0).abs() < 1e-3 && (y - 2.0).abs() < 1e-3, "{row:?}");
    assert_nothing_left(&out);
}

#[test]
fn an_se3_formation_of_robots_takes_full_poses_and_six_component_twists() {
    let _turn = turn();
    let dir = TestDir::new("ros2-se3");
    // The helix of se3-helix-4 with every vehicle a robot (lag 0.05 s), odometry
    // frames moved and turned, until t = 6.
    let text = std::fs::read_to_string(scenario("se3-helix-4.toml")).expect("scenario");
    let text = text
        .replace("t_end = 10.0", "t_end = 6.0")
        .replace("[reference]", "[plant]\nlag = 0.05\n\n[reference]");
    let mut out_text = String::new();
    for line in text.lines() {
        out_text.push_str(line);
        out_text.push('\n');
        if let Some(id) = line
            .strip_prefix("id = \"")
            .and_then(|r| r.strip_suffix('"'))
        {
            out_text.push_str(&format!(
                "ros2 = {{ namespace = \"/{id}\", frame = {{ x = 1.0, y = -2.0, z = 0.5, roll = 0.1, pitch = 0.0, yaw = 0.7 }} }}\n"
            ));
        }
    }
    out_text = out_text.replace("tolerance = 1e-3", "tolerance = 0.05");
    let file = dir.path("se3-robots.toml");
    std::fs::write(&file, &out_text).expect("writing the scenario");
    let port = free_port();
    let robot_file = dir.path("robot.json");
    let robots = formation_robot(&file, port, &robot_file);
    let out = dir.path("run");
    let done = launch(&file, &out, port, &[]);
    let _ = robot_report(robots, &robot_file);
    assert_eq!(code(&done), 0, "{}{}", stdout(&done), stderr(&done));
    let report = json(&out.join("report.json"));
    let records = robots_of(&report);
    assert_eq!(records.len(), 4);
    for r in &records {
        assert_eq!(r["commands"], 601, "{r}");
        assert_eq!(r["stops"], 0, "{r}");
    }
    // The SE(3) trajectory's quaternions and heights moved with the robots.
    assert_eq!(report["group"], "SE3");
    for id in ["v1", "v2", "v3", "v4"] {
        assert!(vehicle(&report, id)["terminal_error"].as_f64().unwrap() < 0.05);
    }
    assert_nothing_left(&out);
}

#[test]
fn robots_behind_zenoh_bridge_ros2dds_are_reached_on_the_bridges_keys() {
    let Some(python) = python() else { return };
    let _turn = turn();
    let dir = TestDir::new("ros2-ros2dds");
    let file = one_robot(
        &dir,
        "4.0",
        r#"{ namespace = "/robot1", keys = "ros2dds" }"#,
    );
    let port = free_port();
    let report_file = dir.path("python.json");
    // The independent robot on the bridge's keys (`robot1/cmd_vel`, `robot1/odom`),
    // its odometry without any attachment, as the bridge forwards DDS's bytes.
    let robot = python_robot(
        &python,
        port,
        &[("/robot1", "-2.0,1.0,0.0")],
        &["--keys", "ros2dds"],
        &report_file,
    );
    let out = dir.path("run");
    let done = launch(&file, &out, port, &[]);
    let account = robot_report(robot, &report_file);
    assert_eq!(code(&done), 0, "{}{}", stdout(&done), stderr(&done));
    let report = json(&out.join("report.json"));
    let r = record_of(&robots_of(&report), "v1").clone();
    assert_eq!(r["commands"], 401, "{r}");
    assert_eq!(
        (r["malformed"].as_u64(), r["stops"].as_u64()),
        (Some(0), Some(0)),
        "{r}"
    );
    let a = &account["robots"]["/robot1"];
    assert!(a["commands"].as_u64().unwrap() >= 401, "{a}");
    assert!(
        a["first_zero_command_after"].is_object(),
        "stopped at the end: {a}"
    );
    assert_nothing_left(&out);
    // A formation robot in the same style answers the same launch.
    let port = free_port();
    let robot_file = dir.path("robot.json");
    let robots = formation_robot(&file, port, &robot_file);
    let out = dir.path("run-formation-robot");
    let done = launch(&file, &out, port, &[]);
    let _ = robot_report(robots, &robot_file);
    assert_eq!(code(&done), 0, "{}{}", stdout(&done), stderr(&done));
    assert_nothing_left(&out);
}
