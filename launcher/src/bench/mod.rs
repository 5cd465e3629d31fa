//! `formation bench ...`: measurements, each beside its baseline in the same run.

pub mod latency;
