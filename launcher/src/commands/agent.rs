//! `formation agent --role ROLE --id ID --config JSON` (hidden) and the
//! `formation-agent` executable with the same arguments: the entry point of every
//! child process of a run. The configuration is one
//! [`AgentConfig`](formation_agents::AgentConfig), written by the launcher's spawn
//! (`AgentConfig::encode`); `--role` and `--id` repeat its role and id, so that `ps`
//! and readers of /proc can tell the agents apart, and must agree with it.
//!
//! `formation-agent` runs the local roles (reference, vehicles, monitor) and leaves
//! the gateway and Zenoh out of its code; `formation agent` runs every role. Which one
//! the launcher starts: [`AgentExe`](crate::launch::spawn::AgentExe).

use crate::exit::{BadInput, Exit};
use clap::Args;
use formation_agents::{AgentConfig, Role};

#[derive(Debug, Args)]
pub struct AgentArgs {
    /// The agent's role (as in its configuration).
    #[arg(long)]
    pub role: Role,
    /// The agent's id (as in its configuration).
    #[arg(long)]
    pub id: String,
    /// The agent's configuration, as the launcher encoded it.
    #[arg(long, value_name = "JSON")]
    pub config: String,
}

/// `formation agent`: an agent of any role.
pub fn run(args: &AgentArgs) -> anyhow::Result<Exit> {
    let config = config_of(args)?;
    formation_agents::run(&config)
        .map_err(|e| anyhow::anyhow!("{} {}: {e}", config.role.name(), config.id))?;
    Ok(Exit::Passed)
}

/// `formation-agent`: an agent of a local role (a gateway's configuration is bad
/// input here).
pub fn run_local(args: &AgentArgs) -> anyhow::Result<Exit> {
    let config = config_of(args)?;
    if config.role == Role::Gateway {
        return Err(BadInput(format!(
            "--role {}: formation-agent runs the reference, the vehicles and the monitor; a gateway runs as `formation agent`",
            config.role
        ))
        .into());
    }
    formation_agents::run_local(&config)
        .map_err(|e| anyhow::anyhow!("{} {}: {e}", config.role.name(), config.id))?;
    Ok(Exit::Passed)
}

/// The configuration of `--config`, checked against `--role` and `--id`.
fn config_of(args: &AgentArgs) -> anyhow::Result<AgentConfig> {
    let config = AgentConfig::decode(&args.config)?;
    if (config.role, config.id.as_str()) != (args.role, args.id.as_str()) {
        return Err(BadInput(format!(
            "--role {} --id {}: the configuration is of the {} {}",
            args.role, args.id, config.role, config.id
        ))
        .into());
    }
    Ok(config)
}
