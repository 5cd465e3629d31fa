//! Where the agent processes are spawned: `formation agent --role R --id ID --config
//! JSON` re-executed from this binary, the JSON the agent's one configuration
//! ([`AgentConfig::encode`]), each in its own process group (so a Ctrl-C reaches the
//! launcher, which then stops them), stdin/stdout piped for the control protocol,
//! stderr to a log.

use anyhow::Context;
use formation_agents::{AgentConfig, Misbehave, Mode, Role};
use std::fs::File;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{ChildStdin, ChildStdout, Command, Stdio};
use std::time::Duration;

/// One agent as the launcher knows it.
#[derive(Debug, Clone)]
pub struct AgentSpec {
    pub id: String,
    pub role: Role,
    /// The parent's id for vehicles.
    pub parent: Option<String>,
    /// Test only: the malformed sample this vehicle publishes (`--misbehave`).
    pub misbehave: Option<Misbehave>,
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
    pub mode: Mode,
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
    let config = AgentConfig {
        plan: Some(run.plan.clone()),
        speed: run.speed,
        resume,
        misbehave: agent.misbehave,
        gated,
        startup_delay: Duration::from_millis(agent.startup_delay_ms),
        observers: run.observers,
        // The network is the gateway's business.
        net: run.net.clone().filter(|_| agent.role == Role::Gateway),
        // The realtime loops of the reference and the vehicles; the monitor and the
        // gateway stay ordinary.
        rt_priority: run
            .rt_priority
            .filter(|_| matches!(agent.role, Role::Reference | Role::Vehicle)),
        ..AgentConfig::new(
            agent.role,
            &agent.id,
            &run.run_id,
            &run.scenario,
            run.mode,
            &run.out,
        )
    };
    let mut child = agent_command(exe, &config)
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

/// `exe agent --role R --id ID --config JSON`: the command line of an agent process
/// (the only place it is written; `formation agent` reads it back).
pub fn agent_command(exe: &Path, config: &AgentConfig) -> Command {
    let mut command = Command::new(exe);
    command
        .args(["agent", "--role", config.role.name(), "--id", &config.id])
        .args(["--config", &config.encode()]);
    command
}
