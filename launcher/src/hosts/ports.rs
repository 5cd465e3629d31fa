//! Loopback ports for the hosts of a run on this machine, and for the benches and
//! tests that start Zenoh endpoints of their own.
//!
//! A port is probed by binding it and released before its listener binds it again,
//! so it must be one the kernel never hands out meanwhile: ports taken with
//! `bind(:0)` come from the ephemeral range, from which every outgoing connection on
//! the machine also takes its source port, and a connection that happens to take it
//! in between holds it for as long as it lives (seen: a host's gateway refused five
//! times with "Address already in use" while another run's session held the port).
//! So the ports here are drawn at random from below the ephemeral range
//! (`/proc/sys/net/ipv4/ip_local_port_range`), where only an explicit bind can take
//! them, and each is probed free.

use anyhow::{Context, bail};
use formation_runtime::rng::SplitMix64;

/// The lowest port drawn from.
const LOWEST: u16 = 10_000;
/// Where the ephemeral range starts when the kernel does not say (Linux's default).
const EPHEMERAL_DEFAULT: u16 = 32_768;
/// Random draws before giving up (each a bind).
const TRIES: usize = 1_000;

/// The first port of the kernel's ephemeral range.
fn ephemeral_start() -> u16 {
    std::fs::read_to_string("/proc/sys/net/ipv4/ip_local_port_range")
        .ok()
        .and_then(|t| t.split_whitespace().next()?.parse().ok())
        .unwrap_or(EPHEMERAL_DEFAULT)
}

/// `n` distinct loopback ports nobody listens on now, outside the ephemeral range.
pub fn free_loopback_ports(n: usize) -> anyhow::Result<Vec<u16>> {
    free_ports_on("127.0.0.1", n)
}

/// `n` distinct ports of `address` nobody listens on now, outside the ephemeral range.
pub fn free_ports_on(address: &str, n: usize) -> anyhow::Result<Vec<u16>> {
    let top = ephemeral_start();
    if top <= LOWEST {
        bail!("the ephemeral port range starts at {top}: no port below it to use");
    }
    // An address that does not resolve or cannot be bound here fails once, not a
    // thousand times (a name is looked up at every bind).
    let ip = std::net::TcpListener::bind((address, 0))
        .and_then(|l| l.local_addr())
        .with_context(|| format!("cannot listen on {address}"))?
        .ip();
    let seed = u64::from(std::process::id()) << 32 ^ formation_runtime::transport::monotonic_ns();
    let mut rng = SplitMix64::new(seed);
    let span = usize::from(top - LOWEST);
    // Held until all are chosen: the same port is never drawn twice.
    let mut probes: Vec<std::net::TcpListener> = Vec::with_capacity(n);
    let mut tries = 0;
    while probes.len() < n {
        tries += 1;
        if tries > TRIES {
            bail!("no free port of {address} found in {LOWEST}..{top} after {TRIES} tries");
        }
        let port = LOWEST + rng.below(span) as u16;
        if let Ok(probe) = std::net::TcpListener::bind((ip, port)) {
            probes.push(probe);
        }
    }
    probes
        .iter()
        .map(|p| Ok(p.local_addr().context("a probe's address")?.port()))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ports_are_distinct_free_and_below_the_ephemeral_range() {
        let ports = free_loopback_ports(8).expect("ports");
        let top = ephemeral_start();
        let mut sorted = ports.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), 8, "{ports:?}");
        for p in ports {
            assert!((LOWEST..top).contains(&p), "{p} outside {LOWEST}..{top}");
            // Released: it can be listened on now.
            std::net::TcpListener::bind(("127.0.0.1", p)).expect("free");
        }
    }
}
