//! `formation bench ...`: measurements, each beside its baseline in the same run. The
//! `formation` command dispatches `formation bench` here; the benchmarks start the
//! runtime through the launcher's library (`formation_launcher`) and the agents'.

#![warn(clippy::undocumented_unsafe_blocks)]

pub mod latency;
pub mod outputs;
pub mod plant;
pub mod robots;
pub mod sweep;
pub mod throughput;
pub mod tree;

/// How many vehicles each host of a split tree has, as the tables print it:
/// `h0 16, h1 16`.
pub fn per_host(vehicles_per_host: &[usize]) -> String {
    let hosts: Vec<String> = vehicles_per_host
        .iter()
        .enumerate()
        .map(|(i, n)| format!("h{i} {n}"))
        .collect();
    hosts.join(", ")
}
