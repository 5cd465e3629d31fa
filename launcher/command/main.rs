//! `formation`: see `formation --help`. Exit codes: 0 passed, 1 tolerance not met,
//! 2 bad input or usage, 3 runtime failure.

#![warn(clippy::undocumented_unsafe_blocks)]

mod cli;

use cli::{BenchCommand, Cli, Command};
use formation_bench as bench;
use formation_launcher::commands;
use formation_launcher::exit::{self, Exit};
use std::io::Write as _;
use std::process::ExitCode;

fn main() -> ExitCode {
    // Commands that only print end quietly, like other Unix tools, when the reader of
    // their output goes away (`formation simulate ... | head`). Commands that talk to
    // child processes keep SIGPIPE ignored: a write to a dead agent's pipe must be an
    // error to handle, not the supervisor's death.
    let supervises = std::env::args()
        .nth(1)
        .is_some_and(|c| c == "launch" || c == "bench" || c == "bench-peer");
    if !supervises {
        // SAFETY: restoring the default disposition of SIGPIPE before any thread exists.
        unsafe { libc::signal(libc::SIGPIPE, libc::SIG_DFL) };
    }
    // Zenoh's runtimes, sized once per process (the agents inherit it), unless the
    // user sized them.
    let zenoh_runtime = formation_agents::gateway::session::RUNTIME_ENV;
    if std::env::var_os(zenoh_runtime).is_none() {
        // SAFETY: no other thread exists yet, so nothing reads the environment meanwhile.
        unsafe {
            std::env::set_var(
                zenoh_runtime,
                formation_agents::gateway::session::RUNTIME_DEFAULT,
            )
        };
    }
    // Everything a run creates (shared memory, iceoryx2's files, journals, outputs)
    // is for this user only; the agents inherit the mask.
    rustix::process::umask(rustix::fs::Mode::from_raw_mode(0o077));
    let cli = match exit::parse_args::<Cli>() {
        Ok(cli) => cli,
        Err(code) => return ExitCode::from(code),
    };
    let result = match &cli.command {
        Command::Check(args) => commands::check::run(args),
        Command::Simulate(args) => commands::simulate::run(args),
        Command::Study(args) => commands::study::run(args),
        Command::Launch(args) => commands::launch::run(args),
        Command::Robot(args) => commands::robot::run(args),
        Command::Agent(args) => commands::agent::run(args),
        Command::Observe(args) => commands::observe::run(args),
        Command::Clean(args) => commands::clean::run(args),
        Command::Top(args) => formation_launcher::top::run(args),
        Command::Generate(args) => commands::generate::run(args),
        Command::Certs(args) => commands::certs::run(args),
        Command::Export(args) => commands::export::run(args),
        Command::Replay(args) => commands::replay::run(args),
        Command::Bench(BenchCommand::Latency(args)) => bench::latency::run(args),
        Command::Bench(BenchCommand::Throughput(args)) => bench::throughput::run(args),
        Command::Bench(BenchCommand::Tree(args)) => bench::tree::run(args),
        Command::Bench(BenchCommand::Plant(args)) => bench::plant::run(args),
        Command::Bench(BenchCommand::Robots(args)) => bench::robots::run(args),
        Command::Bench(BenchCommand::Outputs(args)) => bench::outputs::run(args),
        Command::Bench(BenchCommand::Sweep(args)) => bench::sweep::run(args),
        Command::BenchPeer(args) => bench::latency::run_peer(args),
        Command::BenchFloorAgent(args) => bench::tree::floor::agent::run(args),
    };
    let exit = match result {
        Ok(exit) => exit,
        Err(e) => {
            // Not eprintln!, which panics when stderr is gone (a hung-up terminal):
            // the exit code still says what happened.
            let _ = writeln!(std::io::stderr(), "formation: {}", exit::causes(&e));
            Exit::for_error(&e)
        }
    };
    ExitCode::from(exit as u8)
}
