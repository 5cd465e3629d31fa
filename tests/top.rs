//! `formation top` (issue 12, "A live view") against real realtime launches: its
//! snapshots name every agent with its scenario parent, steps advance, each vehicle's
//! formation error is the one of trajectory.csv at the same step and falls within the
//! tolerance after tf as report.json says; it follows an agent across its kill and
//! restart and exits 0 when the run ends; an SE(3) run is watched alike, its twists
//! in SE(3)'s six fields; without a live run it exits 2; the interactive screen is
//! read through tmux where tmux is installed.

mod common;
mod privileged;

use common::observe::*;
use common::procs;
use common::*;
use formation_runtime::control::kinematics::formation_error;
use formation_runtime::lie::{LieGroup, Se2, Se3};
use formation_runtime::transport::WireGroup;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

const LONG: Duration = Duration::from_secs(120);

/// Example 3 (reference -> v1 -> {v2, v3}, v3 -> v4) and its parents.
const PARENTS: [(&str, Option<&str>); 5] = [
    ("reference", None),
    ("v1", Some("reference")),
    ("v2", Some("v1")),
    ("v3", Some("v1")),
    ("v4", Some("v3")),
];

/// A realtime launch of example 3 into `out` at `speed`, with `extra` arguments,
/// once its run.json is there.
fn realtime_launch(out: &Path, speed: &str, extra: &[&str]) -> Background {
    realtime_run(&scenario("paper-example-3.toml"), out, speed, extra, LONG)
}

/// `formation top DIR --once --json`: its snapshot (exit 0 expected).
fn snapshot(out: &Path) -> Value {
    let r = formation(&["top", out.to_str().unwrap(), "--once", "--json"]);
    assert_eq!(code(&r), 0, "{}", stderr(&r));
    serde_json::from_str(&stdout(&r)).unwrap_or_else(|e| panic!("{e}: {}", stdout(&r)))
}

fn agent<'a>(snap: &'a Value, id: &str) -> &'a Value {
    snap["agents"]
        .as_array()
        .expect("agents")
        .iter()
        .find(|a| a["id"] == id)
        .unwrap_or_else(|| panic!("no {id} in {snap}"))
}

/// Every agent of example 3 is there, with its scenario parent and a state.
fn assert_every_agent(snap: &Value) {
    let ids: Vec<&str> = snap["agents"]
        .as_array()
        .expect("agents")
        .iter()
        .map(|a| a["id"].as_str().expect("id"))
        .collect();
    assert_eq!(ids, PARENTS.map(|(id, _)| id), "{snap}");
    for (id, parent) in PARENTS {
        let a = agent(snap, id);
        assert_eq!(a["parent"].as_str(), parent, "{id}: {a}");
        assert!(a["states"].as_u64().expect("states") > 0, "{id}: {a}");
        assert!(a["step"].is_u64(), "{id}: {a}");
    }
    assert_eq!(snap["complete"], true, "{snap}");
}

/// Per (step, agent): the pose of trajectory.csv's row.
fn poses(trajectory: &Path) -> BTreeMap<(u64, String), Se2> {
    let text = std::fs::read_to_string(trajectory).expect("trajectory.csv");
    rows(&text)
        .into_iter()
        .map(|(key, bits)| {
            let [_, x, y, theta, ..] = bits.map(f64::from_bits);
            (key, Se2::new(x, y, theta))
        })
        .collect()
}

/// Vehicle `id`'s formation error at `step` from trajectory.csv (e* is the identity
/// in example 3 and in se3-helix-4, its tree in space).
fn recorded_error<G: LieGroup>(poses: &BTreeMap<(u64, String), G>, id: &str, step: u64) -> f64 {
    let parent = PARENTS
        .iter()
        .find(|(v, _)| *v == id)
        .and_then(|(_, p)| *p)
        .expect("a vehicle");
    let at = |who: &str| poses[&(step, who.to_string())];
    formation_error(&G::identity(), &at(parent), &at(id))
}

/// Checks every vehicle's (error_step, error) of `snap` against trajectory.csv.
fn assert_errors_are_the_runs<G: LieGroup>(snap: &Value, poses: &BTreeMap<(u64, String), G>) {
    for (id, parent) in PARENTS {
        let a = agent(snap, id);
        if parent.is_none() {
            assert!(a["error"].is_null(), "{a}");
            continue;
        }
        let (Some(step), Some(error)) = (a["error_step"].as_u64(), a["error"].as_f64()) else {
            continue;
        };
        assert!(error.is_finite(), "{id}: {a}");
        let want = recorded_error(poses, id, step);
        assert!(
            (error - want).abs() <= 1e-9 * want.max(1.0),
            "{id} at step {step}: top says {error}, trajectory.csv gives {want}"
        );
    }
}

/// The first snapshot after `first` in which every agent is there and has moved on
/// a step or more (the test fails after [`LONG`]).
fn advanced_from(out: &Path, first: &Value) -> Value {
    let began = Instant::now();
    loop {
        let second = snapshot(out);
        assert_every_agent(&second);
        let behind: Vec<&str> = PARENTS
            .iter()
            .map(|(id, _)| *id)
            .filter(|id| agent(&second, id)["step"].as_u64() <= agent(first, id)["step"].as_u64())
            .collect();
        if behind.is_empty() {
            return second;
        }
        assert!(
            began.elapsed() < LONG,
            "{behind:?} did not advance: {first} then {second}"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// The first snapshot more than half a second of scenario time past `tf` in which
/// every vehicle's error is of a step after `tf` (the test fails after [`LONG`]).
fn snapshot_past(out: &Path, tf: f64) -> Value {
    let began = Instant::now();
    loop {
        let snap = snapshot(out);
        let t = snap["progress"]["t"].as_f64().expect("t");
        let judged = snap["agents"].as_array().unwrap().iter().skip(1).all(|a| {
            a["error_step"]
                .as_u64()
                .is_some_and(|s| s as f64 * 0.01 > tf)
        });
        if t > tf + 0.5 && judged {
            return snap;
        }
        assert!(began.elapsed() < LONG, "never past tf: {snap}");
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// Whether every vehicle of the realtime run in `out` stepped, at each of its steps
/// from `from` to `to`, on its parent's state of that very step (inputs.csv). Under
/// load a vehicle may step on an older state carried forward (not a deadline miss
/// until it is more than two steps old); in the last steps before tf, where the law's
/// gain grows as 1/(tf - t), that alone leaves it off after tf by more than the
/// tolerance, though the run's verdict at tf holds.
fn stepped_on_time(out: &Path, from: u64, to: u64) -> bool {
    let text = std::fs::read_to_string(out.join("inputs.csv")).expect("inputs.csv");
    text.lines().skip(1).all(|line| {
        let cells: Vec<&str> = line.split(',').collect();
        let step: u64 = cells[0].parse().expect("a step");
        if cells[1] == "reference" || !(from..=to).contains(&step) {
            return true;
        }
        cells[2] == "parent" && cells[3].parse::<u64>().ok() == Some(step)
    })
}

/// The latest step any vehicle's error of `snap` is of.
fn latest_error_step(snap: &Value) -> u64 {
    snap["agents"]
        .as_array()
        .expect("agents")
        .iter()
        .filter_map(|a| a["error_step"].as_u64())
        .max()
        .expect("an error step")
}

/// The step of scenario time `t` in `snap`'s run.
fn step_of(snap: &Value, t: f64) -> u64 {
    let p = &snap["progress"];
    let (t0, t_end) = (p["t0"].as_f64().unwrap(), p["t_end"].as_f64().unwrap());
    let steps = p["steps_total"].as_f64().unwrap();
    ((t - t0) / (t_end - t0) * steps).round() as u64
}

#[test]
fn snapshots_name_every_agent_and_follow_the_run_to_its_tolerance() {
    let dir = TestDir::new("top-snap");
    let out = dir.path("run");
    let launch = realtime_launch(&out, "2", &[]);
    let first = snapshot(&out);
    assert_every_agent(&first);
    assert_eq!(first["mode"], "realtime");
    assert_eq!(first["speed"], 2.0);
    assert_eq!(first["ended"], false);
    assert_eq!(
        first["run_dir"].as_str(),
        out.to_str(),
        "the folder it was given"
    );
    let second = advanced_from(&out, &first);
    // After tf (t = 5 of 10, at speed 2 from 2.5 s on): within the tolerance, when
    // every vehicle stepped on time near tf (see `stepped_on_time`).
    let tf = first["progress"]["tf"].as_f64().expect("tf");
    let late = snapshot_past(&out, tf);
    let (status, _, err) = launch.finish(LONG);
    assert!(status.success(), "launch: {err}");
    let report = json(&out.join("report.json"));
    let tolerance = report["tolerance"].as_f64().expect("tolerance");
    let poses = poses(&out.join("trajectory.csv"));
    for snap in [&first, &second, &late] {
        assert_errors_are_the_runs(snap, &poses);
    }
    // Within the tolerance after tf if no vehicle stepped on an older state near tf.
    let on_time = stepped_on_time(&out, step_of(&first, tf) - 10, latest_error_step(&late));
    for (id, _) in &PARENTS[1..] {
        let early = agent(&first, id)["error"]
            .as_f64()
            .expect("an error early on");
        let after_tf = agent(&late, id)["error"]
            .as_f64()
            .expect("an error after tf");
        let terminal = vehicle(&report, id)["terminal_error"]
            .as_f64()
            .expect("terminal_error");
        assert!(
            after_tf < early && (after_tf <= tolerance || !on_time),
            "{id}: error {early} early, {after_tf} after tf (tolerance {tolerance}; every step near tf on its parent's state of the step: {on_time})"
        );
        assert!(
            terminal <= tolerance && early > terminal,
            "{id}: report's terminal error {terminal}, top's early {early}"
        );
    }
    assert_nothing_left(&out);
}

/// Waits for `launch` to pass and for `top --json` beside it to exit 0; returns top's
/// snapshots, the last of which says the run ended.
fn streamed_to_the_end(launch: Background, top: Background) -> Vec<Value> {
    let (status, _, err) = launch.finish(LONG);
    assert!(status.success(), "launch: {err}");
    let (top_status, lines, top_err) = top.finish(Duration::from_secs(10));
    assert_eq!(top_status.code(), Some(0), "top: {top_err}");
    let snaps: Vec<Value> = lines
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{e}: {l}")))
        .collect();
    let last = snaps.last().expect("at least one snapshot");
    assert_eq!(last["ended"], true, "{last}");
    snaps
}

/// `top --json` follows the run: an agent killed under it is shown again after its
/// restart (its step goes on, the restart and the fault are there), and it exits 0
/// with a last line saying the run ended.
#[test]
fn top_follows_an_agent_across_its_kill_and_exits_when_the_run_ends() {
    let dir = TestDir::new("top-kill");
    let out = dir.path("run");
    let launch = realtime_launch(&out, "2", &["--kill", "v3@2"]);
    let top = Background::formation("top", &["top", out.to_str().unwrap(), "--json"]);
    let snaps = streamed_to_the_end(launch, top);
    let last = snaps.last().expect("at least one snapshot");
    assert!(
        snaps[..snaps.len() - 1].iter().all(|s| s["ended"] == false),
        "ended before the last line"
    );
    assert_every_agent(last);
    // Steps that top saw of v3 before and after the kill at t = 2 (step 200).
    let v3_steps: Vec<u64> = snaps
        .iter()
        .filter_map(|s| agent(s, "v3")["step"].as_u64())
        .collect();
    assert!(
        v3_steps.iter().any(|&s| s < 200) && v3_steps.iter().any(|&s| s > 600),
        "v3 not seen on both sides of its kill: {v3_steps:?}"
    );
    assert_eq!(agent(last, "v3")["restarts"], 1, "{last}");
    let faults = last["faults"].as_array().expect("faults");
    assert!(
        faults
            .iter()
            .any(|f| f["kind"] == "kill" && f["agent"] == "v3" && f["outcome"] == "restarted"),
        "{faults:?}"
    );
    // The last states of the run: the report's final errors, from the same bits.
    let report = json(&out.join("report.json"));
    assert_eq!(vehicle(&report, "v3")["restarts"], 1);
    let poses = poses(&out.join("trajectory.csv"));
    for s in &snaps {
        assert_errors_are_the_runs(s, &poses);
    }
    for (id, _) in &PARENTS[1..] {
        let a = agent(last, id);
        assert_eq!(a["error_step"], 1000, "{a}");
        let final_error = vehicle(&report, id)["final_error"].as_f64().unwrap();
        let seen = a["error"].as_f64().expect("error");
        assert!(
            (seen - final_error).abs() <= 1e-12,
            "{id}: top {seen}, report {final_error}"
        );
    }
    assert_nothing_left(&out);
}

/// The columns of an SE(3) trajectory.csv.
const SE3_HEADER: &str = "step,t,id,x,y,z,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz";
/// SE(3)'s twist fields, as trajectory.csv and `top --json` name them.
const SE3_TWIST: [&str; 6] = ["vx", "vy", "vz", "wx", "wy", "wz"];

/// Per (step, agent) of an SE(3) trajectory.csv: the pose and the twist's six values.
fn se3_rows(trajectory: &Path) -> BTreeMap<(u64, String), (Se3, [f64; 6])> {
    let text = std::fs::read_to_string(trajectory).expect("trajectory.csv");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(SE3_HEADER));
    lines
        .map(|line| {
            let f: Vec<&str> = line.split(',').collect();
            assert_eq!(f.len(), 16, "row {line:?}");
            let v: Vec<f64> = f[3..]
                .iter()
                .map(|s| {
                    s.parse()
                        .unwrap_or_else(|e| panic!("{s:?} in {line:?}: {e}"))
                })
                .collect();
            let pose = Se3::from_pose_fields(&v[..7]).expect("a pose");
            let twist: [f64; 6] = v[7..].try_into().expect("six twist values");
            let step = f[0].parse().expect("a step");
            ((step, f[2].to_string()), (pose, twist))
        })
        .collect()
}

/// Every agent's twist in `snap` is its row's of trajectory.csv at its step, in
/// SE(3)'s six fields and no other.
fn assert_twists_are_the_runs(snap: &Value, rows: &BTreeMap<(u64, String), (Se3, [f64; 6])>) {
    for (id, _) in PARENTS {
        let a = agent(snap, id);
        let twist = a["twist"].as_object().expect("a twist");
        let names: Vec<&str> = twist.keys().map(String::as_str).collect();
        assert_eq!(names.len(), 6, "{id}: {a}");
        let step = a["step"].as_u64().expect("step");
        let (_, want) = rows[&(step, id.to_string())];
        for (name, want) in SE3_TWIST.iter().zip(want) {
            assert_eq!(
                twist[*name].as_f64(),
                Some(want),
                "{id} {name} at {step}: {a}"
            );
        }
    }
}

/// An SE(3) launch (se3-helix-4, example 3's tree in space) watched as an SE(2) one
/// is: `--once --json` names every agent with its parent and its twist in SE(3)'s
/// fields, the errors are those of trajectory.csv and within the tolerance after tf
/// (when every vehicle stepped on time near tf);
/// `--json` follows v3 across its kill and ends with the report's final errors.
#[test]
fn an_se3_run_is_watched_with_its_errors_twists_and_restarts() {
    let dir = TestDir::new("top-se3");
    let out = dir.path("run");
    let launch = realtime_run(
        &scenario("se3-helix-4.toml"),
        &out,
        "2",
        &["--kill", "v3@2"],
        LONG,
    );
    let top = Background::formation("top", &["top", out.to_str().unwrap(), "--json"]);
    let first = snapshot(&out);
    assert_every_agent(&first);
    assert_eq!(first["scenario"], "se3-helix-4");
    assert_eq!(first["mode"], "realtime");
    let second = advanced_from(&out, &first);
    let tf = first["progress"]["tf"].as_f64().expect("tf");
    let late = snapshot_past(&out, tf);
    let streamed = streamed_to_the_end(launch, top);
    let last = streamed.last().expect("at least one snapshot");
    assert_every_agent(last);

    let report = json(&out.join("report.json"));
    assert_eq!(report["group"], "SE3");
    let tolerance = report["tolerance"].as_f64().expect("tolerance");
    let rows = se3_rows(&out.join("trajectory.csv"));
    let poses: BTreeMap<(u64, String), Se3> = rows
        .iter()
        .map(|(k, (pose, _))| (k.clone(), *pose))
        .collect();
    for snap in [&first, &second, &late, last] {
        assert_errors_are_the_runs(snap, &poses);
        assert_twists_are_the_runs(snap, &rows);
    }
    for snap in &streamed {
        assert_errors_are_the_runs(snap, &poses);
    }
    // v3 seen on both sides of its kill at t = 2 (step 200), restarted once.
    let v3_steps: Vec<u64> = streamed
        .iter()
        .filter_map(|s| agent(s, "v3")["step"].as_u64())
        .collect();
    assert!(
        v3_steps.iter().any(|&s| s < 200) && v3_steps.iter().any(|&s| s > 600),
        "v3 not seen on both sides of its kill: {v3_steps:?}"
    );
    assert_eq!(agent(last, "v3")["restarts"], 1, "{last}");
    assert!(
        last["faults"]
            .as_array()
            .expect("faults")
            .iter()
            .any(|f| f["kind"] == "kill" && f["agent"] == "v3" && f["outcome"] == "restarted"),
        "{last}"
    );
    // As in the SE(2) test: within the tolerance after tf if every step near tf was
    // on time.
    let on_time = stepped_on_time(&out, step_of(&first, tf) - 10, latest_error_step(&late));
    for (id, _) in &PARENTS[1..] {
        let early = agent(&first, id)["error"]
            .as_f64()
            .expect("an error early on");
        let after_tf = agent(&late, id)["error"]
            .as_f64()
            .expect("an error after tf");
        assert!(
            after_tf < early && (after_tf <= tolerance || !on_time),
            "{id}: error {early} early, {after_tf} after tf (tolerance {tolerance}; every step near tf on its parent's state of the step: {on_time})"
        );
        let a = agent(last, id);
        assert_eq!(a["error_step"], 1000, "{a}");
        let final_error = vehicle(&report, id)["final_error"].as_f64().unwrap();
        let seen = a["error"].as_f64().expect("error");
        assert!(
            (seen - final_error).abs() <= 1e-12,
            "{id}: top {seen}, report {final_error}"
        );
    }
    assert_nothing_left(&out);
}

#[test]
fn without_a_live_run_top_exits_2_naming_why() {
    let dir = TestDir::new("top-none");
    let missing = dir.path("nothing-here");
    let r = formation(&["top", missing.to_str().unwrap(), "--once", "--json"]);
    assert_eq!(code(&r), 2, "{}", stderr(&r));
    assert!(
        stderr(&r).contains("run.json") && stderr(&r).contains("nothing-here"),
        "{}",
        stderr(&r)
    );
    // A launch that has ended.
    let out = dir.path("ended");
    let example = scenario("paper-example-3.toml");
    let r = formation(&[
        "launch",
        example.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code(&r), 0, "{}", stderr(&r));
    let r = formation(&["top", out.to_str().unwrap(), "--once"]);
    assert_eq!(code(&r), 2, "{}", stderr(&r));
    assert!(stderr(&r).contains("not live"), "{}", stderr(&r));
    // The screen needs a terminal; output to a pipe is refused before anything.
    let r = formation(&["top", out.to_str().unwrap()]);
    assert_eq!(code(&r), 2, "{}", stderr(&r));
    assert!(stderr(&r).contains("terminal"), "{}", stderr(&r));
    assert_nothing_left(&out);
}

/// In a /dev/shm of its own (no other run of the machine is seen): no run at all is
/// exit 2, and without RUN_DIR top takes the newest live launch.
#[test]
fn without_run_dir_top_takes_the_newest_live_run() {
    if !privileged::isolated("without_run_dir_top_takes_the_newest_live_run") {
        return;
    }
    let r = formation(&["top", "--once", "--json"]);
    assert_eq!(code(&r), 2, "{}", stderr(&r));
    assert!(stderr(&r).contains("no live run"), "{}", stderr(&r));
    let dir = TestDir::new("top-newest");
    let (older, newer) = (dir.path("older"), dir.path("newer"));
    let first = realtime_launch(&older, "1", &[]);
    let second = realtime_launch(&newer, "1", &[]);
    let r = formation(&["top", "--once", "--json"]);
    assert_eq!(code(&r), 0, "{}", stderr(&r));
    let snap: Value = serde_json::from_str(&stdout(&r)).expect("json");
    let want = newer.canonicalize().expect("the folder");
    assert_eq!(snap["run_dir"].as_str(), want.to_str(), "{snap}");
    assert_every_agent(&snap);
    for launch in [first, second] {
        let (status, _, err) = launch.finish(LONG);
        assert!(status.success(), "{err}");
    }
    assert_nothing_left(&older);
    assert_nothing_left(&newer);
}

/// A tmux server of its own, its socket in the test's folder (not in /tmp/tmux-<uid>,
/// where tmux would leave it), killed and its socket removed on drop.
struct Tmux {
    socket: PathBuf,
}

impl Tmux {
    fn command(&self) -> Command {
        let mut c = Command::new("tmux");
        c.arg("-S").arg(&self.socket);
        c
    }

    fn run(&self, args: &[&str]) -> String {
        let out = self.command().args(args).output().expect("running tmux");
        assert!(
            out.status.success(),
            "tmux {args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8_lossy(&out.stdout).into_owned()
    }

    /// A detached session `top` of 140 x 30 running `shell`.
    fn start(&self, shell: &str) {
        self.run(&[
            "new-session",
            "-d",
            "-s",
            "top",
            "-x",
            "140",
            "-y",
            "30",
            shell,
        ]);
    }

    fn screen(&self) -> String {
        self.run(&["capture-pane", "-p", "-t", "top"])
    }

    /// Waits for the screen to satisfy `ok`.
    fn await_screen(&self, what: &str, ok: impl Fn(&str) -> bool) -> String {
        let began = Instant::now();
        loop {
            let screen = self.screen();
            if ok(&screen) {
                return screen;
            }
            assert!(
                began.elapsed() < Duration::from_secs(20),
                "the screen never showed {what}:\n{screen}"
            );
            std::thread::sleep(Duration::from_millis(100));
        }
    }
}

impl Drop for Tmux {
    fn drop(&mut self) {
        let _ = self.command().arg("kill-server").output();
        let _ = std::fs::remove_file(&self.socket);
    }
}

/// The rows of the agent table on a captured screen, in screen order: (id, error).
fn table(screen: &str) -> Vec<(String, Option<f64>)> {
    screen
        .lines()
        .skip_while(|l| !l.starts_with("agent "))
        .skip(1)
        .map(|l| l.split_whitespace().collect::<Vec<_>>())
        .take_while(|w| w.len() >= 13)
        .map(|w| (w[0].to_string(), w[4].parse().ok()))
        .collect()
}

#[test]
fn the_screen_in_tmux_sorts_by_error_and_age_and_quits() {
    if Command::new("tmux").arg("-V").output().is_err() {
        eprintln!(
            "the_screen_in_tmux_sorts_by_error_and_age_and_quits: skipped: tmux is not on PATH"
        );
        return;
    }
    let dir = TestDir::new("top-tmux");
    let out = dir.path("run");
    let launch = realtime_launch(&out, "1", &[]);
    let socket = dir.path("tmux.sock");
    let tmux = Tmux {
        socket: socket.clone(),
    };
    let status: PathBuf = dir.path("top-exit");
    let shell = format!(
        "{FORMATION} top {}; echo $? > {}",
        out.display(),
        status.display()
    );
    tmux.start(&shell);
    let screen = tmux.await_screen("every agent running", |s| {
        let rows = table(s);
        rows.len() == 5 && s.matches("running").count() == 5
    });
    assert!(
        screen.contains("formation top: paper-example-3"),
        "{screen}"
    );
    assert!(screen.contains("sorted by tree"), "{screen}");
    let ids: Vec<String> = table(&screen).into_iter().map(|(id, _)| id).collect();
    assert_eq!(ids, PARENTS.map(|(id, _)| id.to_string()), "{screen}");

    tmux.run(&["send-keys", "-t", "top", "e"]);
    let screen = tmux.await_screen("the error order", |s| s.contains("sorted by error"));
    let errors: Vec<f64> = table(&screen).into_iter().filter_map(|(_, e)| e).collect();
    assert_eq!(errors.len(), 4, "{screen}");
    assert!(
        errors.windows(2).all(|w| w[0] >= w[1]),
        "not largest error first:\n{screen}"
    );
    assert_eq!(
        table(&screen).last().map(|(id, _)| id.as_str()),
        Some("reference")
    );

    tmux.run(&["send-keys", "-t", "top", "a"]);
    tmux.await_screen("the age order", |s| s.contains("sorted by age"));

    tmux.run(&["send-keys", "-t", "top", "q"]);
    let began = Instant::now();
    // The shell writes top's exit status and a newline once top has quit.
    let written = || std::fs::read_to_string(&status).unwrap_or_default();
    while !written().ends_with('\n') {
        assert!(
            began.elapsed() < Duration::from_secs(10),
            "top did not quit"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    assert_eq!(written().trim(), "0");
    let (ok, _, err) = launch.finish(LONG);
    assert!(ok.success(), "{err}");
    drop(tmux);
    assert!(!socket.exists(), "tmux's socket was left behind");
    assert_nothing_left(&out);
}

/// A terminal that hangs up under the screen (its tmux server killed, as when an ssh
/// connection drops) ends `formation top` at once: it neither reads the dead
/// terminal in a loop nor waits for the run to end.
#[test]
fn the_screen_exits_when_its_terminal_hangs_up() {
    if Command::new("tmux").arg("-V").output().is_err() {
        eprintln!("the_screen_exits_when_its_terminal_hangs_up: skipped: tmux is not on PATH");
        return;
    }
    let dir = TestDir::new("top-hangup");
    let out = dir.path("run");
    let launch = realtime_launch(&out, "1", &[]);
    let socket = dir.path("tmux.sock");
    let tmux = Tmux {
        socket: socket.clone(),
    };
    // `exec`: the pane's process is top itself.
    let shell = format!("exec {FORMATION} top {}", out.display());
    tmux.start(&shell);
    tmux.await_screen("every agent running", |s| s.matches("running").count() == 5);
    let pid: i32 = tmux
        .run(&["list-panes", "-t", "top", "-F", "#{pane_pid}"])
        .trim()
        .parse()
        .expect("the pane's pid");
    assert!(procs::alive(pid));
    tmux.run(&["kill-server"]);
    let hung_up = Instant::now();
    while procs::alive(pid) {
        assert!(
            hung_up.elapsed() < Duration::from_secs(1),
            "top still running {:?} after its terminal hung up (state {:?})",
            hung_up.elapsed(),
            procs::state(pid)
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    // The run goes on without its viewer, to its end.
    let (ok, _, err) = launch.finish(LONG);
    assert!(ok.success(), "{err}");
    drop(tmux);
    assert!(!socket.exists(), "tmux's socket was left behind");
    assert_nothing_left(&out);
}
