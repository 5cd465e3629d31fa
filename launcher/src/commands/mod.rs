//! One file per subcommand of `formation`.

pub mod agent;
pub mod check;
pub mod launch;
pub mod simulate;
