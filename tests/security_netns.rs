//! Who may join a multi-host run, between test hosts as if on separate machines (see
//! `netns`): the hosts run over mutual TLS with the certificates of `formation
//! certs`. An outsider is a plain Zenoh peer (this test binary, run again in a test
//! host as [`outsider`]) that connects to alpha's listener, subscribes to everything,
//! asks everything and, with a certificate, forges what it can:
//! - with no certificate, with a certificate of another CA, or over plain TCP to the
//!   TLS port, it never joins and sees nothing, and the run is byte-identical to
//!   `simulate`;
//! - with bravo's own valid certificate it joins and reads (a host's certificate is
//!   trusted for that host), but what it says for alpha's agents or in alpha's name
//!   (states, journal answers, a verdict, a release, a start, an abort) changes
//!   nothing: the run is byte-identical, and what reached a receiver is counted; a
//!   realtime run under the same forgeries gives simulate's verdict.

mod common;
mod netns;

use common::*;
use netns::*;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Where alpha's launcher listens.
const PORT: u16 = 7447;
/// Where an outsider that listens (for the run's peers to reach it) listens.
const OUTSIDER_PORT: u16 = 7450;
/// The environment variable that carries an outsider's orders.
const ORDERS: &str = "FORMATION_TEST_OUTSIDER";

/// What an outsider is told (as JSON in [`ORDERS`]).
#[derive(serde::Serialize, serde::Deserialize)]
struct Orders {
    connect: String,
    listen: Option<String>,
    /// CA certificate, certificate and key.
    tls: Option<[PathBuf; 3]>,
    run: String,
    /// The scenario file (its hash makes the run's tag and host token).
    scenario: PathBuf,
    forge: bool,
    /// It stops when this file exists.
    stop: PathBuf,
}

/// What an outsider saw: states and other samples, tokens, query answers.
#[derive(Debug, serde::Deserialize, serde::Serialize, Default)]
struct Seen {
    samples: u64,
    tokens: u64,
    replies: u64,
}

fn certs(net: &TestNet, dir: &TestDir, name: &str) -> PathBuf {
    net.certs(&dir.path(name))
}

fn files_of(dir: &Path, host: &str) -> [PathBuf; 3] {
    [
        dir.join("ca.pem"),
        dir.join(format!("{host}.pem")),
        dir.join(format!("{host}.key")),
    ]
}

/// Starts an outsider in test host `host` with `orders`.
fn start_outsider(net: &TestNet, host: &str, orders: &Orders) -> HostProcess {
    let exe = std::env::current_exe().expect("this test's executable");
    let mut c = net.host(host).command(exe);
    c.args([
        "--exact",
        "outsider",
        "--ignored",
        "--nocapture",
        "--test-threads=1",
    ])
    .env(ORDERS, serde_json::to_string(orders).unwrap());
    let p = HostProcess::spawn(c);
    p.wait_line(Duration::from_secs(20), |l| l.starts_with("outsider: open"))
        .expect("the outsider never opened its session");
    p
}

/// Stops an outsider (its stop file) and reads what it saw.
fn stop_outsider(p: HostProcess, stop: &Path) -> Seen {
    std::fs::write(stop, b"stop").unwrap();
    let f = p.finish();
    assert_eq!(f.code, 0, "the outsider failed: {}", f.stderr);
    let line = f
        .stdout
        .lines()
        .find_map(|l| l.split_once("outsider seen: ").map(|(_, seen)| seen))
        .unwrap_or_else(|| panic!("no count from the outsider: {}", f.stdout));
    serde_json::from_str(line).unwrap()
}

/// `formation launch` of `host` over mutual TLS with the certificates in `certs`.
fn launch(
    net: &TestNet,
    host: &str,
    file: &Path,
    out: &Path,
    certs: &Path,
    extra: &[&str],
) -> HostProcess {
    let endpoint = net.host("alpha").tls(PORT);
    let side = if host == "alpha" {
        "--listen"
    } else {
        "--connect"
    };
    let mut c = net.host(host).command(FORMATION);
    c.arg("launch")
        .arg(file)
        .args(["--host", host, "--out"])
        .arg(out)
        .args([side, endpoint.as_str(), "--tls"])
        .arg(certs)
        .args(extra);
    HostProcess::spawn(c)
}

/// An outsider in bravo's test host with bravo's own certificate, forging (see
/// [`outsider`]); it stops when `stop` exists.
fn start_forger(net: &TestNet, certs: &Path, stop: &Path) -> HostProcess {
    let orders = Orders {
        connect: net.host("alpha").tls(PORT),
        // It listens, so that the run's peers learn of it and connect to it.
        listen: Some(net.host("bravo").tls(OUTSIDER_PORT)),
        tls: Some(files_of(certs, "bravo")),
        run: "two-hosts".into(),
        scenario: scenario("two-hosts.toml"),
        forge: true,
        stop: stop.to_path_buf(),
    };
    start_outsider(net, "bravo", &orders)
}

/// What the bravo-certificate forger said was refused, by alpha's launcher and by
/// bravo's gateway (whose record in `bravo`, gateway.json, is returned): its verdict,
/// release and start in bravo's name are refused by every launcher (alpha is the
/// monitor's and the reference's host), those in alpha's name never reach one (the
/// access rules); its states of v1 (alpha's) in bravo's name reach bravo's gateway,
/// which refuses them.
fn assert_forgeries_refused(
    name: &str,
    report: &serde_json::Value,
    bravo: &Path,
) -> serde_json::Value {
    let alpha = host_entry(report, "alpha");
    eprintln!(
        "{name}: alpha {alpha}\nbravo {}",
        host_entry(report, "bravo")
    );
    assert!(alpha["control_refused"].as_u64().unwrap() >= 2, "{alpha}");
    let gateway = json(&bravo.join("gateway.json"));
    assert!(gateway["wrong_host"].as_u64().unwrap() > 0, "{gateway}");
    gateway
}

/// Host `name`'s entry in a report's `hosts`.
fn host_entry(report: &serde_json::Value, name: &str) -> serde_json::Value {
    report["hosts"]
        .as_array()
        .unwrap()
        .iter()
        .find(|h| h["name"] == name)
        .cloned()
        .unwrap_or_else(|| panic!("no host {name} in {report}"))
}

/// Runs both hosts (bravo first); asserts both passed and the trajectory is
/// `simulate`'s, byte for byte. Returns alpha's and bravo's folders.
fn run_both(
    net: &TestNet,
    dir: &TestDir,
    certs: &Path,
    alpha_extra: &[&str],
) -> (PathBuf, PathBuf) {
    let file = scenario("two-hosts.toml");
    let reference = simulated(&file, dir);
    let (a, b) = (dir.path("alpha"), dir.path("bravo"));
    let bravo = launch(net, "bravo", &file, &b, certs, &[]);
    let alpha = launch(net, "alpha", &file, &a, certs, alpha_extra);
    let (fa, fb) = (alpha.finish(), bravo.finish());
    assert_eq!(
        (fa.code, fb.code),
        (0, 0),
        "alpha: {}\nbravo: {}",
        fa.stderr,
        fb.stderr
    );
    assert_eq!(
        bytes(&a.join("trajectory.csv")),
        bytes(&reference.join("trajectory.csv")),
        "the trajectory differs from simulate"
    );
    assert_same_report_numbers(&a.join("report.json"), &reference.join("report.json"));
    (a, b)
}

#[test]
fn outsiders_without_a_certificate_of_the_run_never_join_and_see_nothing() {
    let name = "outsiders_without_a_certificate_of_the_run_never_join_and_see_nothing";
    let Some(net) = TestNet::new(name, ["alpha", "bravo"]) else {
        return;
    };
    let dir = TestDir::new("security-outsiders");
    let ours = certs(&net, &dir, "certs");
    let theirs = certs(&net, &dir, "other-ca");
    let tls = net.host("alpha").tls(PORT);
    let kinds: [(&str, String, Option<[PathBuf; 3]>); 3] = [
        ("no certificate", tls.clone(), None),
        ("another CA", tls, Some(files_of(&theirs, "bravo"))),
        ("plain TCP", net.host("alpha").tcp(PORT), None),
    ];
    let outsiders: Vec<(&str, PathBuf, HostProcess)> = kinds
        .into_iter()
        .enumerate()
        .map(|(i, (what, connect, tls))| {
            let stop = dir.path(&format!("stop-{i}"));
            let orders = Orders {
                connect,
                listen: None,
                tls,
                run: "two-hosts".into(),
                scenario: scenario("two-hosts.toml"),
                forge: false,
                stop: stop.clone(),
            };
            (what, stop, start_outsider(&net, "bravo", &orders))
        })
        .collect();
    let (a, _) = run_both(&net, &dir, &ours, &[]);
    for (what, stop, p) in outsiders {
        let seen = stop_outsider(p, &stop);
        eprintln!("{name}: {what}: {seen:?}");
        assert_eq!(
            (seen.samples, seen.tokens, seen.replies),
            (0, 0, 0),
            "an outsider with {what} saw the run"
        );
    }
    let report = json(&a.join("report.json"));
    for h in report["hosts"].as_array().unwrap() {
        assert_eq!(h["control_refused"], 0, "{h}");
        assert_eq!(h["gateway"]["wrong_host"], 0, "{h}");
    }
}

#[test]
fn a_peer_with_bravos_certificate_cannot_speak_for_alpha() {
    let name = "a_peer_with_bravos_certificate_cannot_speak_for_alpha";
    let Some(net) = TestNet::new(name, ["alpha", "bravo"]) else {
        return;
    };
    let dir = TestDir::new("security-bravo-cert");
    let ours = certs(&net, &dir, "certs");
    let stop = dir.path("stop");
    let outsider = start_forger(&net, &ours, &stop);
    // v1 (alpha) starts 1.5 s late: the run's sessions are all up by then, and the
    // outsider's forgeries have time to reach them before the run ends.
    let (a, b) = run_both(&net, &dir, &ours, &["--misbehave", "v1=slow-start@1500"]);
    let seen = stop_outsider(outsider, &stop);
    eprintln!("{name}: the outsider saw {seen:?}");
    // With bravo's certificate it is in: it reads (the positive control of the test
    // above), and it is trusted for bravo.
    assert!(seen.samples > 0 && seen.tokens > 0, "{seen:?}");
    let report = json(&a.join("report.json"));
    let gateway = assert_forgeries_refused(name, &report, &b);
    assert_eq!(host_entry(&report, "bravo")["gateway"], gateway);
    assert_eq!(report["passed"], true);
}

#[test]
fn a_peer_with_bravos_certificate_cannot_steer_a_realtime_run() {
    let name = "a_peer_with_bravos_certificate_cannot_steer_a_realtime_run";
    let Some(net) = TestNet::new(name, ["alpha", "bravo"]) else {
        return;
    };
    let dir = TestDir::new("security-bravo-cert-rt");
    let ours = certs(&net, &dir, "certs");
    let stop = dir.path("stop");
    let outsider = start_forger(&net, &ours, &stop);
    let file = scenario("two-hosts.toml");
    let (a, b) = (dir.path("alpha"), dir.path("bravo"));
    // 10 s of scenario at speed 2: the outsider forges all through the run.
    let realtime = ["--mode", "realtime", "--speed", "2"];
    let bravo = launch(&net, "bravo", &file, &b, &ours, &realtime);
    let alpha = launch(&net, "alpha", &file, &a, &ours, &realtime);
    let (fa, fb) = (alpha.finish(), bravo.finish());
    let seen = stop_outsider(outsider, &stop);
    eprintln!("{name}: the outsider saw {seen:?}");
    assert_eq!(
        (fa.code, fb.code),
        (0, 0),
        "alpha: {}\nbravo: {}",
        fa.stderr,
        fb.stderr
    );
    assert!(seen.samples > 0 && seen.tokens > 0, "{seen:?}");
    let report = json(&a.join("report.json"));
    assert_eq!(report["mode"], "realtime");
    // The verdict simulate gives (Example 3 over two hosts passes), on the states the
    // run's own agents sent: every vehicle's terminal error within the tolerance.
    assert_eq!(report["passed"], true, "{report}");
    let simulated = json(&simulated(&file, &dir).join("report.json"));
    assert_eq!(simulated["passed"], true);
    assert_forgeries_refused(name, &report, &b);
    // v1's states still crossed to bravo.
    let edges = report["runtime"]["edges"].as_array().unwrap();
    let v1_v2 = edges
        .iter()
        .find(|e| e["parent"] == "v1" && e["child"] == "v2")
        .unwrap();
    assert!(v1_v2["samples"].as_u64().unwrap() > 400, "{v1_v2}");
}

/// Not a test: the outsider of the tests above, run by them in a test host (it
/// fails when run without their orders).
#[test]
#[ignore = "run by the tests of this file, in a test host"]
fn outsider() {
    use formation_runtime::lie::{Se2, Twist};
    use formation_runtime::transport::{
        RunKeys, StateMsg, StateSample as _, content_hash, encode, run_tag,
    };
    use std::sync::Arc;
    use std::sync::atomic::{AtomicU64, Ordering};
    use zenoh::Wait as _;

    let text = std::env::var(ORDERS).expect("run by the tests of tests/security_netns.rs");
    let orders: Orders = serde_json::from_str(&text).unwrap();
    let mut config = zenoh::Config::default();
    let mut set = |k: &str, v: String| config.insert_json5(k, &v).unwrap();
    set("mode", "\"peer\"".into());
    set("scouting/multicast/enabled", "false".into());
    set("connect/endpoints", format!("[\"{}\"]", orders.connect));
    let listen: Vec<String> = orders.listen.iter().cloned().collect();
    set("listen/endpoints", serde_json::to_string(&listen).unwrap());
    if let Some([ca, cert, key]) = &orders.tls {
        let p = |p: &PathBuf| serde_json::to_string(p).unwrap();
        set("transport/link/tls/root_ca_certificate", p(ca));
        set("transport/link/tls/connect_certificate", p(cert));
        set("transport/link/tls/connect_private_key", p(key));
        set("transport/link/tls/listen_certificate", p(cert));
        set("transport/link/tls/listen_private_key", p(key));
        set("transport/link/tls/enable_mtls", "true".into());
    }
    let session = zenoh::open(config).wait().expect("a zenoh session");
    eprintln!("outsider: open");
    let samples = Arc::new(AtomicU64::new(0));
    let tokens = Arc::new(AtomicU64::new(0));
    // What the run says, not what this outsider says itself (its own puts on v1's
    // keys and its own tokens, which its subscribers see too).
    let counter = |n: &Arc<AtomicU64>| {
        let n = n.clone();
        move |s: zenoh::sample::Sample| {
            let key = s.key_expr().as_str();
            let own = key.ends_with("/v1") && key.contains("/state/")
                || [
                    "/verdict/",
                    "/released/",
                    "/start/bravo/",
                    "/abort/alpha",
                    "/host/alpha/",
                ]
                .iter()
                .any(|k| key.contains(k));
            if !own {
                n.fetch_add(1, Ordering::Relaxed);
            }
        }
    };
    // The run's keys: what a host of the run may read (`**` is more than that).
    let run_keys = format!("formation/{}/**", orders.run);
    let _all = session
        .declare_subscriber(run_keys.clone())
        .callback(counter(&samples))
        .wait()
        .unwrap();
    let _alive = session
        .liveliness()
        .declare_subscriber(run_keys.clone())
        .history(true)
        .callback(counter(&tokens))
        .wait()
        .unwrap();
    let keys = RunKeys::new(&orders.run).unwrap();
    let scenario_text = std::fs::read(&orders.scenario).unwrap();
    let hash = content_hash(&scenario_text);
    let tag = run_tag(&orders.run, hash);
    let forged = |step: u64| {
        StateMsg::new(
            step,
            0.0,
            Se2::new(50.0, -50.0, 1.0),
            Twist::new(3.0, 0.0, 1.0),
        )
        .stamped(1)
    };
    let mut held = Vec::new();
    let mut answering = Vec::new();
    if orders.forge {
        // In alpha's name (refused by the access rules) and in its own (bravo's),
        // of the monitor's and the reference's host's roles, which are alpha's.
        for key in [
            keys.verdict("alpha", 0),
            keys.verdict("bravo", 0),
            keys.released("alpha"),
            keys.released("bravo"),
            keys.start("bravo", 1),
            keys.abort("alpha"),
            keys.host("alpha", hash),
        ] {
            if let Ok(t) = session.liveliness().declare_token(key).wait() {
                held.push(t);
            }
        }
        // Journal answers for v1 (alpha's), far more than any query asks.
        for host in ["alpha", "bravo"] {
            let key = keys.journal(host, "v1");
            let flood: Vec<StateMsg> = (0..500).map(forged).collect();
            let reply_key = key.clone();
            if let Ok(q) = session
                .declare_queryable(key)
                .callback(move |q| {
                    let _ = q.reply(reply_key.as_str(), encode(tag, &flood)).wait();
                })
                .wait()
            {
                answering.push(q);
            }
        }
    }
    let mut replies = 0;
    let began = Instant::now();
    let mut last_ask = began - Duration::from_secs(1);
    while !orders.stop.exists() {
        assert!(began.elapsed() < Duration::from_secs(120), "never stopped");
        if orders.forge {
            for host in ["alpha", "bravo"] {
                // Far ahead of the run (step 900, then past its end), and at step 5.
                let batch = [forged(5), forged(900), forged(5000)];
                let _ = session
                    .put(keys.state(host, "v1"), encode(tag, &batch))
                    .wait();
            }
        }
        if last_ask.elapsed() >= Duration::from_millis(500) {
            last_ask = Instant::now();
            if let Ok(answers) = session
                .get(run_keys.as_str())
                .timeout(Duration::from_millis(300))
                .wait()
            {
                while let Ok(r) = answers.recv() {
                    // Its own queryables answer it too: only the run's count.
                    let theirs = r
                        .result()
                        .ok()
                        .is_some_and(|s| !s.key_expr().as_str().contains("/journal/"));
                    replies += u64::from(theirs);
                }
            }
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    drop(held);
    drop(answering);
    let seen = Seen {
        samples: samples.load(Ordering::Relaxed),
        tokens: tokens.load(Ordering::Relaxed),
        replies,
    };
    println!("outsider seen: {}", serde_json::to_string(&seen).unwrap());
    let _ = session.close().wait();
}
