//! Command-line interface of `formation` (clap).

use clap::{Parser, Subcommand};

/// Finite-time formation tracking on SE(2).
///
/// Exit codes: 0 passed, 1 a terminal error exceeds the tolerance, 2 bad input or
/// usage, 3 runtime failure.
#[derive(Debug, Parser)]
#[command(name = "formation", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Measure the runtime against its baselines.
    #[command(subcommand)]
    Bench(BenchCommand),
    /// Internal: a peer process of `bench latency`.
    #[command(hide = true)]
    BenchPeer(crate::bench::latency::PeerArgs),
}

#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// One-way latency of the state message between two processes, with baselines.
    Latency(crate::bench::latency::LatencyArgs),
}
