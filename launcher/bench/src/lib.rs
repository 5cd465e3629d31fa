//! `formation bench ...`: measurements, each beside its baseline in the same run. The
//! `formation` command dispatches `formation bench` here; the benchmarks start the
//! runtime through the launcher's library (`formation_launcher`) and the agents'.

#![warn(clippy::undocumented_unsafe_blocks)]

pub mod latency;
pub mod sweep;
pub mod throughput;
pub mod tree;
