//! `formation agent ...` (hidden): the entry point of every child process of a run.

use crate::exit::Exit;
use clap::{Args, ValueEnum};
use formation_agents::{AgentConfig, BadSample, Misbehave, Mode, Role};
use std::path::PathBuf;

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum RoleArg {
    Reference,
    Vehicle,
    Monitor,
    Gateway,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ModeArg {
    Deterministic,
    Realtime,
}

impl ModeArg {
    pub fn mode(self) -> Mode {
        match self {
            ModeArg::Deterministic => Mode::Deterministic,
            ModeArg::Realtime => Mode::Realtime,
        }
    }
}

#[derive(Debug, Args)]
pub struct AgentArgs {
    #[arg(long, value_enum)]
    pub role: RoleArg,
    #[arg(long)]
    pub id: String,
    #[arg(long)]
    pub run: String,
    #[arg(long)]
    pub scenario: PathBuf,
    /// The run plan of the scenario (what the launcher validated), read instead of
    /// parsing the scenario file.
    #[arg(long)]
    pub plan: Option<PathBuf>,
    #[arg(long, value_enum)]
    pub mode: ModeArg,
    #[arg(long, default_value_t = 1.0)]
    pub speed: f64,
    #[arg(long)]
    pub out: PathBuf,
    #[arg(long)]
    pub launcher_pid: u32,
    /// A restart: continue after the last state in the agent's journal.
    #[arg(long)]
    pub resume: bool,
    /// Reference, deterministic mode: publish only up to the launcher's `allow <step>`.
    #[arg(long)]
    pub gated: bool,
    /// Test only: publish one malformed sample, KIND@STEP with KIND one of
    /// nan, non-rigid, layout, backwards.
    #[arg(long, value_parser = parse_misbehave)]
    pub misbehave: Option<Misbehave>,
    /// Test only: sleep this long before connecting (a slow start-up).
    #[arg(long, default_value_t = 0)]
    pub startup_delay_ms: u64,
    /// Subscriber slots of each observer service this agent publishes (the launch's
    /// --observers; 0: no observer service).
    #[arg(long, default_value_t = 0)]
    pub observers: usize,
    /// Realtime reference and vehicles: run the loop under SCHED_FIFO at this priority.
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=99))]
    pub rt_priority: Option<u8>,
    /// Multi-host: this agent's host.
    #[arg(long)]
    pub host: Option<String>,
    /// Multi-host: the run's name on the network.
    #[arg(long)]
    pub net_run: Option<String>,
    /// Gateway: a Zenoh endpoint to connect to (repeatable).
    #[arg(long)]
    pub zenoh_connect: Vec<String>,
    /// Gateway: a Zenoh endpoint to listen on (repeatable).
    #[arg(long)]
    pub zenoh_listen: Vec<String>,
    /// Gateway: a Zenoh JSON5 configuration file.
    #[arg(long)]
    pub zenoh_config: Option<PathBuf>,
    /// Realtime, multi-host: HOST=NS, that host's CLOCK_REALTIME minus this one's.
    #[arg(long, value_parser = parse_offset)]
    pub clock_offset: Vec<(String, i64)>,
}

fn parse_offset(s: &str) -> Result<(String, i64), String> {
    let (host, ns) = s.split_once('=').ok_or("expected HOST=NS")?;
    let ns = ns.parse().map_err(|e| format!("offset {ns:?}: {e}"))?;
    Ok((host.to_string(), ns))
}

fn parse_misbehave(s: &str) -> Result<Misbehave, String> {
    let (kind, step) = s.split_once('@').ok_or("expected KIND@STEP")?;
    let kind = match kind {
        "nan" => BadSample::NonFinite,
        "non-rigid" => BadSample::NotRigid,
        "layout" => BadSample::WrongLayout,
        "backwards" => BadSample::Backwards,
        other => return Err(format!("unknown bad sample {other:?}")),
    };
    let step = step.parse().map_err(|e| format!("step {step:?}: {e}"))?;
    Ok(Misbehave { kind, step })
}

pub fn run(args: &AgentArgs) -> anyhow::Result<Exit> {
    let config = AgentConfig {
        role: match args.role {
            RoleArg::Reference => Role::Reference,
            RoleArg::Vehicle => Role::Vehicle,
            RoleArg::Monitor => Role::Monitor,
            RoleArg::Gateway => Role::Gateway,
        },
        id: args.id.clone(),
        run: args.run.clone(),
        scenario: args.scenario.clone(),
        plan: args.plan.clone(),
        mode: args.mode.mode(),
        speed: args.speed,
        out: args.out.clone(),
        launcher_pid: args.launcher_pid,
        resume: args.resume,
        misbehave: args.misbehave,
        gated: args.gated,
        startup_delay: std::time::Duration::from_millis(args.startup_delay_ms),
        observers: args.observers,
        net: args.host.as_ref().map(|host| formation_agents::NetConfig {
            host: host.clone(),
            run: args.net_run.clone().unwrap_or_default(),
            connect: args.zenoh_connect.clone(),
            listen: args.zenoh_listen.clone(),
            zenoh_config: args.zenoh_config.clone(),
            clock_offsets: args.clock_offset.clone(),
        }),
        rt_priority: args.rt_priority,
    };
    formation_agents::run(&config)
        .map_err(|e| anyhow::anyhow!("{} {}: {e}", config.role.name(), config.id))?;
    Ok(Exit::Passed)
}
