//! `formation-zenoh`: the state message from one host to another and back through the
//! real gateway agents, on this machine.
//!
//! Two hosts, `h0` and `h1`, each with its own iceoryx2 namespace, and a scenario
//! whose one edge crosses both ways ([`SCENARIO`]: the reference on h0, v1 on h1, the
//! monitor on h0). Each host runs its gateway as a launch does, `formation agent
//! --role gateway` (realtime mode, Zenoh over loopback TCP: h1's gateway connects to
//! h0's), told `start` and `finish` on its control pipe by this process. This process
//! plays the reference on h0 (it publishes `state/reference` and subscribes to h0's
//! copy of `state/v1`, where the monitor would); the peer plays v1 on h1 (it
//! subscribes to h1's copy of `state/reference` and echoes each state on `state/v1`).
//! One way is therefore iceoryx2, gateway, Zenoh, gateway, iceoryx2, the path of a
//! cross-host edge of a run; both ends use this project's publisher, subscriber and
//! waiter as the `formation` rows do.
//!
//! Realtime gateways forward only states newer than the last one, so every message
//! carries a new step; the first few are probes, sent until one comes back (Zenoh's
//! routes may still be settling), and a message of the run's last step ends the peer.

use std::io::{BufRead, BufReader, Write};
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use anyhow::{Context, bail};
use formation_agents::gateway::security::Security;
use formation_agents::protocol::{AgentLine, Order};
use formation_agents::topology::limits_of;
use formation_agents::{AgentConfig, Mode, NetConfig, Role};
use formation_runtime::lie::{Se2, Twist};
use formation_runtime::scenario::{self, Parent, Scenario};
use formation_runtime::transport::{
    RunNamespace, StateMsg, StatePublisher, StateSubscriber, Waiter, monotonic_ns,
};
use rustix::process::{Pid, Signal, kill_process};

use super::cpu::{ProcessCpu, read_peer, write_peer};
use super::formation::recv;
use super::peer::{Peer, wait_ready};
use super::{Measured, Plan, ROUND_TRIP_TIMEOUT, Transport, Wait};
use crate::throughput::launch::tail;
use crate::throughput::tempdir;
use formation_agents::cpu::{Usage, read_records};
use formation_launcher::hosts::ports::free_loopback_ports;
use formation_launcher::launch::spawn::AgentExe;

/// The two-host scenario the gateways carry: reference -> v1 crosses from h0 to h1,
/// v1 -> monitor from h1 to h0.
pub const SCENARIO: &str = r#"# The two-host path of `formation bench latency` (row formation-zenoh).
name = "bench-latency-two-hosts"
t0 = 0.0
tf = 5.0
t_end = 2000.0
dt = 0.01

[law]
kind = "switching"

[reference]
pose = { x = 0.0, y = 0.0, theta = 0.0 }
twist = { vx = 1.0, vy = 0.0, omega = 0.0 }
host = "h0"

[[vehicles]]
id = "v1"
parent = "reference"
pose = { x = 0.0, y = -1.0, theta = 0.0 }
desired = { x = 0.0, y = -1.0, theta = 0.0 }
host = "h1"

[monitor]
host = "h0"
"#;

pub(super) const SETUP_TIMEOUT: Duration = Duration::from_secs(30);
/// How long a probe waits for its echo before the next one is sent.
const PROBE_WAIT: Duration = Duration::from_millis(50);

pub(super) fn parsed() -> anyhow::Result<Scenario<Se2>> {
    scenario::parse(SCENARIO, Path::new("bench-latency-two-hosts.toml"))
        .context("the two-host scenario of the latency bench does not validate")
}

/// The state of `step`, at its step's time (`t0 + step dt` with t0 = 0, dt = 0.01):
/// every message is a state of the run, which a gateway checks
/// (`formation_agents::admission`); the scenario's 200,000 steps outlast any
/// measurement.
fn message(step: u64) -> StateMsg {
    StateMsg::new(step, step as f64 * 0.01, Se2::IDENTITY, Twist::ZERO)
}

/// The last message of a measurement, the next step's, marked by its pose (x = 1):
/// the pong and the relay stop on it.
fn last_message(step: u64) -> StateMsg {
    StateMsg::new(
        step,
        step as f64 * 0.01,
        Se2::new(1.0, 0.0, 0.0),
        Twist::ZERO,
    )
}

/// Whether `m` ends a measurement.
pub(super) fn is_last(m: &StateMsg) -> bool {
    m.x == 1.0
}

pub fn ping(ns: &RunNamespace, wait: Wait, plan: &Plan) -> anyhow::Result<Measured> {
    if wait != Wait::Event {
        bail!(
            "formation-zenoh supports only the event strategy (the gateways sleep between messages)"
        );
    }
    let s = parsed()?;
    with_far_host(|far| ping_across(ns, far, &s, wait, plan))
}

/// Runs `body` with h1's namespace (h0's is the row's own), claimed and owner-only as
/// a launch's, cleaned up and wiped afterwards in every case.
pub(super) fn with_far_host(
    body: impl FnOnce(&RunNamespace) -> anyhow::Result<Measured>,
) -> anyhow::Result<Measured> {
    let far = RunNamespace::fresh();
    let claim = far.claim()?;
    let result = far
        .secure_shared_memory()
        .map_err(anyhow::Error::from)
        .and_then(|()| body(&far));
    let cleanup = far
        .remove_dead_nodes()
        .and_then(|_| far.wipe())
        .with_context(|| format!("cleaning up run {}", far.id()));
    far.release(claim);
    let measured = result?;
    cleanup?;
    Ok(measured)
}

fn ping_across(
    near: &RunNamespace,
    far: &RunNamespace,
    s: &Scenario<Se2>,
    wait: Wait,
    plan: &Plan,
) -> anyhow::Result<Measured> {
    let dir = tempdir::new("latency-gateways")?;
    let file = dir.path().join("scenario.toml");
    std::fs::write(&file, SCENARIO).with_context(|| format!("writing {}", file.display()))?;
    let node = near.create_node("ping")?;
    let tx = StatePublisher::create(
        &node,
        "reference",
        &limits_of(s, Parent::Reference, Mode::Realtime),
    )?;
    let rx = StateSubscriber::open(
        &node,
        "v1",
        &limits_of(s, Parent::Vehicle(0), Mode::Realtime),
    )?;
    let mut peer = Peer::spawn(far, Transport::FormationZenoh, wait, plan)?;
    let exe = AgentExe::current()?;
    let ports = free_loopback_ports(2)?;
    let net_run = format!("bench-latency-{}", near.id());
    let spec =
        |host: &'static str, ns: &RunNamespace, listen: u16, connect: Option<u16>| GatewaySpec {
            exe: exe.clone(),
            scenario: file.clone(),
            host,
            run: ns.id().to_string(),
            net_run: net_run.clone(),
            out: dir.path().join(host),
            listen: endpoint(listen),
            connect: connect.map(endpoint),
        };
    let mut gateways = vec![
        Gateway::spawn(&spec("h0", near, ports[0], None))?,
        Gateway::spawn(&spec("h1", far, ports[1], Some(ports[0])))?,
    ];
    // Each gateway waits for its host's subscribers before it says `ready`.
    wait_ready(
        &mut peer,
        SETUP_TIMEOUT,
        "the gateways and ports of both hosts",
        || {
            let mut ready = rx.connect()? && tx.subscribers() >= 1;
            for g in gateways.iter_mut() {
                ready &= g.ready()?;
            }
            Ok(ready)
        },
    )
    .map_err(|e| {
        let logs: Vec<String> = gateways.iter().map(Gateway::describe).collect();
        e.context(logs.join("\n"))
    })?;
    let start = monotonic_ns();
    for g in &mut gateways {
        g.order(&Order::Start(start))?;
    }
    let gateway_pids: Vec<u32> = gateways.iter().map(|g| g.child.id()).collect();
    let waiter = Waiter::new()?;
    let before = Usage::now();
    let measured = measure(&tx, &rx, &waiter, wait, plan, &mut || {
        peer.check_alive()?;
        gateways.iter_mut().try_for_each(Gateway::check_alive)
    });
    let ping_usage = Usage::now().since(&before);
    // A measurement that failed says what the gateways said.
    let measured = measured.map_err(|e| {
        let logs: Vec<String> = gateways.iter().map(Gateway::describe).collect();
        e.context(logs.join("\n"))
    });
    // Whatever happened, the gateways finish and exit (or are killed on drop).
    let mut finished = Ok(());
    for g in &mut gateways {
        finished = finished.and(g.order(&Order::Finish));
    }
    for g in gateways {
        finished = finished.and(g.finish(SETUP_TIMEOUT));
    }
    let (one_way, round_trips, window) = measured?;
    finished?;
    // For a scheduler trace of the measured round trips (benches/gateway_threads.sh).
    eprintln!(
        "bench latency formation-zenoh/event: {} measured round trips on CLOCK_MONOTONIC {:.6}..{:.6} s; pids: ping {}, gateway-h0 {}, gateway-h1 {}, pong {}",
        plan.samples,
        window.0 as f64 * 1e-9,
        window.1 as f64 * 1e-9,
        std::process::id(),
        gateway_pids[0],
        gateway_pids[1],
        peer.pid()
    );
    drop(rx);
    drop(tx);
    peer.finish(SETUP_TIMEOUT)?;
    let mut cpu = vec![ProcessCpu::new("ping", ping_usage, round_trips)];
    for host in ["h0", "h1"] {
        let id = format!("gateway-{host}");
        let record = read_records(&dir.path().join(host))?
            .into_iter()
            .find(|r| r.id == id)
            .with_context(|| format!("{id} left no CPU record"))?;
        let usage = record
            .run()
            .with_context(|| format!("the CPU record of {id} has no loop"))?;
        cpu.push(ProcessCpu::new(&id, usage, round_trips));
    }
    cpu.push(read_peer(far, "pong")?);
    Ok(Measured { one_way, cpu })
}

/// Probes until an echo comes back, then the warm-up and the measured round trips,
/// then the last message ([`last_message`]). The one-way latencies, and the number of round
/// trips of all kinds, and when the measured ones began and ended (CLOCK_MONOTONIC ns).
/// `check_alive` fails if a process of the path died.
pub(super) fn measure(
    tx: &StatePublisher<StateMsg>,
    rx: &StateSubscriber<StateMsg>,
    waiter: &Waiter,
    wait: Wait,
    plan: &Plan,
    check_alive: &mut dyn FnMut() -> anyhow::Result<()>,
) -> anyhow::Result<(Vec<u64>, u64, (u64, u64))> {
    let mut step = 0u64;
    let began = Instant::now();
    loop {
        tx.publish(&[message(step)])?;
        step += 1;
        if echo_within(rx, waiter, PROBE_WAIT)?.is_some() {
            break;
        }
        check_alive()?;
        if began.elapsed() > SETUP_TIMEOUT {
            bail!("no echo through the gateways within {SETUP_TIMEOUT:?}");
        }
    }
    // Echoes of earlier probes may still be on their way: they carry older steps.
    let mut one_way = Vec::with_capacity(plan.samples);
    let mut window = (0, 0);
    for i in 0..plan.count() {
        let t0 = monotonic_ns();
        if i == plan.warmup {
            window.0 = t0;
        }
        tx.publish(&[message(step)])?;
        let back = loop {
            let m = recv(rx, waiter, wait, plan.spin)?;
            if m.step >= step {
                break m;
            }
        };
        let t1 = monotonic_ns();
        if back.step != step {
            bail!("expected the echo of step {step}, got {}", back.step);
        }
        if i >= plan.warmup {
            one_way.push((t1 - t0) / 2);
        }
        window.1 = t1;
        step += 1;
    }
    tx.publish(&[last_message(step)])?;
    loop {
        let m = recv(rx, waiter, wait, plan.spin)?;
        if is_last(&m) {
            break;
        }
    }
    Ok((one_way, step + 1, window))
}

/// The echo that comes within `timeout`, if any.
fn echo_within(
    rx: &StateSubscriber<StateMsg>,
    waiter: &Waiter,
    timeout: Duration,
) -> anyhow::Result<Option<StateMsg>> {
    let until = Instant::now() + timeout;
    loop {
        let mut got = None;
        rx.drain(|m| got = Some(*m))?;
        if got.is_some() {
            return Ok(got);
        }
        let Some(left) = until.checked_duration_since(Instant::now()) else {
            return Ok(None);
        };
        waiter.wait(&[rx], left)?;
    }
}

/// The peer on h1: echoes every state of h1's copy of `state/reference` on
/// `state/v1` until the last one ([`last_message`]).
pub fn pong(ns: &RunNamespace, wait: Wait, plan: &Plan) -> anyhow::Result<()> {
    let s = parsed()?;
    let node = ns.create_node("pong")?;
    let rx = StateSubscriber::open(
        &node,
        "reference",
        &limits_of(&s, Parent::Reference, Mode::Realtime),
    )?;
    let tx = StatePublisher::create(
        &node,
        "v1",
        &limits_of(&s, Parent::Vehicle(0), Mode::Realtime),
    )?;
    tx.await_subscribers(1, &[&rx], SETUP_TIMEOUT)?;
    let waiter = Waiter::new()?;
    // The first message within the set-up's timeout, each later one within the
    // round trip's.
    let mut msg = recv_for(&rx, &waiter, wait, plan, SETUP_TIMEOUT)?;
    let before = Usage::now();
    let mut echoed = 0u64;
    loop {
        tx.publish(&[msg])?;
        echoed += 1;
        if is_last(&msg) {
            return write_peer(ns, "pong", Usage::now().since(&before), echoed);
        }
        msg = recv_for(&rx, &waiter, wait, plan, ROUND_TRIP_TIMEOUT)?;
    }
}

fn recv_for(
    rx: &StateSubscriber<StateMsg>,
    waiter: &Waiter,
    wait: Wait,
    plan: &Plan,
    budget: Duration,
) -> anyhow::Result<StateMsg> {
    let until = Instant::now() + budget;
    loop {
        match recv(rx, waiter, wait, plan.spin) {
            Ok(m) => return Ok(m),
            Err(e) if Instant::now() > until => return Err(e),
            Err(_) => {}
        }
    }
}

pub(super) fn endpoint(port: u16) -> String {
    format!("tcp/127.0.0.1:{port}")
}

/// What one host's gateway is started with.
struct GatewaySpec {
    exe: AgentExe,
    scenario: PathBuf,
    host: &'static str,
    /// The host's iceoryx2 namespace.
    run: String,
    /// The run's name on the network.
    net_run: String,
    /// The gateway's output folder (journals, CPU record); its log goes beside it.
    out: PathBuf,
    listen: String,
    connect: Option<String>,
}

/// A gateway agent, a child of this process as of a launcher: SIGKILLed (by its pid)
/// and reaped on drop unless it already exited.
struct Gateway {
    host: &'static str,
    child: Child,
    stdin: ChildStdin,
    lines: mpsc::Receiver<String>,
    ready: bool,
    log: PathBuf,
}

impl Gateway {
    fn spawn(spec: &GatewaySpec) -> anyhow::Result<Gateway> {
        std::fs::create_dir_all(spec.out.join("journal"))
            .with_context(|| format!("creating {}", spec.out.display()))?;
        let log = spec.out.with_extension("log");
        let stderr =
            std::fs::File::create(&log).with_context(|| format!("creating {}", log.display()))?;
        let id = format!("gateway-{}", spec.host);
        let config = AgentConfig {
            net: Some(NetConfig {
                host: spec.host.to_string(),
                run: spec.net_run.clone(),
                connect: spec.connect.iter().cloned().collect(),
                listen: vec![spec.listen.clone()],
                zenoh_config: None,
                // Plain TCP on this machine's loopback, as the zenoh-raw baseline it is
                // compared with.
                security: Security::Insecure,
                clock_offsets: Vec::new(),
            }),
            // The round trips run far faster than a step per 10 ms: at this speed the
            // run's clock (which a gateway admits states against) stays ahead of them.
            speed: 1000.0,
            ..AgentConfig::new(
                Role::Gateway,
                id.as_str(),
                spec.run.as_str(),
                spec.scenario.as_path(),
                Mode::Realtime,
                spec.out.as_path(),
            )
        };
        let mut c = spec.exe.command(&config);
        let mut child = c
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(stderr)
            .process_group(0)
            .spawn()
            .with_context(|| format!("starting {id}"))?;
        let (Some(stdin), Some(stdout)) = (child.stdin.take(), child.stdout.take()) else {
            bail!("no control pipe to {id}");
        };
        let (tx, lines) = mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines() {
                let Ok(line) = line else { break };
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        Ok(Gateway {
            host: spec.host,
            child,
            stdin,
            lines,
            ready: false,
            log,
        })
    }

    /// This gateway's log, for an error message.
    fn log_tail(&self) -> String {
        tail(&std::fs::read_to_string(&self.log).unwrap_or_default())
    }

    fn check_alive(&mut self) -> anyhow::Result<()> {
        if let Some(status) = self.child.try_wait()? {
            bail!(
                "gateway-{} exited early ({status}); its log:\n{}",
                self.host,
                self.log_tail()
            );
        }
        Ok(())
    }

    /// Whether the gateway has said `ready` (fails if it exited).
    fn ready(&mut self) -> anyhow::Result<bool> {
        while let Ok(line) = self.lines.try_recv() {
            self.ready |= line.parse() == Ok(AgentLine::Ready);
        }
        self.check_alive()?;
        Ok(self.ready)
    }

    /// Its host, whether it is ready, and its log.
    fn describe(&self) -> String {
        format!(
            "gateway-{} ({}), its log:\n{}",
            self.host,
            if self.ready { "ready" } else { "not ready" },
            self.log_tail()
        )
    }

    fn order(&mut self, order: &Order<Se2>) -> anyhow::Result<()> {
        self.stdin
            .write_all(format!("{order}\n").as_bytes())
            .and_then(|()| self.stdin.flush())
            .with_context(|| format!("telling gateway-{} {:?}", self.host, order.to_string()))
    }

    /// Waits for the gateway's successful exit.
    fn finish(mut self, timeout: Duration) -> anyhow::Result<()> {
        let began = Instant::now();
        loop {
            if let Some(status) = self.child.try_wait()? {
                if !status.success() {
                    bail!(
                        "gateway-{} failed ({status}); its log:\n{}",
                        self.host,
                        self.log_tail()
                    );
                }
                return Ok(());
            }
            if began.elapsed() > timeout {
                bail!("gateway-{} did not exit within {timeout:?}", self.host);
            }
            std::thread::sleep(Duration::from_millis(1));
        }
    }
}

impl Drop for Gateway {
    fn drop(&mut self) {
        if let Ok(None) = self.child.try_wait() {
            // Our own child, not yet reaped (try_wait said so): the pid is still its.
            let _ = kill_process(Pid::from_child(&self.child), Signal::KILL);
        }
        let _ = self.child.wait();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use formation_runtime::scenario::Agent;

    #[test]
    fn the_scenario_crosses_both_ways() {
        let s = parsed().unwrap();
        assert_eq!(s.placement.hosts(), ["h0", "h1"]);
        assert_eq!(s.host_of(Agent::Reference), "h0");
        assert_eq!(s.host_of(Agent::Vehicle(0)), "h1");
        assert_eq!(s.host_of(Agent::Monitor), "h0");
        let crossing: Vec<(Agent, Agent)> = s
            .cross_host_edges()
            .iter()
            .map(|e| (e.from, e.to))
            .collect();
        assert_eq!(
            crossing,
            [
                (Agent::Reference, Agent::Vehicle(0)),
                (Agent::Vehicle(0), Agent::Monitor)
            ]
        );
    }
}
