//! Where the agent processes are spawned: `formation-agent --role R --id ID --config
//! JSON` from beside this binary (a gateway: `formation agent ...` re-executed from
//! this binary; [`AgentExe`]), the JSON the agent's one configuration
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
    exe: &AgentExe,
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
    let mut child = exe
        .command(&config)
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

/// The name of the executable of the local roles, beside `formation`.
pub const LOCAL_AGENT: &str = "formation-agent";

/// The version `formation` and `formation-agent` print, with the identity of the
/// build (`launcher/build.rs`): the launcher starts its agents from a
/// `formation-agent` of its own build only.
pub const BUILD_VERSION: &str = concat!(
    env!("CARGO_PKG_VERSION"),
    " (build ",
    env!("FORMATION_BUILD_ID"),
    ")"
);

/// The executables a run's agents are started from: `formation-agent` for the
/// reference, the vehicles and the monitor (a fifth of the code of `formation` to load
/// in each process), `formation agent` for a gateway, and for every role where no
/// `formation-agent` of this build is beside `formation` (a `formation` copied alone,
/// or rebuilt alone by `cargo run`).
#[derive(Debug, Clone)]
pub struct AgentExe {
    formation: PathBuf,
    local: Option<PathBuf>,
}

impl AgentExe {
    /// The executables beside this process's own.
    pub fn current() -> anyhow::Result<AgentExe> {
        let formation = std::env::current_exe().context("cannot find the formation executable")?;
        Ok(AgentExe::beside(formation))
    }

    /// `formation` at this path, and `formation-agent` if one of this build is beside
    /// it (asked with `--version`; one that is not is named on stderr, once).
    pub fn beside(formation: PathBuf) -> AgentExe {
        let candidate = formation.with_file_name(LOCAL_AGENT);
        let local = match same_build(&candidate) {
            Build::Same => Some(candidate),
            Build::Missing => None,
            Build::Other(said) => {
                eprintln!(
                    "formation: {} is not of this build ({said:?}, this is {BUILD_VERSION}); \
                     the agents run as `formation agent` (`cargo build --release` builds both)",
                    candidate.display()
                );
                None
            }
        };
        AgentExe { formation, local }
    }

    /// The executable that an agent of `role` runs from, and the arguments before
    /// its own.
    fn program(&self, role: Role) -> (&Path, Option<&'static str>) {
        match (&self.local, role) {
            (Some(local), Role::Reference | Role::Vehicle | Role::Monitor) => (local, None),
            _ => (&self.formation, Some("agent")),
        }
    }

    /// `formation-agent --role R --id ID --config JSON` (or `formation agent ...`):
    /// the command line of an agent process (the only place it is written;
    /// `commands::agent` reads it back).
    pub fn command(&self, config: &AgentConfig) -> Command {
        let (program, subcommand) = self.program(config.role);
        let mut command = Command::new(program);
        command
            .args(subcommand)
            .args(["--role", config.role.name(), "--id", &config.id])
            .args(["--config", &config.encode()]);
        command
    }
}

/// Whether an executable is a `formation-agent` of this build.
enum Build {
    Same,
    Missing,
    /// Another build, or not a `formation-agent`: what it said.
    Other(String),
}

fn same_build(exe: &Path) -> Build {
    if !exe.is_file() {
        return Build::Missing;
    }
    // A file just written may still be open for writing in a child that another
    // thread forked meanwhile (ETXTBSY until that child execs): asked again.
    let mut tries = 0;
    let said = loop {
        match Command::new(exe)
            .arg("--version")
            .stdin(Stdio::null())
            .stderr(Stdio::null())
            .output()
        {
            Ok(out) => break String::from_utf8_lossy(&out.stdout).trim().to_string(),
            Err(e) if e.raw_os_error() == Some(libc::ETXTBSY) && tries < 50 => {
                tries += 1;
                std::thread::sleep(Duration::from_millis(10));
            }
            Err(e) => return Build::Other(e.to_string()),
        }
    };
    if said == format!("{LOCAL_AGENT} {BUILD_VERSION}") {
        Build::Same
    } else {
        Build::Other(said)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(c: &Command) -> Vec<String> {
        std::iter::once(c.get_program())
            .chain(c.get_args())
            .map(|a| a.to_string_lossy().into_owned())
            .collect()
    }

    #[test]
    fn local_roles_run_from_formation_agent_and_a_gateway_from_formation() {
        let dir = tempfile::tempdir().unwrap();
        let formation = dir.path().join("formation");
        let local = dir.path().join(LOCAL_AGENT);
        let exe = AgentExe {
            formation: formation.clone(),
            local: Some(local.clone()),
        };
        let config = |role| {
            AgentConfig::new(
                role,
                "x",
                "run",
                Path::new("s.toml"),
                Mode::Deterministic,
                dir.path(),
            )
        };
        for role in [Role::Reference, Role::Vehicle, Role::Monitor] {
            let a = args(&exe.command(&config(role)));
            assert_eq!(a[0], local.to_string_lossy(), "{role}");
            assert_eq!(&a[1..5], ["--role", role.name(), "--id", "x"], "{role}");
        }
        let a = args(&exe.command(&config(Role::Gateway)));
        assert_eq!(a[0], formation.to_string_lossy());
        assert_eq!(&a[1..6], ["agent", "--role", "gateway", "--id", "x"]);
    }

    /// A `formation-agent` beside it that is not of this build (here: one that says
    /// another version) is not started.
    #[test]
    fn a_formation_agent_of_another_build_is_not_used() {
        use std::os::unix::fs::PermissionsExt as _;
        let dir = tempfile::tempdir().unwrap();
        let formation = dir.path().join("formation");
        let local = dir.path().join(LOCAL_AGENT);
        std::fs::write(&formation, b"").unwrap();
        std::fs::write(
            &local,
            "#!/bin/sh\necho 'formation-agent 0.0.1 (build 1)'\n",
        )
        .unwrap();
        std::fs::set_permissions(&local, std::fs::Permissions::from_mode(0o700)).unwrap();
        let exe = AgentExe::beside(formation.clone());
        assert_eq!(exe.local, None);
        std::fs::write(
            &local,
            format!("#!/bin/sh\necho '{LOCAL_AGENT} {BUILD_VERSION}'\n"),
        )
        .unwrap();
        let exe = AgentExe::beside(formation.clone());
        assert_eq!(exe.local, Some(local));
    }

    #[test]
    fn without_formation_agent_beside_it_every_role_runs_from_formation() {
        let dir = tempfile::tempdir().unwrap();
        let formation = dir.path().join("formation");
        std::fs::write(&formation, b"").unwrap();
        let exe = AgentExe::beside(formation.clone());
        let config = AgentConfig::new(
            Role::Vehicle,
            "v1",
            "run",
            Path::new("s.toml"),
            Mode::Deterministic,
            dir.path(),
        );
        let a = args(&exe.command(&config));
        assert_eq!(a[0], formation.to_string_lossy());
        assert_eq!(&a[1..6], ["agent", "--role", "vehicle", "--id", "v1"]);
    }
}
