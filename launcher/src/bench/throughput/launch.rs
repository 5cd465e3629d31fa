//! One `formation launch` of a generated scenario, as a child process of this one, in
//! a temp dir removed afterwards; its report.json, launch.json and the processes' CPU
//! records (`cpu/<id>.json`, see `formation_agents::cpu`) read back.

use std::io::Read;
use std::path::Path;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::thread::JoinHandle;
use std::time::Duration;

use anyhow::{Context, anyhow, bail};
use formation_agents::cpu::{CpuRecord, Usage, read_records};
use formation_runtime::record::{Report, RuntimeStats};
use rustix::process::{Pid, Signal, kill_process};

use super::tempdir;
use crate::launch::interrupt;

/// How the child launch runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mode {
    Deterministic,
    /// Scenario seconds per wall-clock second.
    Realtime {
        speed: f64,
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
        Mode::Realtime { speed } => cmd.args(["--mode", "realtime", "--speed", &speed.to_string()]),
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
    let text = std::fs::read_to_string(&report_path)
        .with_context(|| format!("cannot read {}", report_path.display()))?;
    let report: Report = serde_json::from_str(&text)
        .with_context(|| format!("{} is not a report", report_path.display()))?;
    let runtime = report
        .runtime
        .clone()
        .ok_or_else(|| anyhow!("{} has no runtime section", report_path.display()))?;
    let timing_path = out.join("launch.json");
    let text = std::fs::read_to_string(&timing_path)
        .with_context(|| format!("cannot read {}", timing_path.display()))?;
    let timing: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("{} is not JSON", timing_path.display()))?;
    let seconds = |key: &str| {
        timing[key]
            .as_f64()
            .ok_or_else(|| anyhow!("{} has no number `{key}`", timing_path.display()))
    };
    let mut cpu = read_records(out)?;
    cpu.push(launcher_cpu(out, &timing["cpu"])?);
    Ok(Launched {
        startup_s: seconds("startup_s")?,
        run_s: seconds("run_s")?,
        report,
        runtime,
        cpu,
    })
}

/// The launcher's own CPU record, from launch.json `cpu` and run.json `launcher_pid`.
fn launcher_cpu(out: &Path, cpu: &serde_json::Value) -> anyhow::Result<CpuRecord> {
    let usage = |key: &str| -> anyhow::Result<Usage> {
        serde_json::from_value(cpu[key].clone())
            .with_context(|| format!("launch.json has no usage `cpu.{key}`"))
    };
    let run_path = out.join("run.json");
    let text = std::fs::read_to_string(&run_path)
        .with_context(|| format!("cannot read {}", run_path.display()))?;
    let run: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("{} is not JSON", run_path.display()))?;
    Ok(CpuRecord {
        id: "launcher".into(),
        role: "launcher".into(),
        pid: run["launcher_pid"].as_u64().unwrap_or(0) as u32,
        start: Some(usage("start")?),
        loop_end: Some(usage("loop_end")?),
        exit: usage("exit")?,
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
