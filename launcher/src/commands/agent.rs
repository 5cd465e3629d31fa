//! `formation agent --role ROLE --id ID --config JSON` (hidden): the entry point of
//! every child process of a run. The configuration is one
//! [`AgentConfig`](formation_agents::AgentConfig), written by the launcher's spawn
//! (`AgentConfig::encode`); `--role` and `--id` repeat its role and id, so that `ps`
//! and readers of /proc can tell the agents apart, and must agree with it.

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

pub fn run(args: &AgentArgs) -> anyhow::Result<Exit> {
    let config = AgentConfig::decode(&args.config)?;
    if (config.role, config.id.as_str()) != (args.role, args.id.as_str()) {
        return Err(BadInput(format!(
            "--role {} --id {}: the configuration is of the {} {}",
            args.role, args.id, config.role, config.id
        ))
        .into());
    }
    formation_agents::run(&config)
        .map_err(|e| anyhow::anyhow!("{} {}: {e}", config.role.name(), config.id))?;
    Ok(Exit::Passed)
}
