//! Multi-host runs between test hosts that are as if on separate machines (see
//! `netns`): each host a network namespace with a /dev/shm of its own, the two joined
//! by a veth pair on a private /30, one `formation launch --host` per host, real Zenoh
//! over mutual TLS (the certificates of `formation certs`) between their addresses. A deterministic run is byte-identical to
//! `simulate` (bravo started first); a link down for a second mid-run shows as
//! deadline misses on the edges that cross, and only there (realtime), and changes
//! nothing (deterministic); a host whose launcher is SIGKILLed ends the run on the
//! other, which names it, and takes its agents with it. Each run leaves nothing in
//! either host: no process, no journal, nothing in the host's /dev/shm.

mod common;
mod netns;

use common::*;
use netns::*;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Where alpha's launcher listens (each test has a network of its own).
const PORT: u16 = 7447;

/// How long a test waits for a host's run to get somewhere.
const PATIENCE: Duration = Duration::from_secs(40);

/// `formation launch FILE --host HOST --out OUT EXTRA...` in test host `host`.
fn launch(net: &TestNet, host: &str, file: &Path, out: &Path, extra: &[&str]) -> HostProcess {
    let mut c = net.host(host).command(FORMATION);
    c.arg("launch")
        .arg(file)
        .args(["--host", host, "--out"])
        .arg(out)
        .args(extra);
    HostProcess::spawn(c)
}

/// `formation certs` for both hosts of `net`, in `dir`.
fn certs(net: &TestNet, dir: &TestDir) -> PathBuf {
    net.certs(&dir.path("certs"))
}

/// bravo (connecting to alpha's address) first, then alpha (listening on it), over
/// mutual TLS with the certificates of `formation certs`; `extra` for both.
/// Returns (alpha, bravo).
fn start_both(
    net: &TestNet,
    file: &Path,
    dir: &TestDir,
    extra: &[&str],
) -> (HostProcess, HostProcess) {
    start_both_listening(net, file, dir, extra, &net.host("alpha").tls(PORT))
}

/// [`start_both`] with alpha listening on `listen` (bravo connects to alpha's
/// address).
fn start_both_listening(
    net: &TestNet,
    file: &Path,
    dir: &TestDir,
    extra: &[&str],
    listen: &str,
) -> (HostProcess, HostProcess) {
    let endpoint = net.host("alpha").tls(PORT);
    let certs = certs(net, dir);
    let certs = certs.to_str().unwrap().to_owned();
    let with = |flag: &'static str, endpoint: &str| {
        let mut args = vec![
            flag.to_owned(),
            endpoint.to_owned(),
            "--tls".into(),
            certs.clone(),
        ];
        args.extend(extra.iter().map(|a| a.to_string()));
        args
    };
    let (to_bravo, to_alpha) = (with("--connect", &endpoint), with("--listen", listen));
    fn args(v: &[String]) -> Vec<&str> {
        v.iter().map(String::as_str).collect()
    }
    let bravo = launch(net, "bravo", file, &dir.path("bravo"), &args(&to_bravo));
    std::thread::sleep(Duration::from_millis(300));
    let alpha = launch(net, "alpha", file, &dir.path("alpha"), &args(&to_alpha));
    (alpha, bravo)
}

/// The percentage of a progress line (`  512/1001 steps recorded (51%)`).
fn progress(line: &str) -> Option<u64> {
    let (_, rest) = line.split_once("steps recorded (")?;
    rest.strip_suffix("%)")?.parse().ok()
}

/// Waits until `host`'s monitor has recorded at least `percent`% of the steps.
fn wait_progress(p: &HostProcess, host: &str, percent: u64) -> Instant {
    p.wait_line(PATIENCE, |l| progress(l).is_some_and(|x| x >= percent))
        .unwrap_or_else(|| {
            panic!(
                "{host} never recorded {percent}% of the steps; its output:\n{}",
                p.so_far()
            )
        })
        .0
}

/// The shared memory of run `run` (a run.json) in the /dev/shm under `shm`.
fn shm_of(shm: &Path, run: &serde_json::Value) -> Vec<PathBuf> {
    let prefix = Path::new(run["shm_prefix"].as_str().expect("shm_prefix"));
    let name = prefix.file_name().unwrap().to_string_lossy().into_owned();
    std::fs::read_dir(shm)
        .unwrap_or_else(|e| panic!("{}: {e}", shm.display()))
        .filter_map(Result::ok)
        .filter(|e| e.file_name().to_string_lossy().starts_with(&name))
        .map(|e| e.path())
        .collect()
}

fn root_of(run: &serde_json::Value) -> &Path {
    Path::new(run["iceoryx2_root"].as_str().expect("iceoryx2_root"))
}

/// Waits (up to 5 s) until no process of `part`'s agents.json runs its run any more
/// (a zombie's or a reused pid's command line does not name the run).
fn assert_agents_gone(host: &str, part: &Path) {
    let run_id = json(&part.join("run.json"))["run_id"]
        .as_str()
        .expect("run_id")
        .to_owned();
    for agent in json(&part.join("agents.json")).as_array().unwrap() {
        let pid = agent["pid"].as_u64().unwrap();
        let began = Instant::now();
        loop {
            let cmdline = std::fs::read(format!("/proc/{pid}/cmdline")).unwrap_or_default();
            if !String::from_utf8_lossy(&cmdline).contains(&run_id) {
                break;
            }
            assert!(
                began.elapsed() < Duration::from_secs(5),
                "{host}: {} (pid {pid}) of run {run_id} is still running",
                agent["id"]
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }
}

/// Nothing of `host`'s run (its files in `part`) remains: no agent process, no
/// journal, nothing in the host's /dev/shm, and the machine's /dev/shm never had
/// any of it.
fn assert_host_left_nothing(net: &TestNet, host: &str, part: &Path) {
    let h = net.host(host);
    let run = json(&part.join("run.json"));
    assert_eq!(run["host"], host);
    assert!(part.join("supervision.json").is_file(), "{host}: no record");
    assert_agents_gone(host, part);
    assert!(!part.join("journal").exists(), "{host} kept its journal");
    let left = shm_of(&h.seen(Path::new("/dev/shm")), &run);
    assert!(left.is_empty(), "{host} left shared memory: {left:?}");
    let root = root_of(&run);
    assert!(!h.seen(root).exists(), "{host} left {}", root.display());
    assert!(shm_of(Path::new("/dev/shm"), &run).is_empty() && !root.exists());
}

#[test]
fn two_hosts_over_a_link_are_byte_identical_to_simulate() {
    let name = "two_hosts_over_a_link_are_byte_identical_to_simulate";
    let Some(net) = TestNet::new(name, ["alpha", "bravo"]) else {
        return;
    };
    let dir = TestDir::new("netns-det");
    let file = scenario("two-hosts.toml");
    let reference = simulated(&file, &dir);
    let (alpha, bravo) = start_both(&net, &file, &dir, &[]);
    let (fa, fb) = (alpha.finish(), bravo.finish());
    eprintln!(
        "{name}: alpha exit {} in {:?}, bravo exit {} in {:?} (started 0.3 s earlier)",
        fa.code, fa.wall, fb.code, fb.wall
    );
    assert_eq!(
        (fa.code, fb.code),
        (0, 0),
        "alpha: {}\nbravo: {}",
        fa.stderr,
        fb.stderr
    );
    let (a, b) = (dir.path("alpha"), dir.path("bravo"));
    assert_eq!(
        bytes(&a.join("trajectory.csv")),
        bytes(&reference.join("trajectory.csv")),
        "the trajectory differs from simulate"
    );
    assert_same_report_numbers(&a.join("report.json"), &reference.join("report.json"));
    assert!(!b.join("trajectory.csv").exists());
    assert!(fb.stdout.contains("verdict of the monitor's host: exit 0"));
    // Each host measured the other's clock over the link.
    let (ra, rb) = (json(&a.join("run.json")), json(&b.join("run.json")));
    for (run, other) in [(&ra, "bravo"), (&rb, "alpha")] {
        let c = &run["clocks"][0];
        assert_eq!(c["host"], other, "{run}");
        assert!(c["round_trip_ns"].as_u64().unwrap() > 0, "{run}");
    }
    assert_ne!(ra["run_id"], rb["run_id"]);
    for (host, part) in [("alpha", &a), ("bravo", &b)] {
        let ids: Vec<String> = json(&part.join("agents.json"))
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x["id"].as_str().unwrap().to_owned())
            .collect();
        assert!(ids.contains(&format!("gateway-{host}")), "{host}: {ids:?}");
        assert_host_left_nothing(&net, host, part);
    }
}

#[test]
fn a_link_down_for_a_second_shows_on_the_edges_that_cross_in_realtime() {
    let name = "a_link_down_for_a_second_shows_on_the_edges_that_cross_in_realtime";
    let Some(net) = TestNet::new(name, ["alpha", "bravo"]) else {
        return;
    };
    let dir = TestDir::new("netns-rt-down");
    let file = scenario("two-hosts.toml");
    // Alpha listens on every address, as a host often does: bravo's gateway reaches
    // alpha's at the address bravo joined through, and that link comes back.
    let realtime = ["--mode", "realtime", "--speed", "1"];
    let every = format!("tls/0.0.0.0:{PORT}");
    let (alpha, bravo) = start_both_listening(&net, &file, &dir, &realtime, &every);
    let (a, b) = (dir.path("alpha"), dir.path("bravo"));
    wait_progress(&alpha, "alpha", 10);
    // While both run, each host's iceoryx2 files are in its own /dev/shm only.
    let (ra, rb) = (json(&a.join("run.json")), json(&b.join("run.json")));
    let (ha, hb) = (net.host("alpha"), net.host("bravo"));
    assert!(ha.seen(root_of(&ra)).is_dir() && hb.seen(root_of(&rb)).is_dir());
    assert!(!ha.seen(root_of(&rb)).exists() && !hb.seen(root_of(&ra)).exists());
    assert!(!root_of(&ra).exists() && !root_of(&rb).exists());
    // About 3 s into the 10 s run, bravo's end of the link goes down for 1 s.
    wait_progress(&alpha, "alpha", 30);
    let down = Instant::now();
    net.link_down("bravo");
    std::thread::sleep(Duration::from_secs(1));
    net.link_up("bravo");
    let outage = down.elapsed();
    let (fa, fb) = (alpha.finish(), bravo.finish());
    eprintln!(
        "{name}: link down for {outage:?}; alpha exit {} in {:?}, bravo exit {} in {:?}",
        fa.code, fa.wall, fb.code, fb.wall
    );
    assert!(
        matches!(fa.code, 0 | 1) && fb.code == fa.code,
        "alpha: {}\nbravo: {}",
        fa.stderr,
        fb.stderr
    );
    let report = json(&a.join("report.json"));
    assert_eq!(report["mode"], "realtime");
    assert_eq!(report["passed"], fa.code == 0, "{report}");
    let runtime = &report["runtime"];
    // Every state reached the monitor in the end (the gateways fill the gap).
    assert_eq!(runtime["missing_states"], 0, "{runtime}");
    let edge = |parent: &str, child: &str| {
        runtime["edges"]
            .as_array()
            .unwrap()
            .iter()
            .find(|e| e["parent"] == parent && e["child"] == child)
            .unwrap_or_else(|| panic!("no edge {parent}->{child}: {runtime}"))
            .clone()
    };
    let misses = |e: &serde_json::Value| e["deadline_misses"].as_u64().unwrap();
    // For a second nothing crosses: at dt = 0.01 s and speed 1 each crossing edge
    // misses the deadline (a parent sample no older than 2 dt) at ~98 steps.
    let crossing = [edge("v1", "v2"), edge("v1", "v3"), edge("v3", "v4")];
    for e in &crossing {
        eprintln!("{name}: {e}");
        assert!(misses(e) >= 90, "the outage does not show: {e}");
        assert!(e["samples"].as_u64().unwrap() > 900, "{e}");
    }
    let local = edge("reference", "v1");
    eprintln!("{name}: {local}");
    let fewest = crossing.iter().map(misses).min().unwrap();
    assert!(
        misses(&local) < fewest,
        "the edge within alpha missed as many: {local}"
    );
    assert_host_left_nothing(&net, "alpha", &a);
    assert_host_left_nothing(&net, "bravo", &b);
}

#[test]
fn a_link_down_for_a_second_leaves_a_deterministic_run_byte_identical() {
    let name = "a_link_down_for_a_second_leaves_a_deterministic_run_byte_identical";
    let Some(net) = TestNet::new(name, ["alpha", "bravo"]) else {
        return;
    };
    let dir = TestDir::new("netns-det-down");
    // Example 3 over two hosts with 80 000 steps, so that the run lasts long
    // enough for the link to go down in the middle of it.
    let text = std::fs::read_to_string(scenario("two-hosts.toml")).unwrap();
    let long = text
        .replace("name = \"two-hosts\"", "name = \"two-hosts-long\"")
        .replace("\nt_end = 10.0\n", "\nt_end = 20.0\n")
        .replace("\ndt = 0.01\n", "\ndt = 0.00025\n");
    assert_ne!(long, text);
    let file = dir.path("two-hosts-long.toml");
    std::fs::write(&file, long).unwrap();
    let check = formation(&["check", file.to_str().unwrap()]);
    assert_eq!(code(&check), 0, "{}", stderr(&check));
    assert!(
        stdout(&check).contains("(80000 steps)") && stdout(&check).contains("5 edges cross hosts"),
        "{}",
        stdout(&check)
    );
    let reference = simulated(&file, &dir);
    let (alpha, bravo) = start_both(&net, &file, &dir, &[]);
    let started = alpha.started;
    // At alpha's first progress line (the monitor has recorded some steps) the
    // link goes down for 1 s.
    let first = alpha
        .wait_line(PATIENCE, |l| progress(l).is_some_and(|x| x < 100))
        .unwrap_or_else(|| {
            panic!(
                "alpha printed no progress below 100%; alpha:\n{}\nbravo:\n{}",
                alpha.so_far(),
                bravo.so_far()
            )
        })
        .1;
    let down = Instant::now();
    net.link_down("bravo");
    std::thread::sleep(Duration::from_secs(1));
    net.link_up("bravo");
    let up = down.elapsed();
    let (fa, fb) = (alpha.finish(), bravo.finish());
    let last = fa
        .lines
        .iter()
        .rfind(|(_, l)| progress(l).is_some())
        .map(|(at, _)| at.duration_since(down));
    eprintln!(
        "{name}: link down at {:?} ({}) for {up:?}; last progress line {last:?} after; \
         alpha exit {} in {:?}, bravo exit {} in {:?}",
        down - started,
        first.trim(),
        fa.code,
        fa.wall,
        fb.code,
        fb.wall
    );
    assert_eq!(
        (fa.code, fb.code),
        (0, 0),
        "alpha: {}\nbravo: {}",
        fa.stderr,
        fb.stderr
    );
    let (a, b) = (dir.path("alpha"), dir.path("bravo"));
    // The monitor waited out the outage ...
    let report = json(&a.join("report.json"));
    let wall = report["runtime"]["wall_s"].as_f64().unwrap();
    eprintln!("{name}: the monitor's wall time {wall} s");
    assert!(wall >= 1.0, "the run did not span the outage: {wall} s");
    // ... and nothing of it shows in the outputs.
    assert_eq!(
        bytes(&a.join("trajectory.csv")),
        bytes(&reference.join("trajectory.csv")),
        "the trajectory differs from simulate"
    );
    assert_same_report_numbers(&a.join("report.json"), &reference.join("report.json"));
    assert_host_left_nothing(&net, "alpha", &a);
    assert_host_left_nothing(&net, "bravo", &b);
}

#[test]
fn a_host_whose_launcher_is_killed_ends_the_run_on_the_other() {
    let name = "a_host_whose_launcher_is_killed_ends_the_run_on_the_other";
    let Some(net) = TestNet::new(name, ["alpha", "bravo"]) else {
        return;
    };
    let dir = TestDir::new("netns-lost");
    let file = scenario("two-hosts.toml");
    let (alpha, mut bravo) = start_both(&net, &file, &dir, &["--mode", "realtime"]);
    let (a, b) = (dir.path("alpha"), dir.path("bravo"));
    // About 2 s into the run, SIGKILL bravo's launcher (its agents die with it).
    wait_progress(&alpha, "alpha", 20);
    let killed = bravo.sigkill(FORMATION);
    let fb = bravo.finish();
    assert_eq!(fb.signal(), Some(9), "bravo: {}", fb.stderr);
    let fa = alpha.finish();
    let exited = fa.ended - killed;
    let noticed = fa
        .lines
        .iter()
        .find(|(_, l)| l.contains("lost host bravo"))
        .map(|(at, _)| at.saturating_duration_since(killed));
    eprintln!(
        "{name}: alpha said it lost bravo {noticed:?} after the SIGKILL and exited {} \
         {exited:?} after it",
        fa.code
    );
    assert_eq!(fa.code, 3, "{}", fa.stderr);
    assert!(noticed.is_some(), "{}", fa.stderr);
    assert!(
        exited < Duration::from_secs(10),
        "alpha took {exited:?} to give up"
    );
    assert_agents_gone("bravo", &b);
    assert_host_left_nothing(&net, "alpha", &a);
    // bravo's shared memory outlives its SIGKILLed launcher until the next launch
    // or `clean` on that host removes it.
    let hb = net.host("bravo");
    let rb = json(&b.join("run.json"));
    let before = shm_of(&hb.seen(Path::new("/dev/shm")), &rb).len();
    let mut c = hb.command(FORMATION);
    c.arg("clean");
    let clean = HostProcess::spawn(c).finish();
    assert_eq!(clean.code, 0, "{}", clean.stderr);
    eprintln!("{name}: bravo's SIGKILLed run had left {before} shared memory files");
    assert!(shm_of(&hb.seen(Path::new("/dev/shm")), &rb).is_empty());
    assert!(!hb.seen(root_of(&rb)).exists(), "clean left bravo's root");
}
