//! `formation bench ...`: measurements, each beside its baseline in the same run.

pub mod latency;
pub mod sweep;
pub mod throughput;
pub mod tree;
