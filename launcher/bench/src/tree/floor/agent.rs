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
//!
//! With `--wake board` the processes below the root wait on their parent's futex word
//! on the run's [`WakeBoard`] instead (their subscribers have no iceoryx2 listener),
//! and every publisher rings its own word after each publish: one `FUTEX_WAKE` for
//! all of its children instead of a datagram to each.
//!
//! With `--pipeline` it is a process of the deterministic pipeline's floor instead
//! (`bench throughput`): the ports and limits of a deterministic launch, the root
//! publishing every step in batches as fast as its children take them, each vehicle
//! passing on every batch it drains as its own (no law, no journal, no checks), and
//! the monitor's place subscribed to every agent, only counting states; when it has
//! them all it writes when (`<out>/pipeline.json`, [`PipelineEnd`]). With `--journal`
//! as well, the root and every vehicle append each batch to its journal
//! (`<out>/journal/<id>.states`, a launch's [`JournalWriter`]) before publishing it:
//! the write-ahead a launch's agents must do to restart. As the agents, the pipeline's
//! processes make and first touch what their loops fill before they say ready.

use std::io::{BufRead, Write};
use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::{Context, anyhow, bail};
use clap::{Args, ValueEnum};
use formation_agents::cpu;
use formation_agents::pacing::sleep_until;
use formation_agents::protocol::{AgentLine, Order};
use formation_agents::topology::{agent_of, agents, limits_of, wake_slot, wake_slots};
use formation_agents::{Mode, Role};
use formation_runtime::lie::Se2;
use formation_runtime::scenario::{self, MONITOR, Parent, Scenario};
use formation_runtime::transport::{
    Delivery, JournalWriter, ParentWait, RunNamespace, ServiceLimits, StateMsg, StatePublisher,
    StateSubscriber, Waiter, WakeBoard, journal_path, monotonic_ns,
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
    /// A process of the deterministic pipeline's floor (`--period-ns` is then unused).
    #[arg(long)]
    pub pipeline: bool,
    /// With --pipeline: journal every batch before publishing it, as the agents do.
    #[arg(long, requires = "pipeline")]
    pub journal: bool,
    /// How a process below the root learns of its parent's sample (ticks only).
    #[arg(long, value_enum, default_value_t = Wake::Events)]
    pub wake: Wake,
}

/// How the floor's processes wake for their parent's samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Wake {
    /// iceoryx2's event service: a datagram per listener, epoll in the [`Waiter`].
    Events,
    /// The run's [`WakeBoard`]: one futex word per publisher, one wake-up for all.
    Board,
}

impl Wake {
    pub fn name(self) -> &'static str {
        match self {
            Wake::Events => "events",
            Wake::Board => "board",
        }
    }
}

/// This process's place in the tree.
struct Place {
    /// Its own service (the monitor's place publishes on `state/monitor`).
    service: String,
    limits: ServiceLimits,
    /// Subscribers it waits for before it says ready.
    subscribers: usize,
    /// The services it waits on: none for the root, the parent's for a vehicle; the
    /// root's for the monitor's place (every agent's in the pipeline).
    parents: Vec<(String, ServiceLimits)>,
    role: Role,
    /// Its own board slot (none for the monitor's place) and its parent's.
    own_slot: Option<usize>,
    parent_slot: Option<usize>,
}

fn place(s: &Scenario<Se2>, id: &str, mode: Mode) -> anyhow::Result<Place> {
    let limits = |a: Parent| limits_of(s, a, mode);
    let service = |a: Parent| (s.parent_id(a).to_string(), limits(a));
    // In the pipeline, as in a deterministic launch, the monitor reads every agent.
    let monitor_reads = mode == Mode::Deterministic;
    if id == MONITOR {
        let delivery = match mode {
            Mode::Deterministic => Delivery::Lossless,
            Mode::Realtime => Delivery::Latest,
        };
        let mut limits = ServiceLimits::for_fanout(0, false, delivery);
        limits.max_batch = 1;
        let parents = match monitor_reads {
            true => agents(s).map(service).collect(),
            false => vec![service(Parent::Reference)],
        };
        return Ok(Place {
            service: MONITOR.into(),
            limits,
            subscribers: 0,
            parents,
            role: Role::Monitor,
            own_slot: None,
            parent_slot: Some(wake_slot(Parent::Reference)),
        });
    }
    let agent = agent_of(s, id).ok_or_else(|| anyhow!("{id} is not in the scenario"))?;
    let children = s.children(agent).count();
    Ok(match agent {
        Parent::Reference => Place {
            service: id.into(),
            limits: limits(agent),
            subscribers: children + 1,
            parents: Vec::new(),
            role: Role::Reference,
            own_slot: Some(wake_slot(agent)),
            parent_slot: None,
        },
        Parent::Vehicle(k) => Place {
            service: id.into(),
            limits: limits(agent),
            subscribers: children + usize::from(monitor_reads),
            parents: vec![service(s.vehicles[k].parent)],
            role: Role::Vehicle,
            own_slot: Some(wake_slot(agent)),
            parent_slot: Some(wake_slot(s.vehicles[k].parent)),
        },
    })
}

pub fn run(args: &FloorAgentArgs) -> anyhow::Result<Exit> {
    formation_agents::lifecycle::die_with_launcher(args.bench_pid)?;
    let s = scenario::load(&args.scenario)?;
    let mode = match args.pipeline {
        true => Mode::Deterministic,
        false => Mode::Realtime,
    };
    let place = place(&s, &args.id, mode)?;
    let ns = RunNamespace::new(&args.run)?;
    let node = ns.create_node(&args.id)?;
    let board = match (args.wake, args.pipeline) {
        (Wake::Board, false) => Some(WakeBoard::open(&ns, wake_slots(&s))?),
        _ => None,
    };
    let word = |slot: Option<usize>| match (&board, slot) {
        (Some(b), Some(i)) => b.word(i).map(Some),
        _ => Ok(None),
    };
    let mut publisher = StatePublisher::create(&node, &place.service, &place.limits)?;
    if let Some(w) = word(place.own_slot)? {
        publisher = publisher.ringing(w);
    }
    let parent_word = word(place.parent_slot)?;
    let subs = place
        .parents
        .iter()
        .map(|(name, limits)| match &parent_word {
            Some(_) => StateSubscriber::open_unheard(&node, name, limits),
            None => StateSubscriber::open(&node, name, limits),
        })
        .collect::<Result<Vec<_>, _>>()?;
    let subs: Vec<&StateSubscriber<StateMsg>> = subs.iter().collect();
    connect(&publisher, place.subscribers, &subs)?;
    if args.pipeline {
        // As the agents do before they say ready: every page of the ports touched.
        let samples =
            formation_agents::prefault::samples_of_run(publisher.max_batch(), s.steps_total);
        publisher.warm_up(samples)?;
        for sub in &subs {
            sub.warm_up()?;
        }
        let mut stage = Stage::new(&place, &publisher, &subs, args, s.steps_total)?;
        let start_ns = ready_then_start()?;
        cpu::mark_start();
        pipeline(
            &s, &place, &publisher, &subs, &mut stage, start_ns, &args.out,
        )?;
        cpu::mark_loop_end();
        if place.role != Role::Monitor {
            // As the agents linger: no teardown takes the CPU from the processes
            // still passing states on; the bench says `finish` once the monitor's
            // place has them all.
            wait_for_finish()?;
        }
        cpu::write_record(&args.out, &args.id, place.role.name())?;
        return Ok(Exit::Passed);
    }
    let parent = subs.first().copied();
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
    match parent {
        None => {
            for step in 0..=last {
                sleep_until(tick(step));
                publisher.publish(&[msg(step)])?;
            }
        }
        Some(sub) => {
            let wait = match parent_word {
                Some(w) => ParentWait::Board(w),
                None => ParentWait::events()?,
            };
            let mut next = 0;
            while next <= last {
                let patience = tick(next) + (PATIENCE_PERIODS * period) as u64;
                let mut newest: Option<StateMsg> = None;
                wait.wait_until(sub, patience)?;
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
    cpu::write_record(&args.out, &args.id, place.role.name())?;
    if parent.is_some() {
        write_ages(&args.out, &args.id, place.role.name(), ages)?;
    }
    Ok(Exit::Passed)
}

/// How long a pipeline process waits without any new state before it gives up.
const PIPELINE_STALL: Duration = Duration::from_secs(30);
/// Between wake-ups, look again this often (as a deterministic vehicle does).
const PIPELINE_POLL: Duration = Duration::from_millis(100);

/// The pipeline floor's monitor place, when it had every state (`<out>/pipeline.json`).
#[derive(Debug, Clone, Copy, serde::Serialize, serde::Deserialize)]
pub struct PipelineEnd {
    /// The start instant the bench broadcast (CLOCK_MONOTONIC ns).
    pub start_ns: u64,
    /// When the monitor's place counted the last state.
    pub last_state_ns: u64,
    /// States it counted: every agent's, steps 0..=steps.
    pub states: u64,
}

fn pipeline_end_path(out: &std::path::Path) -> PathBuf {
    out.join("pipeline.json")
}

/// The pipeline floor's end, as its monitor place wrote it.
pub fn read_pipeline_end(out: &std::path::Path) -> anyhow::Result<PipelineEnd> {
    let path = pipeline_end_path(out);
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("{} is not a pipeline end", path.display()))
}

/// What a pipeline process works in, made before the start (as the agents do).
struct Stage {
    /// Its batch (the root's) or the states it passes on (a vehicle's).
    batch: Vec<StateMsg>,
    /// Its journal, with `--journal` (not the monitor's place).
    journal: Option<JournalWriter<StateMsg>>,
    /// The epoll set over its parents (none for the root).
    waiter: Option<Waiter>,
}

impl Stage {
    fn new(
        place: &Place,
        publisher: &StatePublisher<StateMsg>,
        subs: &[&StateSubscriber<StateMsg>],
        args: &FloorAgentArgs,
        steps_total: u64,
    ) -> anyhow::Result<Stage> {
        let room = match (subs.is_empty(), place.role) {
            (_, Role::Monitor) => 0,
            (true, _) => publisher.max_batch(),
            // As a vehicle's inputs: its parent's whole queue.
            (false, _) => place.parents[0].1.queued_states(),
        };
        let journal = match args.journal && place.role != Role::Monitor {
            true => {
                let dir = args.out.join("journal");
                std::fs::create_dir_all(&dir)
                    .with_context(|| format!("creating {}", dir.display()))?;
                let appends =
                    formation_agents::prefault::journal_appends(Mode::Deterministic, steps_total);
                let mut journal = JournalWriter::open(&journal_path(&dir, &args.id), appends)?;
                // As the agents: the journal's first pages made present before the start.
                journal.reserve(formation_agents::prefault::journal_states(steps_total))?;
                Some(journal)
            }
            false => None,
        };
        let waiter = match subs.is_empty() {
            true => None,
            false => {
                let waiter = Waiter::new()?;
                waiter.prepare(subs)?;
                Some(waiter)
            }
        };
        Ok(Stage {
            batch: formation_agents::prefault::vec(formation_agents::prefault::states_of_run(
                room,
                steps_total,
            )),
            journal,
            waiter,
        })
    }

    /// Journals `batch` (with `--journal`), then publishes it.
    fn send(
        journal: &mut Option<JournalWriter<StateMsg>>,
        publisher: &StatePublisher<StateMsg>,
        batch: &[StateMsg],
    ) -> anyhow::Result<()> {
        if let Some(j) = journal {
            j.append(batch)?;
        }
        publisher.publish(batch)?;
        Ok(())
    }
}

/// One process of the deterministic pipeline's floor (see the module's doc).
fn pipeline(
    s: &Scenario<Se2>,
    place: &Place,
    publisher: &StatePublisher<StateMsg>,
    subs: &[&StateSubscriber<StateMsg>],
    stage: &mut Stage,
    start_ns: u64,
    out: &std::path::Path,
) -> anyhow::Result<()> {
    let last = s.steps_total;
    let batch_len = publisher.max_batch();
    let msg = |step: u64| StateMsg::new(step, s.time(step), s.reference.pose, s.reference.twist);
    let Stage {
        batch,
        journal,
        waiter,
    } = stage;
    let Some(waiter) = waiter else {
        let mut step = 0;
        while step <= last {
            batch.clear();
            batch.extend((step..=last).take(batch_len).map(msg));
            Stage::send(journal, publisher, batch)?;
            step += batch.len() as u64;
        }
        return Ok(());
    };
    let expected = (last + 1) * subs.len() as u64;
    let mut taken = 0u64;
    let mut progress = Instant::now();
    let counts_only = place.role == Role::Monitor;
    while taken < expected {
        waiter.wait(subs, PIPELINE_POLL)?;
        let before = taken;
        for sub in subs {
            sub.drain(|m| {
                taken += 1;
                if !counts_only {
                    batch.push(*m);
                }
            })?;
        }
        for chunk in batch.chunks(batch_len) {
            Stage::send(journal, publisher, chunk)?;
        }
        batch.clear();
        if taken > before {
            progress = Instant::now();
        } else if progress.elapsed() > PIPELINE_STALL {
            bail!(
                "pipeline floor: {taken} of {expected} states after {PIPELINE_STALL:?} without one"
            );
        }
    }
    if counts_only {
        let end = PipelineEnd {
            start_ns,
            last_state_ns: monotonic_ns(),
            states: taken,
        };
        let path = pipeline_end_path(out);
        std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
        std::fs::write(&path, serde_json::to_string(&end)?)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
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
/// the own one, napping 1 to 50 ms (the agents' handshake sleeps on its mailbox
/// instead; the floor's start-up is not what it measures).
fn connect(
    publisher: &StatePublisher<StateMsg>,
    subscribers: usize,
    parents: &[&StateSubscriber<StateMsg>],
) -> anyhow::Result<()> {
    let began = Instant::now();
    let mut nap = Duration::from_millis(1);
    loop {
        let mut connected = true;
        for sub in parents {
            connected &= sub.connect()?;
        }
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

/// Reads `finish` from stdin (or its end: the bench is gone).
fn wait_for_finish() -> anyhow::Result<()> {
    match next_order("`finish`")? {
        None | Some(Order::Finish) => Ok(()),
        Some(other) => Err(anyhow!("expected `finish`, got `{other}`")),
    }
}

/// Says `ready` on stdout and reads `start <ns>` from stdin.
fn ready_then_start() -> anyhow::Result<u64> {
    let mut out = std::io::stdout().lock();
    writeln!(out, "{}", AgentLine::Ready).and_then(|()| out.flush())?;
    match next_order("the start instant")? {
        Some(Order::Start(ns)) => Ok(ns),
        Some(other) => Err(anyhow!("expected `start <ns>`, got `{other}`")),
        None => Err(anyhow!("the bench closed stdin before `start <ns>`")),
    }
}

/// The bench's next order on stdin (`what` names it in errors), `None` at its end.
fn next_order(what: &str) -> anyhow::Result<Option<Order<Se2>>> {
    let mut line = String::new();
    std::io::stdin()
        .lock()
        .read_line(&mut line)
        .with_context(|| format!("reading {what}"))?;
    if line.trim().is_empty() {
        return Ok(None);
    }
    line.trim()
        .parse()
        .map(Some)
        .map_err(|e| anyhow!("reading {what}: {e}"))
}
