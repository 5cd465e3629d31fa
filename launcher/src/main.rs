//! `formation`: see `formation --help`. Exit codes: 0 passed, 1 tolerance not met,
//! 2 bad input or usage, 3 runtime failure.

use clap::Parser;
use formation_launcher::bench;
use formation_launcher::cli::{BenchCommand, Cli, Command};
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { 2 } else { 0 });
        }
    };
    let result = match &cli.command {
        Command::Bench(BenchCommand::Latency(args)) => bench::latency::run(args),
        Command::BenchPeer(args) => bench::latency::run_peer(args),
    };
    match result {
        Ok(code) => ExitCode::from(code as u8),
        Err(e) => {
            eprintln!("formation: {e:#}");
            ExitCode::from(3)
        }
    }
}
