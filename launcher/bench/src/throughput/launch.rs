//! One `formation launch` of a generated scenario, as a child process of this one, in
//! a temp dir removed afterwards; its report.json, launch.json and the processes' CPU
//! records (`cpu/<id>.json`, see `formation_agents::cpu`) read back. A scenario with
//! hosts runs every host on this machine (one launcher each, `formation launch`'s
//! local multi-host run); each host's files are then in `hosts/<name>/`.

use std::io::Read;
use std::path::Path;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::thread::JoinHandle;
use std::time::Duration;

use anyhow::{Context, anyhow, bail};
use formation_agents::cpu::{CpuRecord, Usage, read_records};
use formation_runtime::record::bounded_read::{bounds, read_string};
use formation_runtime::record::{Report, RuntimeStats};
use rustix::process::{Pid, Signal, kill_process};

use super::tempdir;
use formation_launcher::launch::interrupt;

/// How the child launch runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mode {
    Deterministic,
    /// Scenario seconds per wall-clock second, and `launch --rt-priority`.
    Realtime {
        speed: f64,
        rt_priority: Option<u8>,
    },
}

/// What a finished launch reported.
#[derive(Debug, Clone)]
pub struct Launched {
    pub report: Report,
    pub runtime: RuntimeStats,
    /// launch.json: first spawn to every agent connected.
    pub startup_s: f64,
    /// launch.json: start broadcast to the last agent's exit.
    pub run_s: f64,
    /// Every agent's CPU record, then the launcher's (role `launcher`, from launch.json).
    pub cpu: Vec<CpuRecord>,
    /// A multi-host run: each host's own timing and clocks, in the scenario's order of
    /// hosts (empty for a single host).
    pub hosts: Vec<HostRun>,
}

/// One host of a multi-host launch (its launch.json and run.json).
#[derive(Debug, Clone)]
pub struct HostRun {
    pub host: String,
    pub startup_s: f64,
    pub run_s: f64,
    /// run.json `clocks`: each other host's CLOCK_REALTIME minus this one's, as the
    /// launchers measured at join (the gateways correct cross-host send stamps by it).
    pub clocks: Vec<Clock>,
}

#[derive(Debug, Clone, serde::Deserialize)]
pub struct Clock {
    pub host: String,
    pub clock_offset_ns: i64,
    pub round_trip_ns: u64,
}

/// Writes `text` as `<label>.toml` in a temp dir and launches it there.
///
/// Exit codes 0 and 1 (ran; tolerance met or not) count as a run; anything else is
/// an error carrying the child's stdout and stderr.
pub fn launch(exe: &Path, label: &str, text: &str, mode: Mode) -> anyhow::Result<Launched> {
    let tmp = tempdir::new(label)?;
    let file = tmp.path().join(format!("{label}.toml"));
    std::fs::write(&file, text).with_context(|| format!("cannot write {}", file.display()))?;
    let out = tmp.path().join("out");
    let mut cmd = Command::new(exe);
    cmd.arg("launch").arg(&file).arg("--out").arg(&out);
    match mode {
        Mode::Deterministic => cmd.args(["--mode", "deterministic"]),
        Mode::Realtime { speed, rt_priority } => {
            cmd.args(["--mode", "realtime", "--speed", &speed.to_string()]);
            if let Some(p) = rt_priority {
                cmd.args(["--rt-priority", &p.to_string()]);
            }
            &mut cmd
        }
    };
    let (status, stdout, stderr) = run_captured(cmd)?;
    if !matches!(status.code(), Some(0 | 1)) {
        bail!(
            "`formation launch` of {label} failed ({status})\n--- stdout ---\n{}\n--- stderr ---\n{}",
            tail(&stdout),
            tail(&stderr)
        );
    }
    read_outputs(&out).with_context(|| format!("reading the outputs of the launch of {label}"))
}

/// Lines of a failed child's output shown in the error (the last ones say why).
const SHOWN_LINES: usize = 40;

/// The last [`SHOWN_LINES`] lines of `text`, saying how many were left out.
pub(crate) fn tail(text: &str) -> String {
    let lines: Vec<&str> = text.trim_end().lines().collect();
    let skip = lines.len().saturating_sub(SHOWN_LINES);
    let shown = lines[skip..].join("\n");
    if skip == 0 {
        shown
    } else {
        format!("({skip} earlier lines left out)\n{shown}")
    }
}

fn read_outputs(out: &Path) -> anyhow::Result<Launched> {
    let report_path = out.join("report.json");
    let text = read_string(&report_path, &bounds::REPORT)?;
    let report: Report = serde_json::from_str(&text)
        .with_context(|| format!("{} is not a report", report_path.display()))?;
    let runtime = report
        .runtime
        .clone()
        .ok_or_else(|| anyhow!("{} has no runtime section", report_path.display()))?;
    let hosts_dir = out.join("hosts");
    if !hosts_dir.is_dir() {
        let (timing, cpu) = read_host(out, "launcher")?;
        return Ok(Launched {
            startup_s: timing.startup_s,
            run_s: timing.run_s,
            report,
            runtime,
            cpu,
            hosts: Vec::new(),
        });
    }
    let mut names: Vec<String> = std::fs::read_dir(&hosts_dir)
        .with_context(|| format!("cannot read {}", hosts_dir.display()))?
        .filter_map(|e| e.ok())
        .filter(|e| e.path().is_dir())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut hosts = Vec::new();
    let mut cpu = Vec::new();
    for name in names {
        let (mut timing, records) = read_host(&hosts_dir.join(&name), &format!("launcher-{name}"))?;
        timing.host = name;
        hosts.push(timing);
        cpu.extend(records);
    }
    let worst = |f: fn(&HostRun) -> f64| hosts.iter().map(f).fold(0.0, f64::max);
    Ok(Launched {
        startup_s: worst(|h| h.startup_s),
        run_s: worst(|h| h.run_s),
        report,
        runtime,
        cpu,
        hosts,
    })
}

/// One launcher's folder: its timing and clocks, and every CPU record (its agents',
/// then its own as `launcher_id`).
fn read_host(dir: &Path, launcher_id: &str) -> anyhow::Result<(HostRun, Vec<CpuRecord>)> {
    let timing_path = dir.join("launch.json");
    let text = read_string(&timing_path, &bounds::SMALL_RECORD)?;
    let timing: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("{} is not JSON", timing_path.display()))?;
    let seconds = |key: &str| {
        timing[key]
            .as_f64()
            .ok_or_else(|| anyhow!("{} has no number `{key}`", timing_path.display()))
    };
    let run_path = dir.join("run.json");
    let text = read_string(&run_path, &bounds::RUN_FILE)?;
    let run: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("{} is not JSON", run_path.display()))?;
    let clocks: Vec<Clock> = match run.get("clocks") {
        Some(c) => serde_json::from_value(c.clone())
            .with_context(|| format!("{}: `clocks` is not a list of clocks", run_path.display()))?,
        None => Vec::new(),
    };
    let mut cpu = read_records(dir)?;
    cpu.push(launcher_cpu(&run, launcher_id, &timing["cpu"])?);
    let host = HostRun {
        host: run["host"].as_str().unwrap_or_default().to_string(),
        startup_s: seconds("startup_s")?,
        run_s: seconds("run_s")?,
        clocks,
    };
    Ok((host, cpu))
}

/// The launcher's own CPU record, from launch.json `cpu` and run.json `launcher_pid`.
fn launcher_cpu(
    run: &serde_json::Value,
    id: &str,
    cpu: &serde_json::Value,
) -> anyhow::Result<CpuRecord> {
    let usage = |key: &str| -> anyhow::Result<Usage> {
        serde_json::from_value(cpu[key].clone())
            .with_context(|| format!("launch.json has no usage `cpu.{key}`"))
    };
    Ok(CpuRecord {
        id: id.into(),
        role: "launcher".into(),
        pid: run["launcher_pid"].as_u64().unwrap_or(0) as u32,
        start: Some(usage("start")?),
        loop_end: Some(usage("loop_end")?),
        exit: usage("exit")?,
        startup: Vec::new(),
        start_at_ns: None,
        loop_end_at_ns: None,
    })
}

/// Runs `cmd` with stdout and stderr captured. A SIGINT or SIGTERM to this process
/// is passed on to the child (by its pid), which then stops its agents and cleans up.
pub(crate) fn run_captured(mut cmd: Command) -> anyhow::Result<(ExitStatus, String, String)> {
    interrupt::install();
    let mut child = cmd
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .context("cannot start `formation launch`")?;
    let stdout = drain(child.stdout.take());
    let stderr = drain(child.stderr.take());
    let status = wait_forwarding_signals(&mut child)?;
    let text = |h: JoinHandle<String>| h.join().unwrap_or_default();
    Ok((status, text(stdout), text(stderr)))
}

fn drain(pipe: Option<impl Read + Send + 'static>) -> JoinHandle<String> {
    std::thread::spawn(move || {
        let mut bytes = Vec::new();
        if let Some(mut pipe) = pipe {
            let _ = pipe.read_to_end(&mut bytes);
        }
        String::from_utf8_lossy(&bytes).into_owned()
    })
}

fn wait_forwarding_signals(child: &mut Child) -> anyhow::Result<ExitStatus> {
    let mut forwarded = false;
    loop {
        if let Some(status) = child.try_wait().context("waiting for `formation launch`")? {
            if let Some(signal) = interrupt::received() {
                bail!("interrupted by signal {signal}");
            }
            return Ok(status);
        }
        if let (Some(signal), false) = (interrupt::received(), forwarded) {
            // Our own child, not yet reaped (try_wait said so): the pid is still its.
            if let Some(signal) = Signal::from_named_raw(signal) {
                let _ = kill_process(Pid::from_child(child), signal);
            }
            forwarded = true;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Fails if this process was asked to stop (checked between runs).
pub fn check_interrupt() -> anyhow::Result<()> {
    match interrupt::received() {
        Some(signal) => bail!("interrupted by signal {signal}"),
        None => Ok(()),
    }
}
