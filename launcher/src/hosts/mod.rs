//! Multi-host runs: each host's launcher joins the others over Zenoh
//! ([`control`]) and runs its own agents and gateway ([`per_host`]); without
//! `--host`, one command runs every host on this machine ([`local`]). What the
//! hosts tell one another besides the control plane's tokens: [`messages`].

pub mod control;
pub mod local;
pub mod messages;
pub mod per_host;
pub mod ports;
