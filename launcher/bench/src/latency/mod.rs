//! `formation bench latency`: one-way latency of the state message between two processes.
//!
//! Ping-pong between this process and a peer spawned as `formation bench-peer ...`;
//! one-way = RTT / 2. Each row is one transport with one wait strategy, each in its own
//! [`RunNamespace`](formation_runtime::transport::RunNamespace), wiped afterwards.

pub mod cpu;
mod floor;
mod formation;
mod formation_zenoh;
mod gateway_floor;
mod peer;
mod raw_iceoryx2;
mod stats;
mod table;
mod uds;
mod zenoh_raw;

use std::path::PathBuf;
use std::time::Duration;

use anyhow::Context;
use clap::{Args, ValueEnum};
use formation_runtime::transport::{RunNamespace, StateMsg, StateMsg3};

pub use cpu::ProcessCpu;
use formation_launcher::exit::{BadInput, Exit};
pub use stats::Percentiles;

/// Round trips per row by default, and with `--quick`.
pub const DEFAULT_SAMPLES: usize = 20_000;
pub const QUICK_SAMPLES: usize = 2_000;

#[derive(Debug, Args)]
pub struct LatencyArgs {
    /// Measured round trips per row (after warm-up) [default: 20000, 2000 with --quick].
    #[arg(long)]
    pub samples: Option<usize>,
    /// Also write the rows as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Short run: 2000 round trips per row, 200 warm-up.
    #[arg(long)]
    pub quick: bool,
    /// Spin budget of the spin-then-block strategy, in microseconds.
    #[arg(long, default_value_t = 20)]
    pub spin_us: u64,
}

/// Hidden peer process of the latency benchmark: echoes `count` messages.
#[derive(Debug, Args)]
pub struct PeerArgs {
    #[arg(long, value_enum)]
    pub transport: Transport,
    #[arg(long, value_enum)]
    pub wait: Wait,
    /// Run id of the namespace the parent created.
    #[arg(long)]
    pub run: String,
    /// Round trips to serve (warm-up included).
    #[arg(long)]
    pub count: usize,
    #[arg(long, default_value_t = 20)]
    pub spin_us: u64,
    /// gateway-floor: this peer is a host's relay (its specification is in the
    /// namespace's root folder), not an end.
    #[arg(long)]
    pub relay: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Transport {
    /// This project's StatePublisher / StateSubscriber / Waiter (SE(2) samples).
    Formation,
    /// The same with SE(3) samples (152 bytes against 104).
    #[value(name = "formation-se3")]
    FormationSe3,
    /// iceoryx2 publisher/subscriber (+ notifier/listener/WaitSet) without the wrapper.
    #[value(name = "iceoryx2-raw")]
    Iceoryx2Raw,
    /// A Unix domain stream socket.
    Uds,
    /// One atomic in a shared mmap: the cost of moving a cache line between cores.
    #[value(name = "shm-floor")]
    ShmFloor,
    /// Two plain Zenoh peers over loopback TCP: the baseline of a cross-host hop.
    #[value(name = "zenoh-raw")]
    ZenohRaw,
    /// Across two hosts on this machine: iceoryx2, the real gateway agents and Zenoh.
    #[value(name = "formation-zenoh")]
    FormationZenoh,
    /// formation-zenoh's path with each gateway a relay that only moves the bytes:
    /// what the machine and the dependencies cost for that path.
    #[value(name = "gateway-floor")]
    GatewayFloor,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Wait {
    /// Poll without sleeping (one core per process).
    Busy,
    /// Block on the event (WaitSet / epoll) after every message.
    Event,
    /// Poll for `spin_us`, then block on the event.
    SpinThenBlock,
    /// Blocking read on a socket.
    Blocking,
}

impl Transport {
    pub fn label(self) -> &'static str {
        match self {
            Transport::Formation => "formation",
            Transport::FormationSe3 => "formation-se3",
            Transport::Iceoryx2Raw => "iceoryx2-raw",
            Transport::Uds => "uds",
            Transport::ShmFloor => "shm-floor",
            Transport::ZenohRaw => "zenoh-raw",
            Transport::FormationZenoh => "formation-zenoh",
            Transport::GatewayFloor => "gateway-floor",
        }
    }
}

impl Wait {
    pub fn label(self) -> &'static str {
        match self {
            Wait::Busy => "busy",
            Wait::Event => "event",
            Wait::SpinThenBlock => "spin-then-block",
            Wait::Blocking => "blocking",
        }
    }
}

/// One measured row.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Row {
    pub transport: &'static str,
    pub wait: &'static str,
    pub samples: usize,
    pub p50_ns: u64,
    pub p90_ns: u64,
    pub p99_ns: u64,
    pub p999_ns: u64,
    pub max_ns: u64,
    /// Mean one-way latency (the CPU per round trip compares with twice this).
    pub mean_ns: u64,
    /// CPU per round trip of each process of the row (zenoh-raw, formation-zenoh).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub cpu: Vec<ProcessCpu>,
    /// formation and formation-se3: bytes of one state sample.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sample_bytes: Option<usize>,
    /// formation-zenoh: its p50 against the bound of the same run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cross_host: Option<CrossHost>,
}

/// The cross-host row against its bound: zenoh-raw p50 + 2 x the local event hop
/// (the `formation event` row: this project's iceoryx2 event path, which the gateways
/// use on both hosts), all from the same run.
#[derive(Debug, Clone, serde::Serialize)]
pub struct CrossHost {
    pub p50_ns: u64,
    pub zenoh_raw_p50_ns: u64,
    /// `formation event` p50.
    pub event_hop_p50_ns: u64,
    /// `iceoryx2-raw event` p50, for reference.
    pub iceoryx2_raw_event_p50_ns: u64,
    /// zenoh_raw_p50_ns + 2 * event_hop_p50_ns.
    pub bound_p50_ns: u64,
    /// `gateway-floor` p50: the same path through relays that only move the bytes.
    pub gateway_floor_p50_ns: Option<u64>,
    pub met: bool,
    /// p50_ns - zenoh_raw_p50_ns.
    pub over_zenoh_raw_ns: i64,
    /// over_zenoh_raw_ns / event_hop_p50_ns (the bound allows 2).
    pub over_zenoh_raw_in_event_hops: f64,
}

impl CrossHost {
    /// From the rows of one run, if it has the three rows.
    pub fn of(rows: &[Row]) -> Option<CrossHost> {
        let p50 = |t: &str, w: &str| {
            rows.iter()
                .find(|r| r.transport == t && r.wait == w)
                .map(|r| r.p50_ns)
        };
        let p50_ns = p50("formation-zenoh", "event")?;
        let zenoh = p50("zenoh-raw", "blocking")?;
        let event = p50("formation", "event")?;
        let bound = zenoh + 2 * event;
        let over = p50_ns as i64 - zenoh as i64;
        Some(CrossHost {
            p50_ns,
            zenoh_raw_p50_ns: zenoh,
            event_hop_p50_ns: event,
            iceoryx2_raw_event_p50_ns: p50("iceoryx2-raw", "event").unwrap_or(0),
            bound_p50_ns: bound,
            gateway_floor_p50_ns: p50("gateway-floor", "event"),
            met: p50_ns <= bound,
            over_zenoh_raw_ns: over,
            over_zenoh_raw_in_event_hops: over as f64 / event.max(1) as f64,
        })
    }
}

/// What one row's ping-pong gives.
pub struct Measured {
    pub one_way: Vec<u64>,
    pub cpu: Vec<ProcessCpu>,
}

impl From<Vec<u64>> for Measured {
    fn from(one_way: Vec<u64>) -> Measured {
        Measured {
            one_way,
            cpu: Vec::new(),
        }
    }
}

/// Every row of the benchmark, in table order.
pub const ROWS: &[(Transport, Wait)] = &[
    (Transport::ShmFloor, Wait::Busy),
    (Transport::Iceoryx2Raw, Wait::Busy),
    (Transport::Formation, Wait::Busy),
    (Transport::FormationSe3, Wait::Busy),
    (Transport::Iceoryx2Raw, Wait::Event),
    (Transport::Formation, Wait::Event),
    (Transport::FormationSe3, Wait::Event),
    (Transport::Iceoryx2Raw, Wait::SpinThenBlock),
    (Transport::Formation, Wait::SpinThenBlock),
    (Transport::Uds, Wait::Busy),
    (Transport::Uds, Wait::Blocking),
    (Transport::ZenohRaw, Wait::Blocking),
    (Transport::FormationZenoh, Wait::Event),
    (Transport::GatewayFloor, Wait::Event),
];

/// Parameters of one ping-pong, shared by both ends.
#[derive(Debug, Clone, Copy)]
pub struct Plan {
    pub warmup: usize,
    pub samples: usize,
    pub spin: Duration,
}

impl Plan {
    pub fn count(&self) -> usize {
        self.warmup + self.samples
    }
}

/// Longest a round trip may take before the row fails (a dead or stuck peer).
pub const ROUND_TRIP_TIMEOUT: Duration = Duration::from_secs(10);

pub fn run(args: &LatencyArgs) -> anyhow::Result<Exit> {
    let samples = args.samples.unwrap_or(if args.quick {
        QUICK_SAMPLES
    } else {
        DEFAULT_SAMPLES
    });
    if samples == 0 {
        return Err(BadInput("--samples must be at least 1".into()).into());
    }
    let warmup = if args.quick {
        200
    } else {
        (samples / 10).clamp(200, 10_000)
    };
    let plan = Plan {
        warmup,
        samples,
        spin: Duration::from_micros(args.spin_us),
    };
    let mut rows = Vec::with_capacity(ROWS.len());
    for (i, &(transport, wait)) in ROWS.iter().enumerate() {
        eprintln!(
            "bench latency [{}/{}] {}/{}: {} warm-up + {} round trips ...",
            i + 1,
            ROWS.len(),
            transport.label(),
            wait.label(),
            plan.warmup,
            plan.samples
        );
        let measured = measure(transport, wait, &plan)
            .with_context(|| format!("{}/{}", transport.label(), wait.label()))?;
        let mean_ns = measured.one_way.iter().sum::<u64>() / measured.one_way.len().max(1) as u64;
        let p = Percentiles::of(measured.one_way);
        eprintln!(
            "bench latency [{}/{}] {}/{}: p50 {} ns, p99 {} ns, max {} ns",
            i + 1,
            ROWS.len(),
            transport.label(),
            wait.label(),
            p.p50,
            p.p99,
            p.max
        );
        rows.push(Row {
            transport: transport.label(),
            wait: wait.label(),
            samples: p.samples,
            p50_ns: p.p50,
            p90_ns: p.p90,
            p99_ns: p.p99,
            p999_ns: p.p999,
            max_ns: p.max,
            mean_ns,
            cpu: measured.cpu,
            sample_bytes: match transport {
                Transport::Formation => Some(std::mem::size_of::<StateMsg>()),
                Transport::FormationSe3 => Some(std::mem::size_of::<StateMsg3>()),
                _ => None,
            },
            cross_host: None,
        });
    }
    let cross_host = CrossHost::of(&rows);
    if let Some(row) = rows.iter_mut().find(|r| r.transport == "formation-zenoh") {
        row.cross_host = cross_host;
    }
    print!("{}", table::render(&rows));
    if let Some(path) = &args.json {
        let text = serde_json::to_string_pretty(&rows)?;
        std::fs::write(path, text + "\n").with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(Exit::Passed)
}

/// One row: a fresh namespace, the peer process, the ping-pong; wiped in every case.
fn measure(transport: Transport, wait: Wait, plan: &Plan) -> anyhow::Result<Measured> {
    let ns = RunNamespace::fresh();
    // Claimed and owner-only like a launch's namespace, so that `clean` knows it lives
    // and no other user can open its shared memory.
    let claim = ns.claim()?;
    if let Err(e) = ns.secure_shared_memory() {
        let _ = ns.wipe();
        ns.release(claim);
        return Err(e.into());
    }
    let result = match transport {
        Transport::Formation => {
            formation::ping::<StateMsg>(&ns, transport, wait, plan).map(Measured::from)
        }
        Transport::FormationSe3 => {
            formation::ping::<StateMsg3>(&ns, transport, wait, plan).map(Measured::from)
        }
        Transport::Iceoryx2Raw => raw_iceoryx2::ping(&ns, wait, plan).map(Measured::from),
        Transport::Uds => uds::ping(&ns, wait, plan).map(Measured::from),
        Transport::ShmFloor => floor::ping(&ns, wait, plan).map(Measured::from),
        Transport::ZenohRaw => zenoh_raw::ping(&ns, wait, plan),
        Transport::FormationZenoh => formation_zenoh::ping(&ns, wait, plan),
        Transport::GatewayFloor => gateway_floor::ping(&ns, wait, plan),
    };
    // The peer is gone here (exited or killed by its guard): clean up after it.
    let cleanup = ns
        .remove_dead_nodes()
        .and_then(|_| ns.wipe())
        .with_context(|| format!("cleaning up run {}", ns.id()));
    ns.release(claim);
    let measured = result?;
    cleanup?;
    Ok(measured)
}

pub fn run_peer(args: &PeerArgs) -> anyhow::Result<Exit> {
    let ns = RunNamespace::new(&args.run)?;
    let plan = Plan {
        warmup: 0,
        samples: args.count,
        spin: Duration::from_micros(args.spin_us),
    };
    match args.transport {
        Transport::Formation => formation::pong::<StateMsg>(&ns, args.wait, &plan)?,
        Transport::FormationSe3 => formation::pong::<StateMsg3>(&ns, args.wait, &plan)?,
        Transport::Iceoryx2Raw => raw_iceoryx2::pong(&ns, args.wait, &plan)?,
        Transport::Uds => uds::pong(&ns, args.wait, &plan)?,
        Transport::ShmFloor => floor::pong(&ns, args.wait, &plan)?,
        Transport::ZenohRaw => zenoh_raw::pong(&ns, args.wait, &plan)?,
        Transport::FormationZenoh => formation_zenoh::pong(&ns, args.wait, &plan)?,
        Transport::GatewayFloor if args.relay => gateway_floor::relay(&ns)?,
        Transport::GatewayFloor => {
            anyhow::bail!("the peers of gateway-floor are relays (--relay) and formation-zenoh's")
        }
    }
    Ok(Exit::Passed)
}
