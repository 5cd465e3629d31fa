//! `formation-agent --role ROLE --id ID --config JSON`: the executable of a run's
//! reference, vehicles and monitor, which the launcher starts (never a user). It is
//! `formation agent` without the rest of `formation`: no gateway, no Zenoh, no
//! commands, so that each of a run's many processes maps, relocates and faults in a
//! fifth of the code (BENCHMARKS "Start-up"). Exit codes as `formation`'s: 0 passed,
//! 2 bad input or usage, 3 runtime failure.

#![warn(clippy::undocumented_unsafe_blocks)]

use formation_launcher::commands::agent::{self, AgentArgs};
use formation_launcher::exit::{self, Exit};
use formation_launcher::launch::spawn;
use std::io::Write as _;
use std::process::ExitCode;

/// The agent of a formation run (started by `formation launch`).
#[derive(Debug, clap::Parser)]
#[command(name = "formation-agent", version = spawn::BUILD_VERSION)]
struct Cli {
    #[command(flatten)]
    agent: AgentArgs,
}

fn main() -> ExitCode {
    // As `formation agent`: the default SIGPIPE (an agent whose launcher is gone
    // ends), and a run's files for this user only (inherited, set again).
    // SAFETY: restoring the default disposition of SIGPIPE before any thread exists.
    unsafe { libc::signal(libc::SIGPIPE, libc::SIG_DFL) };
    rustix::process::umask(rustix::fs::Mode::from_raw_mode(0o077));
    let cli = match exit::parse_args::<Cli>() {
        Ok(cli) => cli,
        Err(code) => return ExitCode::from(code),
    };
    let exit = match agent::run_local(&cli.agent) {
        Ok(exit) => exit,
        Err(e) => {
            let _ = writeln!(std::io::stderr(), "formation-agent: {}", exit::causes(&e));
            Exit::for_error(&e)
        }
    };
    ExitCode::from(exit as u8)
}
