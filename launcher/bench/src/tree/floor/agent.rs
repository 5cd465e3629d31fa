//! `formation bench-floor-agent` (hidden): one process of the CPU floor of `bench tree`.
//!
//! Per tick it does exactly one wake-up and one iceoryx2 publish, nothing else. The
//! root (the reference's place) sleeps until its tick (clock_nanosleep, as the
//! reference does) and publishes; every other process waits in the same epoll
//! [`Waiter`] the agents use for its parent's sample of the tick (the monitor's place
//! waits for the root's), drains it and publishes its own. The ports and their
//! limits are those of a realtime launch of the same scenario (`state/<id>`, the
//! realtime [`limits_of`]). Protocol with the bench on stdin/stdout: the process
//! says `ready` once its ports are connected, then reads `start <ns>`; it writes its
//! CPU record (`<out>/cpu/<id>.json`) at its exit, as the agents do, and, below the
//! root, the ages of the parent samples it took (`<out>/ages/<id>.json`: receive
//! minus send time, as a vehicle's input age).

use std::io::{BufRead, Write};
use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::{Context, anyhow, bail};
use clap::Args;
use formation_agents::Mode;
use formation_agents::cpu;
use formation_agents::pacing::sleep_until;
use formation_agents::protocol::{AgentLine, Order};
use formation_agents::topology::{agent_of, limits_of};
use formation_runtime::lie::Se2;
use formation_runtime::scenario::{self, MONITOR, Parent, Scenario};
use formation_runtime::transport::{
    Delivery, RunNamespace, ServiceLimits, StateMsg, StatePublisher, StateSubscriber, Waiter,
    monotonic_ns,
};

use crate::latency::Percentiles;
use formation_launcher::exit::Exit;

/// How long the ports may take to connect.
const HANDSHAKE_TIMEOUT: Duration = Duration::from_secs(60);
/// A process whose parent's sample has not come this many periods past the tick
/// publishes anyway (the floor must end even if a parent died).
const PATIENCE_PERIODS: f64 = 3.0;

#[derive(Debug, Args)]
pub struct FloorAgentArgs {
    /// Run id of the namespace the bench created.
    #[arg(long)]
    pub run: String,
    /// The scenario whose tree the floor has.
    #[arg(long)]
    pub scenario: PathBuf,
    /// `reference`, a vehicle id, or `monitor`.
    #[arg(long)]
    pub id: String,
    /// Where the CPU record goes (`<out>/cpu/<id>.json`).
    #[arg(long)]
    pub out: PathBuf,
    /// Wall-clock period of a tick.
    #[arg(long)]
    pub period_ns: u64,
    /// The bench's pid: this process dies with it.
    #[arg(long)]
    pub bench_pid: u32,
    /// Run the loop under SCHED_FIFO at this priority (as a launch's agents).
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=99))]
    pub rt_priority: Option<u8>,
}

/// This process's place in the tree.
struct Place {
    /// Its own service (the monitor's place publishes on `state/monitor`).
    service: String,
    limits: ServiceLimits,
    /// Subscribers it waits for before it says ready.
    subscribers: usize,
    /// The service it waits on (none for the root).
    parent: Option<(String, ServiceLimits)>,
    role: &'static str,
}

fn place(s: &Scenario<Se2>, id: &str) -> anyhow::Result<Place> {
    let realtime = |a: Parent| limits_of(s, a, Mode::Realtime);
    if id == MONITOR {
        let mut limits = ServiceLimits::for_fanout(0, false, Delivery::Latest);
        limits.max_batch = 1;
        return Ok(Place {
            service: MONITOR.into(),
            limits,
            subscribers: 0,
            parent: Some((
                s.parent_id(Parent::Reference).into(),
                realtime(Parent::Reference),
            )),
            role: "monitor",
        });
    }
    let agent = agent_of(s, id).ok_or_else(|| anyhow!("{id} is not in the scenario"))?;
    let children = s.children(agent).count();
    Ok(match agent {
        Parent::Reference => Place {
            service: id.into(),
            limits: realtime(agent),
            subscribers: children + 1,
            parent: None,
            role: "reference",
        },
        Parent::Vehicle(k) => {
            let p = s.vehicles[k].parent;
            Place {
                service: id.into(),
                limits: realtime(agent),
                subscribers: children,
                parent: Some((s.parent_id(p).into(), realtime(p))),
                role: "vehicle",
            }
        }
    })
}

pub fn run(args: &FloorAgentArgs) -> anyhow::Result<Exit> {
    formation_agents::lifecycle::die_with_launcher(args.bench_pid)?;
    let s = scenario::load(&args.scenario)?;
    let place = place(&s, &args.id)?;
    let ns = RunNamespace::new(&args.run)?;
    let node = ns.create_node(&args.id)?;
    let publisher = StatePublisher::create(&node, &place.service, &place.limits)?;
    let parent = match &place.parent {
        Some((name, limits)) => Some(StateSubscriber::open(&node, name, limits)?),
        None => None,
    };
    connect(&publisher, place.subscribers, parent.as_ref())?;
    let start_ns = ready_then_start()?;
    if let Some(p) = args.rt_priority {
        formation_agents::scheduling::enter_fifo(p)
            .with_context(|| format!("SCHED_FIFO at priority {p}"))?;
    }
    cpu::mark_start();
    let period = args.period_ns as f64;
    let tick = |step: u64| start_ns + (step as f64 * period) as u64;
    let last = s.steps_total;
    let msg = |step: u64| StateMsg::new(step, s.time(step), s.reference.pose, s.reference.twist);
    let mut ages = Vec::with_capacity(last as usize + 1);
    match &parent {
        None => {
            for step in 0..=last {
                sleep_until(tick(step));
                publisher.publish(&[msg(step)])?;
            }
        }
        Some(sub) => {
            let waiter = Waiter::new()?;
            let mut next = 0;
            while next <= last {
                let patience = tick(next) + (PATIENCE_PERIODS * period) as u64;
                let mut newest: Option<StateMsg> = None;
                waiter.wait_until(&[sub], patience)?;
                sub.drain(|m| {
                    if newest.is_none_or(|n| m.step > n.step) {
                        newest = Some(*m);
                    }
                })?;
                match newest {
                    Some(m) if m.step >= next => {
                        ages.push(monotonic_ns().saturating_sub(m.sent_ns));
                        publisher.publish(&[msg(m.step)])?;
                        next = m.step + 1;
                    }
                    _ if monotonic_ns() >= patience => {
                        publisher.publish(&[msg(next)])?;
                        next += 1;
                    }
                    _ => {}
                }
            }
        }
    }
    cpu::mark_loop_end();
    cpu::write_record(&args.out, &args.id, place.role)?;
    if parent.is_some() {
        write_ages(&args.out, &args.id, place.role, ages)?;
    }
    Ok(Exit::Passed)
}

/// The ages of the parent samples one floor process took.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct FloorAges {
    pub id: String,
    /// `vehicle`, or `monitor` (which waits on the reference's service).
    pub role: String,
    pub samples: usize,
    pub p50_ns: u64,
    pub p99_ns: u64,
    pub max_ns: u64,
}

fn ages_dir(out: &std::path::Path) -> PathBuf {
    out.join("ages")
}

fn write_ages(out: &std::path::Path, id: &str, role: &str, ages: Vec<u64>) -> anyhow::Result<()> {
    let p = Percentiles::of(ages);
    let record = FloorAges {
        id: id.to_string(),
        role: role.to_string(),
        samples: p.samples,
        p50_ns: p.p50,
        p99_ns: p.p99,
        max_ns: p.max,
    };
    let dir = ages_dir(out);
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let path = dir.join(format!("{id}.json"));
    std::fs::write(&path, serde_json::to_string(&record)?)
        .with_context(|| format!("writing {}", path.display()))
}

/// Every floor process's ages under `out`.
pub fn read_ages(out: &std::path::Path) -> anyhow::Result<Vec<FloorAges>> {
    let dir = ages_dir(out);
    let mut all = Vec::new();
    for entry in std::fs::read_dir(&dir).with_context(|| format!("reading {}", dir.display()))? {
        let path = entry?.path();
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("reading {}", path.display()))?;
        all.push(
            serde_json::from_str(&text)
                .with_context(|| format!("{} is not a floor ages record", path.display()))?,
        );
    }
    Ok(all)
}

/// Waits until the parent's service is connected and `subscribers` have connected to
/// the own one, napping 1 to 50 ms as the agents' handshake does.
fn connect(
    publisher: &StatePublisher<StateMsg>,
    subscribers: usize,
    parent: Option<&StateSubscriber<StateMsg>>,
) -> anyhow::Result<()> {
    let began = Instant::now();
    let mut nap = Duration::from_millis(1);
    loop {
        let connected = match parent {
            Some(sub) => sub.connect()?,
            None => true,
        };
        if connected && publisher.subscribers() >= subscribers {
            return Ok(());
        }
        if began.elapsed() > HANDSHAKE_TIMEOUT {
            bail!("floor ports not connected after {HANDSHAKE_TIMEOUT:?}");
        }
        std::thread::sleep(nap);
        nap = (nap * 3 / 2).min(Duration::from_millis(50));
    }
}

/// Says `ready` on stdout and reads `start <ns>` from stdin.
fn ready_then_start() -> anyhow::Result<u64> {
    let mut out = std::io::stdout().lock();
    writeln!(out, "{}", AgentLine::Ready).and_then(|()| out.flush())?;
    let mut line = String::new();
    std::io::stdin()
        .lock()
        .read_line(&mut line)
        .context("reading the start instant")?;
    match line.trim().parse::<Order<Se2>>() {
        Ok(Order::Start(ns)) => Ok(ns),
        _ => Err(anyhow!("expected `start <ns>`, got {line:?}")),
    }
}
