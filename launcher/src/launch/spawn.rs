//! Where the agent processes are spawned: `formation agent ...` re-executed from this
//! binary, each in its own process group (so a Ctrl-C reaches the launcher, which
//! then stops them), stdin/stdout piped for the control protocol, stderr to a log.

use crate::commands::agent::ModeArg;
use anyhow::Context;
use formation_agents::Role;
use std::fs::File;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{ChildStdin, ChildStdout, Command, Stdio};

/// One agent as the launcher knows it.
#[derive(Debug, Clone)]
pub struct AgentSpec {
    pub id: String,
    pub role: Role,
    /// The parent's id for vehicles.
    pub parent: Option<String>,
    /// Test only: `--misbehave KIND@STEP` for this agent.
    pub misbehave: Option<String>,
    /// Test only: the agent sleeps this long before it connects (a long start-up,
    /// so that a test surely kills it before the run is ready).
    pub startup_delay_ms: u64,
}

/// What every agent of the run is given.
#[derive(Debug, Clone)]
pub struct RunSpec {
    pub run_id: String,
    pub scenario: PathBuf,
    /// The run plan of `scenario` that the agents read (`scenario::write_plan`).
    pub plan: PathBuf,
    pub mode: ModeArg,
    pub speed: f64,
    pub out: PathBuf,
    pub logs: PathBuf,
    /// Observer slots per agent (`launch --observers`).
    pub observers: usize,
    /// A multi-host run: what the host's gateway is told of the network.
    pub net: Option<formation_agents::NetConfig>,
    /// Realtime: the `SCHED_FIFO` priority of the reference's and the vehicles' loops
    /// (`launch --rt-priority`).
    pub rt_priority: Option<u8>,
}

/// A started agent: its pid and its ends of the control pipes.
pub struct Spawned {
    pub pid: u32,
    pub stdin: ChildStdin,
    pub stdout: ChildStdout,
    pub log: PathBuf,
}

/// Starts `agent`; `resume` for a restart, `gated` for a reference held at the
/// launcher's gate (deterministic fault injection).
pub fn spawn(
    exe: &Path,
    run: &RunSpec,
    agent: &AgentSpec,
    resume: bool,
    gated: bool,
) -> anyhow::Result<Spawned> {
    let log = run.logs.join(format!("{}.log", agent.id));
    // Append: a restarted agent's log continues its predecessor's.
    let stderr = File::options()
        .create(true)
        .append(true)
        .open(&log)
        .with_context(|| format!("cannot create {}", log.display()))?;
    let mode = match run.mode {
        ModeArg::Deterministic => "deterministic",
        ModeArg::Realtime => "realtime",
    };
    let mut command = Command::new(exe);
    command.arg("agent");
    if resume {
        command.arg("--resume");
    }
    if gated {
        command.arg("--gated");
    }
    if let Some(m) = &agent.misbehave {
        command.args(["--misbehave", m]);
    }
    if let (Some(p), Role::Reference | Role::Vehicle) = (run.rt_priority, agent.role) {
        command.args(["--rt-priority", &p.to_string()]);
    }
    if agent.startup_delay_ms > 0 {
        command.args(["--startup-delay-ms", &agent.startup_delay_ms.to_string()]);
    }
    if let (Some(net), Role::Gateway) = (&run.net, agent.role) {
        command.args(["--host", &net.host, "--net-run", &net.run]);
        for e in &net.connect {
            command.args(["--zenoh-connect", e]);
        }
        for e in &net.listen {
            command.args(["--zenoh-listen", e]);
        }
        if let Some(file) = &net.zenoh_config {
            command.arg("--zenoh-config").arg(file);
        }
        for (host, ns) in &net.clock_offsets {
            command.args(["--clock-offset", &format!("{host}={ns}")]);
        }
    }
    let mut child = command
        .args([
            "--role",
            agent.role.name(),
            "--id",
            &agent.id,
            "--run",
            &run.run_id,
            "--mode",
            mode,
        ])
        .arg("--scenario")
        .arg(&run.scenario)
        .arg("--plan")
        .arg(&run.plan)
        .arg("--out")
        .arg(&run.out)
        .args(["--speed", &run.speed.to_string()])
        .args(["--observers", &run.observers.to_string()])
        .args(["--launcher-pid", &std::process::id().to_string()])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(stderr)
        .process_group(0)
        .spawn()
        .with_context(|| format!("cannot start the {} process {}", agent.role, agent.id))?;
    let (Some(stdin), Some(stdout)) = (child.stdin.take(), child.stdout.take()) else {
        anyhow::bail!("no control pipe to {}", agent.id);
    };
    // The child is reaped by the launcher's reaper (waitpid), not through `Child`.
    Ok(Spawned {
        pid: child.id(),
        stdin,
        stdout,
        log,
    })
}
