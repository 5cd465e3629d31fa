//! One file per subcommand of `formation`.

pub mod agent;
pub mod check;
pub mod clean;
pub mod export;
pub mod generate;
pub mod launch;
pub mod observe;
pub mod replay;
mod run_report;
pub mod simulate;
