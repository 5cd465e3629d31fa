//! `formation bench robots`: a realtime launch of N ROS 2 robot vehicles (a star
//! around the reference; each vehicle its own process, the launcher's one ROS 2
//! session carrying every robot's poses and commands) against N simulated robots
//! served in this process (the robots of `formation robot`), at the scenario's rate.
//! Measured in one sitting:
//!
//! * command latency: each command's receipt at its robot (CLOCK_REALTIME) minus its
//!   rmw_zenoh attachment's source timestamp, stamped as the vehicle publishes it
//!   right after its law's step;
//! * pose to command: the age of the pose each command was computed from (from the
//!   pose's stamp to the law's step, the vehicles' `pose_age`) plus that latency;
//! * death to stop: one vehicle SIGKILLed mid-run, to its robot's receipt of a zero
//!   twist (the supervisor's, on its behalf);
//! * the baseline, `zenoh-raw`: the same messages (a Twist's CDR and the 33-byte
//!   attachment, N streams at the same rate) between two plain Zenoh sessions of
//!   this process over the same loopback TCP, for as long;
//! * the floor of the machine: in the same star without robots, the age of the
//!   reference's states at the vehicles (one iceoryx2 hop, with N + 2 processes
//!   waking at every tick), which a command, sent after its vehicle's step, waits
//!   behind as well.

mod baseline;

use crate::throughput::exe::Exe;
use crate::throughput::tempdir;
use anyhow::{Context, bail};
use clap::Args;
use formation_launcher::exit::{BadInput, Exit};
use formation_launcher::robot_sim::{RobotPace, SimRobot, robots_of, serve};
use formation_runtime::lie::Se2;
use formation_runtime::scenario::{self, AnyScenario, Scenario};
use formation_runtime::transport::monotonic_ns;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

#[derive(Debug, Args)]
pub struct RobotsArgs {
    /// Robot vehicles (each its own process; the launcher's ROS 2 session carries them all).
    #[arg(long, default_value_t = 4)]
    pub robots: usize,
    /// Steps (and robot poses) per second.
    #[arg(long, default_value_t = 100.0)]
    pub rate: f64,
    /// Seconds of each run.
    #[arg(long, default_value_t = 6.0)]
    pub seconds: f64,
    /// Also write the result as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
}

/// Percentiles in microseconds.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Micros {
    pub samples: usize,
    pub p50_us: f64,
    pub p99_us: f64,
    pub max_us: f64,
}

impl Micros {
    pub fn of(ns: &mut [i64]) -> Option<Micros> {
        if ns.is_empty() {
            return None;
        }
        ns.sort_unstable();
        let at = |q: f64| formation_runtime::record::nearest_rank(ns, q) as f64 * 1e-3;
        Some(Micros {
            samples: ns.len(),
            p50_us: at(0.5),
            p99_us: at(0.99),
            max_us: at(1.0),
        })
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct RobotsResult {
    pub robots: usize,
    pub rate_hz: f64,
    pub seconds: f64,
    pub command: Micros,
    pub baseline_zenoh_raw: Micros,
    pub command_p50_ratio: f64,
    /// The median over the vehicles of their pose ages' p50 (ms): from the pose's
    /// stamp to the law's step that used it.
    pub pose_age_p50_ms: f64,
    /// The largest of the vehicles' pose ages' p99 (ms).
    pub pose_age_p99_ms: f64,
    /// Pose to command at the robot, p50: the pose age's p50 plus the command's
    /// (a sum of medians, ms).
    pub pose_to_command_p50_ms: f64,
    pub death_to_stop_ms: f64,
    pub deadline_misses: u64,
    pub verdict: bool,
    /// Cores the vehicles' loops used (their CPU over the run's wall time), with their
    /// robots, and in the same star without robots (plain realtime, same sitting).
    pub vehicle_cores_with_robots: f64,
    pub vehicle_cores_without: f64,
    /// Cores the launcher used during the run (its ROS 2 session and the bridge of
    /// poses and commands, beside its supervision).
    pub launcher_cores: f64,
    /// The floor: in the star without robots, the reference's states' age at the
    /// vehicles, the median of the edges' p50 and the largest p99 (us).
    pub star_state_age_p50_us: f64,
    pub star_state_age_p99_us: f64,
    /// Cores this process's simulated robots used meanwhile.
    pub robot_cores: f64,
    /// Cores this machine has.
    pub cores: usize,
}

/// A star of `n` robot vehicles at rate `rate` for `seconds`: each follows the
/// reference at a place of its own, starting there.
fn star(n: usize, rate: f64, seconds: f64) -> String {
    let dt = 1.0 / rate;
    let mut text = format!(
        "name = \"robots-{n}\"\nt0 = 0.0\ntf = {tf}\nt_end = {seconds}\ndt = {dt}\n\
         [law]\nkind = \"switching\"\nalpha = 0.6\n\
         [reference]\npose = {{ x = 0.0, y = 0.0, theta = 0.0 }}\n\
         twist = {{ vx = 0.5, vy = 0.0, omega = 0.1 }}\n\
         [monitor]\ntolerance = 0.05\n",
        tf = (seconds / 2.0).max(dt),
    );
    for k in 0..n {
        let a = k as f64 * std::f64::consts::TAU / n as f64;
        let (x, y) = (2.0 * a.cos(), 2.0 * a.sin());
        text.push_str(&format!(
            "[[vehicles]]\nid = \"v{k}\"\nparent = \"reference\"\n\
             pose = {{ x = {x}, y = {y}, theta = 0.0 }}\n\
             desired = {{ x = {x}, y = {y}, theta = 0.0 }}\n\
             ros2 = {{ namespace = \"/r{k}\" }}\n"
        ));
    }
    text
}

pub fn run(args: &RobotsArgs) -> anyhow::Result<Exit> {
    if !(1..=256).contains(&args.robots) {
        return Err(BadInput(format!(
            "--robots must lie from 1 to 256, got {}",
            args.robots
        ))
        .into());
    }
    if !(args.rate.is_finite() && (1.0..=1000.0).contains(&args.rate)) {
        return Err(BadInput(format!(
            "--rate must lie from 1 to 1000 Hz, got {}",
            args.rate
        ))
        .into());
    }
    if !(args.seconds.is_finite() && (1.0..=600.0).contains(&args.seconds)) {
        return Err(BadInput(format!(
            "--seconds must lie from 1 to 600, got {}",
            args.seconds
        ))
        .into());
    }
    let result = measure(args)?;
    print(&result);
    if let Some(path) = &args.json {
        std::fs::write(path, serde_json::to_string_pretty(&result)? + "\n")
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(Exit::Passed)
}

/// Cores the launcher of the run in `out` used from the start to the last exit
/// (`launch.json`'s CPU over its run time).
fn launcher_cores(out: &Path) -> anyhow::Result<f64> {
    let launch: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("launch.json"))?)?;
    let ns = |at: &str| {
        let u = &launch["cpu"][at];
        u["user_ns"].as_f64().unwrap_or(0.0) + u["system_ns"].as_f64().unwrap_or(0.0)
    };
    let run_s = launch["run_s"]
        .as_f64()
        .context("launch.json has no run_s")?;
    Ok((ns("loop_end") - ns("start")) * 1e-9 / run_s)
}

/// The reference's states' age at the vehicles of the run in `out`: the median of
/// the edges' p50 and the largest p99 (us).
fn state_ages(out: &Path) -> anyhow::Result<(f64, f64)> {
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json"))?)?;
    let edges = report["runtime"]["edges"]
        .as_array()
        .context("report.json has no runtime edges")?;
    let mut p50: Vec<f64> = edges.iter().filter_map(|e| e["p50_ns"].as_f64()).collect();
    p50.sort_by(f64::total_cmp);
    let median = p50.get(p50.len() / 2).copied().context("no edge ages")?;
    let p99 = edges
        .iter()
        .filter_map(|e| e["p99_ns"].as_f64())
        .fold(0.0, f64::max);
    Ok((median * 1e-3, p99 * 1e-3))
}

/// Cores the vehicles' loops of the run in `out` used: their CPU from start to loop
/// end (`cpu/<id>.json`) over the run's wall time (`launch.json`).
fn vehicle_cores(out: &Path) -> anyhow::Result<f64> {
    let records = formation_agents::cpu::read_records(out)?;
    let cpu_s: f64 = records
        .iter()
        .filter(|r| r.role == "vehicle")
        .filter_map(|r| r.run())
        .map(|u| (u.user_ns + u.system_ns) as f64 * 1e-9)
        .sum();
    let launch: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("launch.json"))?)?;
    let run_s = launch["run_s"]
        .as_f64()
        .context("launch.json has no run_s")?;
    Ok(cpu_s / run_s)
}

/// The same star without robots, realtime: its vehicles' cores and its states' ages
/// ([`state_ages`]).
fn without_robots(exe: &Path, tmp: &Path, args: &RobotsArgs) -> anyhow::Result<(f64, (f64, f64))> {
    let text: String = star(args.robots, args.rate, args.seconds)
        .lines()
        .filter(|l| !l.starts_with("ros2 = "))
        .map(|l| format!("{l}\n"))
        .collect();
    let file = tmp.join("plain.toml");
    std::fs::write(&file, text)?;
    let out = tmp.join("plain");
    let done = Command::new(exe)
        .arg("launch")
        .arg(&file)
        .args(["--mode", "realtime", "--out"])
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .output()?;
    if !matches!(done.status.code(), Some(0 | 1)) {
        bail!(
            "the launch without robots failed: {}",
            String::from_utf8_lossy(&done.stderr)
        );
    }
    Ok((vehicle_cores(&out)?, state_ages(&out)?))
}

fn measure(args: &RobotsArgs) -> anyhow::Result<RobotsResult> {
    let exe = Exe::pinned()?;
    let tmp = tempdir::new("robots")?;
    let file = tmp.path().join("robots.toml");
    std::fs::write(&file, star(args.robots, args.rate, args.seconds))?;
    let s: Scenario<Se2> = match scenario::load_any(&file)? {
        AnyScenario::Se2(s) => s,
        AnyScenario::Se3(_) => bail!("the generated scenario is SE(2)"),
    };
    let port = formation_launcher::hosts::ports::free_loopback_ports(1)?[0];
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let net = formation_agents::ros2::Ros2Net {
        connect: Vec::new(),
        listen: vec![endpoint.clone()],
        zenoh_config: None,
    };
    let session = net.open()?;
    let pace = RobotPace {
        rate: args.rate,
        cmd_timeout: 0.5,
    };
    let robots = robots_of(&session, &s, pace)?;
    let (self_before, wall_before) = (formation_agents::cpu::Usage::now(), Instant::now());
    let stop = Arc::new(AtomicBool::new(false));
    let served = {
        let stop = stop.clone();
        std::thread::spawn(move || -> anyhow::Result<Vec<SimRobot<Se2>>> {
            let mut robots = robots;
            serve(&mut robots, pace.rate, |_| stop.load(Ordering::SeqCst))?;
            Ok(robots)
        })
    };
    let out = tmp.path().join("out");
    let launch = Command::new(exe.path())
        .arg("launch")
        .arg(&file)
        .args(["--mode", "realtime", "--ros2-connect", &endpoint, "--out"])
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .context("starting the launch")?;
    let killed = kill_mid_run(&out, args.seconds, "v0");
    let done = launch.wait_with_output()?;
    stop.store(true, Ordering::SeqCst);
    let robots = served
        .join()
        .map_err(|_| anyhow::anyhow!("the robots' thread panicked"))??;
    let self_after = formation_agents::cpu::Usage::now();
    let robot_cores = ((self_after.user_ns + self_after.system_ns)
        - (self_before.user_ns + self_before.system_ns)) as f64
        * 1e-9
        / wall_before.elapsed().as_secs_f64();
    let _ = zenoh::Wait::wait(session.close());
    if !matches!(done.status.code(), Some(0 | 1)) {
        bail!(
            "the launch failed ({}): {}",
            done.status,
            String::from_utf8_lossy(&done.stderr)
        );
    }
    let killed = killed?;
    let mut command: Vec<i64> = robots.iter().flat_map(|r| r.command_latencies()).collect();
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json"))?)?;
    let pose_age = pose_ages(&out)?;
    let death = robots
        .iter()
        .find(|r| r.id() == "v0")
        .and_then(|r| {
            r.report()
                .stops_ns
                .iter()
                .map(|s| s.0)
                .find(|&s| s > killed)
        })
        .map(|s| (s - killed) as f64 * 1e-6)
        .context("v0's robot got no zero twist after the kill")?;
    let vehicle_cores_with_robots = vehicle_cores(&out)?;
    let launcher_cores = launcher_cores(&out)?;
    let (vehicle_cores_without, star_ages) = without_robots(exe.path(), tmp.path(), args)?;
    let mut baseline_ns = baseline::zenoh_raw(args.robots, args.rate, args.seconds)?;
    let command_us = Micros::of(&mut command).context("no command reached a robot")?;
    let base_us = Micros::of(&mut baseline_ns).context("no baseline message arrived")?;
    // Each vehicle's pose ages (p50 and p99 of its record): the median of the p50s,
    // the largest p99.
    let mut p50s: Vec<f64> = pose_age.iter().map(|a| a.0).collect();
    p50s.sort_by(f64::total_cmp);
    let pose_age_p50_ms = p50s.get(p50s.len() / 2).copied().context("no pose ages")?;
    let pose_age_p99_ms = pose_age.iter().map(|a| a.1).fold(0.0, f64::max);
    Ok(RobotsResult {
        robots: args.robots,
        rate_hz: args.rate,
        seconds: args.seconds,
        command_p50_ratio: command_us.p50_us / base_us.p50_us,
        command: command_us,
        baseline_zenoh_raw: base_us,
        pose_age_p50_ms,
        pose_age_p99_ms,
        pose_to_command_p50_ms: pose_age_p50_ms + command_us.p50_us * 1e-3,
        death_to_stop_ms: death,
        deadline_misses: report["runtime"]["deadline_misses"].as_u64().unwrap_or(0),
        verdict: report["passed"].as_bool().unwrap_or(false),
        vehicle_cores_with_robots,
        vehicle_cores_without,
        launcher_cores,
        star_state_age_p50_us: star_ages.0,
        star_state_age_p99_us: star_ages.1,
        robot_cores,
        cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
    })
}

/// SIGKILLs vehicle `id` of the launch writing `out` halfway through its run;
/// CLOCK_MONOTONIC ns of the signal.
fn kill_mid_run(out: &Path, seconds: f64, id: &str) -> anyhow::Result<u64> {
    let began = Instant::now();
    while !out.join("agents.json").exists() {
        if began.elapsed() > Duration::from_secs(60) {
            bail!("the launch wrote no agents.json within 60 s");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_secs_f64(seconds / 2.0));
    let agents: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("agents.json"))?)?;
    let pid = agents
        .as_array()
        .and_then(|a| a.iter().find(|a| a["id"] == id))
        .and_then(|a| a["pid"].as_i64())
        .with_context(|| format!("no pid of {id} in agents.json"))?;
    // SAFETY: kill(2) of an agent of the launch this process started, by its pid.
    unsafe { libc::kill(pid as i32, libc::SIGKILL) };
    Ok(monotonic_ns())
}

/// Each vehicle's pose age percentiles (p50, p99, in ms) from its robot record.
fn pose_ages(out: &Path) -> anyhow::Result<Vec<(f64, f64)>> {
    let mut ages = Vec::new();
    for entry in std::fs::read_dir(out.join("robots"))? {
        let path = entry?.path();
        if path.extension().is_none_or(|x| x != "json") {
            continue;
        }
        let record: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path)?)
            .with_context(|| format!("{} is not a robot record", path.display()))?;
        let age = &record["pose_age"];
        if let (Some(p50), Some(p99)) = (age["p50_ms"].as_f64(), age["p99_ms"].as_f64()) {
            ages.push((p50, p99));
        }
    }
    Ok(ages)
}

fn print(r: &RobotsResult) {
    println!(
        "bench robots: {} robots at {} Hz for {} s (verdict {}, deadline misses {})",
        r.robots,
        r.rate_hz,
        r.seconds,
        if r.verdict { "passed" } else { "missed" },
        r.deadline_misses
    );
    let row = |name: &str, m: &Micros| {
        println!(
            "  {name:<34} p50 {:>9.1} us  p99 {:>9.1} us  max {:>9.1} us  ({} samples)",
            m.p50_us, m.p99_us, m.max_us, m.samples
        )
    };
    row("command (publish to receipt)", &r.command);
    row("zenoh-raw (same messages)", &r.baseline_zenoh_raw);
    println!("  command p50 / zenoh-raw p50: {:.2}x", r.command_p50_ratio);
    println!(
        "  pose age at the law's step        p50 {:>9.2} ms  p99 {:>9.2} ms  (median p50, largest p99 of the vehicles)",
        r.pose_age_p50_ms, r.pose_age_p99_ms
    );
    println!(
        "  pose to command at the robot      p50 {:>9.2} ms  (pose age p50 + command p50)",
        r.pose_to_command_p50_ms
    );
    println!(
        "  SIGKILL of v0 to its robot's zero twist: {:.1} ms",
        r.death_to_stop_ms
    );
    println!(
        "  floor: the star without robots, reference's states at the vehicles p50 {:.1} us  p99 {:.1} us",
        r.star_state_age_p50_us, r.star_state_age_p99_us
    );
    println!(
        "  cores used: vehicles {:.2} with robots ({:.2} in the same star without), launcher {:.2}, robots {:.2}; of {}",
        r.vehicle_cores_with_robots,
        r.vehicle_cores_without,
        r.launcher_cores,
        r.robot_cores,
        r.cores
    );
}
