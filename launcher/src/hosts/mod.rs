//! Multi-host runs: each host's launcher joins the others over Zenoh
//! ([`control`]) and runs its own agents and gateway ([`per_host`]); without
//! `--host`, one command runs every host on this machine ([`local`]).

pub mod control;
pub mod local;
pub mod per_host;
