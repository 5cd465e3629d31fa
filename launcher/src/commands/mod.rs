//! One file per subcommand of `formation`; [`bounds`]: the ranges of their numeric
//! flags.

pub mod agent;
pub mod bounds;
pub mod certs;
pub mod check;
pub mod clean;
pub mod export;
pub mod generate;
pub mod launch;
pub mod observe;
pub mod replay;
pub mod robot;
mod run_report;
pub mod simulate;
pub mod study;
