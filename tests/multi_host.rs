//! Multi-host runs through the real binary (issue 9): one launcher process per host,
//! each host its own iceoryx2 namespace, real Zenoh sessions over loopback TCP between
//! them, a gateway agent per host. Deterministic runs are byte-identical to `simulate`
//! whatever the split, also when any agent of any host (gateways too) is killed at a
//! step or a host is cut off; realtime runs meet the tolerance through gateway kills
//! and cuts; the per-host launches of a deployment agree on the verdict, refuse a
//! host with another scenario, give up on a host that never joins, and end when a
//! host's launcher is SIGKILLed, leaving nothing behind.

mod common;

use common::observe::Background;
use common::procs;
use common::progress::await_every_agent_at;
use common::*;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// `formation launch FILE --out OUT EXTRA...` on this machine's hosts: exit 0 and the
/// trajectory byte-identical to the simulated one in `reference`.
fn launch_as_simulated(file: &Path, out: &Path, extra: &[&str], reference: &Path, what: &str) {
    let mut args = vec![
        "launch",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let run = formation(&args);
    assert_eq!(code(&run), 0, "{what}: {}", stderr(&run));
    assert_eq!(
        bytes(&out.join("trajectory.csv")),
        bytes(&reference.join("trajectory.csv")),
        "{what}: the trajectory differs from simulate"
    );
}

/// The end of the log of every agent that `record` (a host's supervision) names in
/// a fault: what a failing check prints, since the test's folder goes with it.
fn logs_of_faulted(host_dir: &Path, record: &serde_json::Value) -> String {
    let mut text = String::new();
    for fault in record["faults"].as_array().into_iter().flatten() {
        let Some(agent) = fault["agent"].as_str() else {
            continue;
        };
        let log = host_dir.join("logs").join(format!("{agent}.log"));
        let body = std::fs::read_to_string(&log).unwrap_or_else(|e| format!("({e})"));
        let lines: Vec<&str> = body.lines().collect();
        let tail = &lines[lines.len().saturating_sub(40)..];
        text.push_str(&format!("--- {} (last lines) ---\n", log.display()));
        text.push_str(&tail.join("\n"));
        text.push('\n');
    }
    text
}

/// Every host's part of a one-command run in `dir` is gone.
fn assert_hosts_left_nothing(dir: &Path, hosts: &[&str]) {
    for h in hosts {
        let part = dir.join("hosts").join(h);
        assert!(
            part.join("supervision.json").is_file(),
            "{}",
            part.display()
        );
        assert!(
            !part.join("journal").exists(),
            "{} kept its journal",
            part.display()
        );
        assert_nothing_left(&part);
    }
}

/// Example 3 over three hosts: reference and v1 on alpha, v2 and v3 on bravo, v4 and
/// the monitor on charlie (every edge of the tree but reference -> v1 crosses).
fn three_hosts(dir: &TestDir) -> PathBuf {
    let text = std::fs::read_to_string(scenario("two-hosts.toml")).unwrap();
    let text = text
        .replace("name = \"two-hosts\"", "name = \"three-hosts\"")
        .replacen(
            "id = \"v4\"\nparent = \"v3\"",
            "id = \"v4\"\nparent = \"v3\"\nhost = \"charlie\"",
            1,
        )
        .replace(
            "model = \"holonomic\"\nhost = \"alpha\"",
            "model = \"holonomic\"",
        )
        .replace("[monitor]\n", "[monitor]\nhost = \"charlie\"\n");
    let file = dir.path("three-hosts.toml");
    std::fs::write(&file, text).unwrap();
    file
}

#[test]
fn two_and_three_hosts_launch_byte_identical_to_simulate() {
    let dir = TestDir::new("multi-host-det");
    let three = three_hosts(&dir);
    let check = formation(&["check", three.to_str().unwrap()]);
    assert!(
        stdout(&check)
            .contains("hosts: alpha (reference, v1), bravo (v2, v3), charlie (v4, monitor)"),
        "{}",
        stdout(&check)
    );
    for (file, hosts) in [
        (scenario("two-hosts.toml"), vec!["alpha", "bravo"]),
        (three, vec!["alpha", "bravo", "charlie"]),
    ] {
        let reference = simulated(&file, &dir);
        let out = dir.path(&format!("launched-{}", hosts.len()));
        let what = format!("{} hosts", hosts.len());
        launch_as_simulated(&file, &out, &[], &reference, &what);
        assert_same_report_numbers(&out.join("report.json"), &reference.join("report.json"));
        assert_hosts_left_nothing(&out, &hosts);
        // Nothing failed on the way (a restart would hide a broken agent).
        for h in &hosts {
            let record = json(&out.join("hosts").join(h).join("supervision.json"));
            assert_eq!(
                record["faults"],
                serde_json::json!([]),
                "{h}: {record}\n{}",
                logs_of_faulted(&out.join("hosts").join(h), &record)
            );
        }
        // Each host ran its own agents and its gateway, and nothing else.
        for h in &hosts {
            let agents = json(&out.join("hosts").join(h).join("agents.json"));
            let ids: Vec<&str> = agents
                .as_array()
                .unwrap()
                .iter()
                .map(|a| a["id"].as_str().unwrap())
                .collect();
            assert!(
                ids.contains(&format!("gateway-{h}").as_str()),
                "{h}: {ids:?}"
            );
            let run = json(&out.join("hosts").join(h).join("run.json"));
            assert_eq!(run["host"], *h);
        }
        // No host saw another's namespace.
        let ids: std::collections::BTreeSet<String> = hosts
            .iter()
            .map(|h| json(&out.join("hosts").join(h).join("run.json"))["run_id"].to_string())
            .collect();
        assert_eq!(ids.len(), hosts.len());
    }
}

#[test]
fn a_killed_gateway_is_restarted_and_the_run_meets_the_tolerance() {
    let dir = TestDir::new("multi-host-gateway-kill");
    let file = scenario("two-hosts.toml");
    for target in ["gateway-bravo", "gateway-alpha"] {
        let out = dir.path(target);
        let run = formation(&[
            "launch",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--mode",
            "realtime",
            "--speed",
            "2",
            "--kill",
            &format!("{target}@2"),
        ]);
        assert_eq!(code(&run), 0, "{target}: {}", stderr(&run));
        let report = json(&out.join("report.json"));
        assert_eq!(report["passed"], true, "{target}: {report}");
        let host = target.trim_start_matches("gateway-");
        let record = json(&out.join("hosts").join(host).join("supervision.json"));
        let faults = record["faults"].as_array().unwrap();
        assert!(
            faults.iter().any(|f| f["agent"] == target
                && f["kind"] == "kill"
                && f["outcome"] == "restarted"),
            "{target}: {record}"
        );
        assert_hosts_left_nothing(&out, &["alpha", "bravo"]);
    }
}

#[test]
fn deterministic_kills_on_any_host_land_at_their_step_byte_identically() {
    let dir = TestDir::new("multi-host-det-kills");
    let file = scenario("two-hosts.toml");
    let reference = simulated(&file, &dir);
    // Gateways of both hosts, a vehicle of each host, and the monitor.
    for (target, host) in [
        ("gateway-bravo", "bravo"),
        ("gateway-alpha", "alpha"),
        ("v3", "bravo"),
        ("v1", "alpha"),
        ("monitor", "alpha"),
    ] {
        let out = dir.path(&format!("kill-{target}"));
        let kill = format!("{target}@2");
        launch_as_simulated(&file, &out, &["--kill", &kill], &reference, target);
        let record = json(&out.join("hosts").join(host).join("supervision.json"));
        let fault = record["faults"]
            .as_array()
            .unwrap()
            .iter()
            .find(|f| f["agent"] == target && f["kind"] == "kill")
            .unwrap_or_else(|| panic!("{target}: no kill in {record}"))
            .clone();
        assert_eq!(fault["outcome"], "restarted", "{target}: {fault}");
        // The gate held the reference at step 200 until bravo had killed it.
        let step = fault["step"].as_u64().unwrap();
        assert!(
            (200..=205).contains(&step),
            "{target}: killed at step {step}: {fault}"
        );
        // The monitor's report counts the restart, wherever the vehicle lives.
        if target.starts_with('v') {
            let report = json(&out.join("report.json"));
            assert_eq!(
                vehicle(&report, target)["restarts"],
                1,
                "{target}: {report}"
            );
        }
        assert_hosts_left_nothing(&out, &["alpha", "bravo"]);
    }
}

/// scenarios/two-hosts.toml with bravo cut off for 1 s at t = 2.
fn with_cut(dir: &TestDir) -> PathBuf {
    let text = std::fs::read_to_string(scenario("two-hosts.toml")).unwrap();
    let file = dir.path("cut.toml");
    std::fs::write(
        &file,
        text + "\n[[faults]]\nat = 2.0\ncut = \"bravo\"\nduration = 1.0\n",
    )
    .unwrap();
    file
}

#[test]
fn a_cut_host_is_waited_for_in_deterministic_runs_and_coasted_through_in_realtime() {
    let dir = TestDir::new("multi-host-cut");
    let file = with_cut(&dir);
    let reference = simulated(&scenario("two-hosts.toml"), &dir);
    let out = dir.path("deterministic");
    launch_as_simulated(&file, &out, &[], &reference, "deterministic");
    let record = json(&out.join("hosts/bravo/supervision.json"));
    let cut = &record["faults"][0];
    assert_eq!(
        (&cut["kind"], &cut["outcome"]),
        (&"cut".into(), &"healed".into()),
        "{record}"
    );
    assert!(
        json(&out.join("report.json"))["runtime"]["wall_s"]
            .as_f64()
            .unwrap()
            >= 1.0
    );
    assert_hosts_left_nothing(&out, &["alpha", "bravo"]);

    let out = dir.path("realtime");
    let run = formation(&[
        "launch",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--mode",
        "realtime",
        "--speed",
        "2",
        // Plain TCP: over TLS on a loaded machine a realtime stream between hosts
        // can stall for seconds after a cut (BENCHMARKS.md, "Realtime across hosts
        // over TLS"), and this test runs beside others.
        "--insecure",
    ]);
    assert_eq!(code(&run), 0, "{}", stderr(&run));
    let report = json(&out.join("report.json"));
    assert_eq!(report["passed"], true, "{report}");
    for e in report["runtime"]["edges"].as_array().unwrap() {
        let outage = e["outage_s"].as_f64().unwrap();
        if e["cross_host"] == true {
            // 1 s of scenario time without the parent's states, give or take the
            // 2-step deadline and the machine.
            assert!((0.7..=1.5).contains(&outage), "{e}");
        } else {
            assert!(outage < 0.5, "{e}");
        }
    }
    assert_hosts_left_nothing(&out, &["alpha", "bravo"]);
}

#[test]
fn two_hosts_in_realtime_meet_the_tolerance() {
    let dir = TestDir::new("multi-host-rt");
    let out = dir.path("out");
    let run = formation(&[
        "launch",
        scenario("two-hosts.toml").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--mode",
        "realtime",
        "--speed",
        "4",
    ]);
    assert_eq!(code(&run), 0, "{}", stderr(&run));
    let report = json(&out.join("report.json"));
    assert_eq!(report["mode"], "realtime");
    assert_eq!(report["passed"], true, "{report}");
    let runtime = &report["runtime"];
    assert_eq!(runtime["missing_states"], 0, "{runtime}");
    let edges = runtime["edges"].as_array().unwrap();
    assert_eq!(edges.len(), 4);
    for e in edges {
        let samples = e["samples"].as_u64().unwrap();
        let misses = e["deadline_misses"].as_u64().unwrap();
        assert!(samples + misses >= 1001 && misses < samples, "{e}");
    }
    for h in ["alpha", "bravo"] {
        let clocks = &json(&out.join("hosts").join(h).join("run.json"))["clocks"];
        let c = &clocks[0];
        assert!(c["round_trip_ns"].as_u64().unwrap() > 0, "{h}: {clocks}");
        // One machine, one clock: what the exchange measured is the network's noise.
        assert!(
            c["clock_offset_ns"].as_i64().unwrap().abs() < 50_000_000,
            "{h}: {clocks}"
        );
    }
    assert_hosts_left_nothing(&out, &["alpha", "bravo"]);
}

/// `formation launch FILE --host HOST ...` as a deployment would start it.
/// The security flag of a host launch: `--insecure` unless `extra` gives TLS files
/// (these tests' hosts meet on loopback TCP, and plain zenoh peers of the tests put
/// on the run's keys, as a broken or hostile peer of a trusted network would).
fn plain_unless_tls(extra: &[&str]) -> &'static [&'static str] {
    if extra.iter().any(|a| a.starts_with("--tls")) {
        &[]
    } else {
        &["--insecure"]
    }
}

fn host_launch(file: &Path, host: &str, out: &Path, extra: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_formation"))
        .arg("launch")
        .arg(file)
        .args(["--host", host, "--out"])
        .arg(out)
        .args(plain_unless_tls(extra))
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starting a host launcher")
}

/// [`host_launch`] in the background, its stderr lines read as they come.
fn host_launch_watched(file: &Path, host: &str, out: &Path, extra: &[&str]) -> Background {
    let mut command = Command::new(env!("CARGO_BIN_EXE_formation"));
    command
        .arg("launch")
        .arg(file)
        .args(["--host", host, "--out"])
        .arg(out)
        .args(plain_unless_tls(extra))
        .args(extra);
    Background::start(host, &mut command)
}

/// Waits until the host launcher waits for the others to join (it has opened its
/// session and declared its host token).
fn await_waiting(launch: &mut Background) {
    launch.await_line("to join", Duration::from_secs(60));
}

fn finish_watched(launch: Background) -> (i32, String) {
    let (status, _, err) = launch.finish(Duration::from_secs(300));
    (status.code().unwrap_or(-1), err)
}

fn finish(child: Child) -> (i32, String) {
    let out = child
        .wait_with_output()
        .expect("waiting for a host launcher");
    (code(&out), stderr(&out))
}

#[test]
fn per_host_launches_agree_on_the_verdict_started_in_any_order() {
    let dir = TestDir::new("multi-host-deploy");
    let file = scenario("two-hosts.toml");
    let reference = simulated(&file, &dir);
    let port = free_port();
    let listen = format!("tcp/127.0.0.1:{port}");
    let (a, b) = (dir.path("alpha"), dir.path("bravo"));
    // bravo first: it waits for alpha to join.
    let mut bravo = host_launch_watched(
        &file,
        "bravo",
        &b,
        &["--connect", &listen, "--run", "deploy-1"],
    );
    await_waiting(&mut bravo);
    let alpha = host_launch(
        &file,
        "alpha",
        &a,
        &["--listen", &listen, "--run", "deploy-1"],
    );
    let ((ca, ea), (cb, eb)) = (finish(alpha), finish_watched(bravo));
    assert_eq!((ca, cb), (0, 0), "alpha: {ea}\nbravo: {eb}");
    // The monitor's host writes the outputs into its own folder.
    assert_eq!(
        bytes(&a.join("trajectory.csv")),
        bytes(&reference.join("trajectory.csv"))
    );
    assert!(!b.join("trajectory.csv").exists());
    for part in [&a, &b] {
        assert!(
            json(&part.join("run.json"))["launcher_pid"]
                .as_u64()
                .is_some()
        );
        assert_nothing_left(part);
    }
}

#[test]
fn a_host_with_another_scenario_exits_2_and_a_missing_host_is_named() {
    let dir = TestDir::new("multi-host-join");
    let file = scenario("two-hosts.toml");
    let other = dir.path("other.toml");
    let text = std::fs::read_to_string(&file).unwrap();
    std::fs::write(&other, text.replace("tolerance = 1e-3", "tolerance = 2e-3")).unwrap();
    let listen = format!("tcp/127.0.0.1:{}", free_port());
    let mut alpha = host_launch_watched(
        &file,
        "alpha",
        &dir.path("alpha"),
        &[
            "--listen",
            &listen,
            "--run",
            "join-1",
            "--join-timeout",
            "4",
        ],
    );
    await_waiting(&mut alpha);
    let bravo = host_launch(
        &other,
        "bravo",
        &dir.path("bravo"),
        &[
            "--connect",
            &listen,
            "--run",
            "join-1",
            "--join-timeout",
            "4",
        ],
    );
    let (cb, eb) = finish(bravo);
    assert_eq!(cb, 2, "{eb}");
    assert!(eb.contains("runs another scenario"), "{eb}");
    // Alpha either saw bravo's token (with the other hash) before bravo left, and
    // refuses the run as bravo did, or never did, and bravo did not join in time.
    let (ca, ea) = finish_watched(alpha);
    match ca {
        2 => assert!(ea.contains("host bravo runs another scenario"), "{ea}"),
        _ => {
            assert_eq!(ca, 3, "{ea}");
            assert!(ea.contains("hosts bravo did not join"), "{ea}");
        }
    }
    assert!(
        !dir.path("bravo").exists(),
        "the refused host wrote outputs"
    );
}

#[test]
fn a_host_whose_launcher_is_killed_ends_the_run_everywhere() {
    let dir = TestDir::new("multi-host-lost");
    let file = scenario("two-hosts.toml");
    let listen = format!("tcp/127.0.0.1:{}", free_port());
    let (a, b) = (dir.path("alpha"), dir.path("bravo"));
    let args = ["--run", "lost-1", "--mode", "realtime"];
    let mut alpha_args = vec!["--listen", listen.as_str()];
    alpha_args.extend_from_slice(&args);
    let mut bravo_args = vec!["--connect", listen.as_str()];
    bravo_args.extend_from_slice(&args);
    let alpha = host_launch(&file, "alpha", &a, &alpha_args);
    let mut bravo = host_launch(&file, "bravo", &b, &bravo_args);
    // Once bravo's agents run, SIGKILL its launcher (its agents die with it).
    let began = Instant::now();
    while !b.join("agents.json").exists() {
        assert!(
            began.elapsed() < Duration::from_secs(30),
            "bravo never started"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    await_every_agent_at(&b, 50, Duration::from_secs(30));
    bravo.kill().expect("SIGKILL to bravo's launcher");
    let killed = Instant::now();
    let _ = bravo.wait();
    let (ca, ea) = finish(alpha);
    let took = killed.elapsed();
    assert_eq!(ca, 3, "{ea}");
    assert!(ea.contains("lost host bravo"), "{ea}");
    assert!(
        took < Duration::from_secs(10),
        "alpha took {took:?} to give up"
    );
    assert_nothing_left(&a);
    // bravo's agents died with their launcher; its shared memory is the next
    // launch's or `clean`'s to remove (as for any SIGKILLed launcher).
    for agent in json(&b.join("agents.json")).as_array().unwrap() {
        let pid = agent["pid"].as_u64().unwrap();
        let began = Instant::now();
        while Path::new(&format!("/proc/{pid}")).exists()
            && began.elapsed() < Duration::from_secs(5)
        {
            std::thread::sleep(Duration::from_millis(20));
        }
        assert!(
            !procs::alive(pid as i32),
            "{} outlived its launcher",
            agent["id"]
        );
    }
    let clean = formation(&["clean"]);
    assert_eq!(code(&clean), 0, "{}", stderr(&clean));
    let run = json(&b.join("run.json"));
    let root = Path::new(run["iceoryx2_root"].as_str().unwrap());
    assert!(!root.exists(), "clean left {}", root.display());
}

#[test]
fn batches_from_another_run_or_malformed_are_rejected_and_counted() {
    use formation_runtime::lie::{Se2, Twist};
    use formation_runtime::transport::{StateMsg, content_hash, encode, run_tag};
    use zenoh::Wait as _;

    let dir = TestDir::new("multi-host-foreign");
    let file = scenario("two-hosts.toml");
    let port = free_port();
    let listen = format!("tcp/127.0.0.1:{port}");
    let (a, b) = (dir.path("alpha"), dir.path("bravo"));
    let common = ["--run", "foreign-1", "--mode", "realtime", "--speed", "4"];
    let mut alpha_args = vec!["--listen", listen.as_str()];
    alpha_args.extend_from_slice(&common);
    let mut bravo_args = vec!["--connect", listen.as_str()];
    bravo_args.extend_from_slice(&common);
    let alpha = host_launch(&file, "alpha", &a, &alpha_args);
    let bravo = host_launch(&file, "bravo", &b, &bravo_args);

    // Another peer on the run's network: it puts on v1's key, which bravo's gateway
    // takes in, what a broken or foreign sender would.
    let mut config = zenoh::Config::default();
    for (k, v) in [
        ("mode", "\"peer\"".to_string()),
        ("scouting/multicast/enabled", "false".to_string()),
        ("connect/endpoints", format!("[\"{listen}\"]")),
    ] {
        config.insert_json5(k, &v).unwrap();
    }
    let session = zenoh::open(config).wait().expect("a zenoh session");
    let began = Instant::now();
    while !b.join("agents.json").exists() {
        assert!(
            began.elapsed() < Duration::from_secs(30),
            "bravo never started"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let text = std::fs::read(&file).unwrap();
    let ours = run_tag("foreign-1", content_hash(&text));
    let theirs = run_tag("another-run", content_hash(&text));
    let mut nan = StateMsg::new(
        900,
        9.0,
        Se2::new(f64::NAN, 0.0, 0.0),
        Twist::new(1.0, 0.0, 0.0),
    );
    nan.sent_ns = 1;
    let good_shape = StateMsg::new(900, 9.0, Se2::new(1.0, 0.0, 0.0), Twist::new(1.0, 0.0, 0.0));
    // bravo's gateway takes v1's states from alpha's name only (v1 lives on alpha).
    let key = "formation/foreign-1/state/alpha/v1";
    // Put only once the network routes to bravo's gateway (its subscriber matches).
    let publisher = session.declare_publisher(key).wait().expect("a publisher");
    let began = Instant::now();
    while !publisher
        .matching_status()
        .wait()
        .is_ok_and(|m| m.matching())
    {
        assert!(
            began.elapsed() < Duration::from_secs(20),
            "never reached bravo's gateway"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    // A well-formed state of this run far ahead of its clock (step 900 of 1000, at
    // its step's time, put in the run's first second), and one in the wrong host's
    // name (v1 lives on alpha).
    let ahead = StateMsg::new(900, 900.0 * 0.01, Se2::new(1.0, 0.0, 0.0), Twist::ZERO);
    for _ in 0..20 {
        publisher.put(vec![1u8, 2, 3]).wait().unwrap();
        publisher.put(encode(theirs, &[good_shape])).wait().unwrap();
        publisher.put(encode(ours, &[nan])).wait().unwrap();
        publisher.put(encode(ours, &[ahead])).wait().unwrap();
        session
            .put("formation/foreign-1/state/bravo/v1", encode(ours, &[ahead]))
            .wait()
            .unwrap();
        std::thread::sleep(Duration::from_millis(20));
    }
    drop(publisher);
    let ((ca, ea), (cb, eb)) = (finish(alpha), finish(bravo));
    let _ = session.close().wait();
    assert_eq!((ca, cb), (0, 0), "alpha: {ea}\nbravo: {eb}");
    let stats = json(&b.join("gateway.json"));
    // 20 garbage and 20 foreign batches; 20 non-finite states of this run.
    assert!(stats["batches_rejected"].as_u64().unwrap() >= 40, "{stats}");
    assert!(stats["states_rejected"].as_u64().unwrap() >= 20, "{stats}");
    // 20 far ahead of the clock, never taken as v1's newest (the run still passes);
    // 20 in bravo's name.
    assert!(
        stats["states_out_of_run"].as_u64().unwrap() >= 20,
        "{stats}"
    );
    assert!(stats["wrong_host"].as_u64().unwrap() >= 20, "{stats}");
    let report = json(&a.join("report.json"));
    assert_eq!(report["passed"], true);
    let hosts = report["hosts"].as_array().unwrap();
    let bravo_part = hosts.iter().find(|h| h["name"] == "bravo").unwrap();
    assert_eq!(bravo_part["gateway"], stats, "{bravo_part}");
    // None of it reached a vehicle: every state of v2 and v3 is finite.
    let csv = std::fs::read_to_string(a.join("trajectory.csv")).unwrap();
    assert!(!csv.contains("NaN") && !csv.contains("nan"));
}

#[test]
fn two_runs_of_one_scenario_share_the_network_without_seeing_each_other() {
    let dir = TestDir::new("multi-host-two-runs");
    let file = scenario("two-hosts.toml");
    let reference = simulated(&file, &dir);
    use zenoh::Wait as _;
    let (p0, p1, p2) = (free_port(), free_port(), free_port());
    let [l0, l1, l2] = [p0, p1, p2].map(|p| format!("tcp/127.0.0.1:{p}"));
    // One Zenoh network that outlives both runs (a plain peer of this test, which
    // every launcher reaches); the runs differ by name only. (Through one run's
    // launcher instead, a late launcher of the other run could find it gone.)
    let mut config = zenoh::Config::default();
    for (k, v) in [
        ("mode", "\"peer\"".to_string()),
        ("scouting/multicast/enabled", "false".to_string()),
        ("listen/endpoints", format!("[\"{l0}\"]")),
    ] {
        config.insert_json5(k, &v).unwrap();
    }
    let network = zenoh::open(config).wait().expect("a zenoh session");
    let launches = [
        (
            "alpha",
            "run-a",
            vec!["--listen", l1.as_str(), "--connect", l0.as_str()],
        ),
        ("bravo", "run-a", vec!["--connect", l0.as_str()]),
        (
            "alpha",
            "run-b",
            vec!["--listen", l2.as_str(), "--connect", l0.as_str()],
        ),
        ("bravo", "run-b", vec!["--connect", l0.as_str()]),
    ];
    let children: Vec<(PathBuf, Child)> = launches
        .iter()
        .map(|(host, run, flags)| {
            let out = dir.path(&format!("{run}-{host}"));
            let mut args = flags.clone();
            args.extend_from_slice(&["--run", run]);
            let child = host_launch(&file, host, &out, &args);
            (out, child)
        })
        .collect();
    let mut outs = Vec::new();
    for (out, child) in children {
        let (c, e) = finish(child);
        assert_eq!(c, 0, "{}: {e}", out.display());
        outs.push(out);
    }
    let _ = network.close().wait();
    for run in ["run-a", "run-b"] {
        let alpha = dir.path(&format!("{run}-alpha"));
        assert_eq!(
            bytes(&alpha.join("trajectory.csv")),
            bytes(&reference.join("trajectory.csv")),
            "{run}"
        );
        // No batch of the other run reached this run's gateway.
        let stats = json(&alpha.join("gateway.json"));
        assert_eq!(stats["batches_rejected"], 0, "{run}: {stats}");
    }
    for out in &outs {
        assert_nothing_left(out);
    }
}

/// A plain Zenoh peer of this test that connects to `endpoint` (with the TLS files
/// `tls`: CA, certificate, key) and counts what it receives of the run `run`.
struct Listener {
    session: zenoh::Session,
    seen: std::sync::Arc<std::sync::atomic::AtomicU64>,
    _subs: (zenoh::pubsub::Subscriber<()>, zenoh::pubsub::Subscriber<()>),
}

impl Listener {
    fn open(endpoint: &str, tls: Option<[PathBuf; 3]>, run: &str) -> Listener {
        use std::sync::atomic::{AtomicU64, Ordering};
        use zenoh::Wait as _;
        let mut config = zenoh::Config::default();
        let mut set = |k: &str, v: String| config.insert_json5(k, &v).unwrap();
        set("mode", "\"peer\"".into());
        set("scouting/multicast/enabled", "false".into());
        set("listen/endpoints", "[]".into());
        set("connect/endpoints", format!("[\"{endpoint}\"]"));
        if let Some([ca, cert, key]) = &tls {
            let p = |p: &PathBuf| serde_json::to_string(p).unwrap();
            set("transport/link/tls/root_ca_certificate", p(ca));
            set("transport/link/tls/connect_certificate", p(cert));
            set("transport/link/tls/connect_private_key", p(key));
            set("transport/link/tls/listen_certificate", p(cert));
            set("transport/link/tls/listen_private_key", p(key));
            set("transport/link/tls/enable_mtls", "true".into());
            // It listens too, so that the gateways, which may start after it joined,
            // hear of it from the launchers and connect to it (peers do not relay).
            set("listen/endpoints", "[\"tls/127.0.0.1:0\"]".into());
        }
        let session = zenoh::open(config).wait().expect("a zenoh session");
        let seen = std::sync::Arc::new(AtomicU64::new(0));
        let count = |seen: &std::sync::Arc<AtomicU64>| {
            let seen = seen.clone();
            move |_: zenoh::sample::Sample| {
                seen.fetch_add(1, Ordering::Relaxed);
            }
        };
        // The run's keys (what a host of the run may read; `**` is more than that).
        let keys = format!("formation/{run}/**");
        let data = session
            .declare_subscriber(keys.clone())
            .callback(count(&seen))
            .wait()
            .unwrap();
        let tokens = session
            .liveliness()
            .declare_subscriber(keys)
            .history(true)
            .callback(count(&seen))
            .wait()
            .unwrap();
        Listener {
            session,
            seen,
            _subs: (data, tokens),
        }
    }

    fn seen(&self) -> u64 {
        self.seen.load(std::sync::atomic::Ordering::Relaxed)
    }
}

#[test]
fn the_local_run_refuses_a_local_outsider() {
    let dir = TestDir::new("multi-host-local-outsider");
    let file = scenario("two-hosts.toml");
    let out = dir.path("run");
    let mut launch = Background::formation(
        "launch",
        &[
            "launch",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--mode",
            "realtime",
        ],
    );
    launch.await_line("hosts on this machine", Duration::from_secs(60));
    // Where alpha's launcher listens: its command line (the pid the launch printed).
    let line = launch.line_with("hosts on this machine").unwrap();
    let pid: u32 = line
        .split("alpha (pid ")
        .nth(1)
        .and_then(|r| r.split(')').next())
        .and_then(|p| p.parse().ok())
        .unwrap_or_else(|| panic!("no pid of alpha in {line:?}"));
    let cmdline = std::fs::read(format!("/proc/{pid}/cmdline")).unwrap();
    let args: Vec<String> = cmdline
        .split(|b| *b == 0)
        .map(|a| String::from_utf8_lossy(a).into_owned())
        .collect();
    let endpoint = args
        .iter()
        .position(|a| a == "--listen")
        .map(|i| args[i + 1].clone())
        .unwrap();
    assert!(endpoint.starts_with("tls/127.0.0.1:"), "{endpoint}");
    let run = args
        .iter()
        .position(|a| a == "--run")
        .map(|i| args[i + 1].clone())
        .unwrap();
    let port = endpoint.rsplit(':').next().unwrap();
    // Outsiders: no certificate, and plain TCP to the same port.
    let bare = Listener::open(&endpoint, None, &run);
    let plain = Listener::open(&format!("tcp/127.0.0.1:{port}"), None, &run);
    // The positive control: with the run's own certificate (this test may read the
    // run's folder; another user may not), the same listener sees the run.
    let tls = out.join("tls");
    let files = [
        tls.join("ca.pem"),
        tls.join("bravo.pem"),
        tls.join("bravo.key"),
    ];
    let member = Listener::open(&endpoint, Some(files), &run);
    let began = Instant::now();
    while member.seen() < 20 {
        assert!(
            began.elapsed() < Duration::from_secs(30),
            "even with a certificate of the run, nothing was seen"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    assert_eq!(
        (bare.seen(), plain.seen()),
        (0, 0),
        "an outsider saw the run"
    );
    let mode = std::fs::metadata(&tls).unwrap().permissions();
    assert_eq!(
        std::os::unix::fs::PermissionsExt::mode(&mode) & 0o777,
        0o700
    );
    assert!(
        !tls.join("ca.key").exists(),
        "the CA's key outlived the signing"
    );
    for l in [bare, plain, member] {
        use zenoh::Wait as _;
        let _ = l.session.close().wait();
    }
    let (status, _, err) = launch.finish(Duration::from_secs(120));
    assert_eq!(status.code(), Some(0), "{err}");
    assert!(!tls.exists(), "the run's certificates outlived it");
}

#[test]
fn an_oversized_journal_answer_is_refused_and_counted_and_changes_nothing() {
    use formation_runtime::lie::{Se2, Twist};
    use formation_runtime::transport::{StateMsg, content_hash, encode, run_tag};
    use zenoh::Wait as _;

    let dir = TestDir::new("multi-host-journal-flood");
    let file = scenario("two-hosts.toml");
    let reference = simulated(&file, &dir);
    let port = free_port();
    let listen = format!("tcp/127.0.0.1:{port}");
    // Another peer of the (insecure) network answers v1's journal queries in alpha's
    // name with far more states than any query asks.
    let mut config = zenoh::Config::default();
    for (k, v) in [
        ("mode", "\"peer\"".to_string()),
        ("scouting/multicast/enabled", "false".to_string()),
        ("connect/endpoints", format!("[\"{listen}\"]")),
    ] {
        config.insert_json5(k, &v).unwrap();
    }
    let session = zenoh::open(config).wait().expect("a zenoh session");
    let tag = run_tag("flood-1", content_hash(&std::fs::read(&file).unwrap()));
    let flood: Vec<StateMsg> = (0..5000)
        .map(|i| StateMsg::new(i, i as f64 * 0.01, Se2::new(7.0, 7.0, 0.0), Twist::ZERO))
        .collect();
    let key = "formation/flood-1/journal/alpha/v1";
    let _answers = session
        .declare_queryable(key)
        .callback(move |q| {
            let _ = q.reply(key, encode(tag, &flood)).wait();
        })
        .wait()
        .unwrap();
    let (a, b) = (dir.path("alpha"), dir.path("bravo"));
    let common = ["--run", "flood-1"];
    let mut alpha_args = vec!["--listen", listen.as_str(), "--stop", "v1@1.0+1.0"];
    alpha_args.extend_from_slice(&common);
    let mut bravo_args = vec!["--connect", listen.as_str()];
    bravo_args.extend_from_slice(&common);
    let alpha = host_launch(&file, "alpha", &a, &alpha_args);
    let bravo = host_launch(&file, "bravo", &b, &bravo_args);
    let ((ca, ea), (cb, eb)) = (finish(alpha), finish(bravo));
    let _ = session.close().wait();
    assert_eq!((ca, cb), (0, 0), "alpha: {ea}\nbravo: {eb}");
    // While v1 was stopped, bravo's gateway asked v1's journal again and again: the
    // flood was refused each time, alpha's own answers taken.
    let stats = json(&b.join("gateway.json"));
    assert!(
        stats["journal_answers_rejected"].as_u64().unwrap() >= 1,
        "{stats}"
    );
    assert_eq!(
        bytes(&a.join("trajectory.csv")),
        bytes(&reference.join("trajectory.csv")),
        "the trajectory differs from simulate"
    );
}
