//! `formation launch SCENARIO`: one process per vehicle, plus the reference and the
//! monitor, over iceoryx2 shared memory, supervised, with optional fault injection.

use super::clean::clean_dead_runs;
use crate::exit::{BadInput, Exit};
use crate::launch::faults;
use crate::launch::progress::Progress;
use crate::launch::records::SupervisionRecord;
use crate::launch::run_file::RunFile;
use crate::launch::spawn::{AgentSpec, RunSpec};
use crate::launch::{Outcome, interrupt, supervise};
use crate::out_dir::{self, OutDir};
use crate::summary;
use anyhow::Context;
use clap::Args;
use formation_agents::Role;
use formation_runtime::RunGroup;
use formation_runtime::record::memory::{self, Holder};
use formation_runtime::record::{Report, write_atomic};
use formation_runtime::scenario::{self, Fault, Scenario};
use formation_runtime::transport::{MAX_OBSERVERS, OwnerLock, RunNamespace};
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// println! that ignores a closed stdout (SIGPIPE is ignored while supervising).
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

/// `--mode`: the run's [`Mode`](formation_agents::Mode) on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ModeArg {
    Deterministic,
    Realtime,
}

impl ModeArg {
    pub fn mode(self) -> formation_agents::Mode {
        match self {
            ModeArg::Deterministic => formation_agents::Mode::Deterministic,
            ModeArg::Realtime => formation_agents::Mode::Realtime,
        }
    }
}

#[derive(Debug, Args)]
pub struct LaunchArgs {
    /// The scenario file (TOML).
    pub scenario: PathBuf,
    /// Output folder (default: a fresh folder under runs/).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// deterministic: a dataflow pipeline, bit-identical to `simulate`;
    /// realtime: every process paced by CLOCK_MONOTONIC.
    #[arg(long, value_enum, default_value = "deterministic")]
    pub mode: ModeArg,
    /// Realtime: scenario seconds per wall-clock second (also scales stop durations).
    #[arg(long, default_value_t = 1.0)]
    pub speed: f64,
    /// SIGKILL an agent at a scenario time: AGENT@TIME, e.g. v3@2.0 (repeatable).
    #[arg(long, value_name = "AGENT@TIME")]
    pub kill: Vec<String>,
    /// SIGSTOP an agent, SIGCONT after a while: AGENT@TIME+SECONDS, e.g. v2@1.0+0.5.
    #[arg(long, value_name = "AGENT@TIME+SECONDS")]
    pub stop: Vec<String>,
    /// Kill N agents drawn at random at random times (reproducible with --seed).
    #[arg(long, value_name = "N")]
    pub chaos: Option<usize>,
    /// Seed of --chaos.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Test only: make an agent publish one malformed sample, ID=KIND@STEP.
    #[arg(long, hide = true)]
    pub misbehave: Vec<String>,
    /// Multi-host: run only this host's agents (one such launch per machine).
    #[arg(long, value_name = "NAME")]
    pub host: Option<String>,
    /// Multi-host: a Zenoh endpoint to listen on, e.g. tcp/10.0.0.2:7447 (repeatable).
    #[arg(long, value_name = "ENDPOINT")]
    pub listen: Vec<String>,
    /// Multi-host: a Zenoh endpoint of another host to connect to (repeatable).
    #[arg(long, value_name = "ENDPOINT")]
    pub connect: Vec<String>,
    /// Multi-host: a Zenoh JSON5 configuration (TLS, routers, ...); the flags override it.
    #[arg(long, value_name = "FILE")]
    pub zenoh_config: Option<PathBuf>,
    /// Multi-host: the run's name on the network (default: the scenario's name).
    #[arg(long, value_name = "NAME")]
    pub run: Option<String>,
    /// Multi-host: how long to wait for every host to join, in seconds.
    #[arg(long, value_name = "S", default_value_t = 30.0)]
    pub join_timeout: f64,
    /// Also write run.mcap (poses, states, events for Foxglove, Lichtblick, Rerun).
    #[arg(long)]
    pub mcap: bool,
    /// Readers outside the run that may attach at once, per agent (0 ..= 16): each
    /// agent's states are also offered on `observe/<agent>` with this many slots,
    /// a service that drops for a reader that falls behind instead of waiting.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_OBSERVERS)]
    pub observers: usize,
    /// Realtime: run the reference's and every vehicle's loop under SCHED_FIFO at
    /// this priority (1 ..= 99), so that a step going down the tree takes a core at
    /// once from ordinary processes (the monitor and the launcher stay ordinary).
    /// Needs root, CAP_SYS_NICE or an RLIMIT_RTPRIO of at least N.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u8).range(1..=99))]
    pub rt_priority: Option<u8>,
    /// Internal: the one-command multi-host launcher that started this host's; this
    /// launcher ends its part of the run (SIGTERM) if that one dies.
    #[arg(long, hide = true, value_name = "PID")]
    pub with_parent: Option<u32>,
}

/// Observer slots per agent unless `--observers` says otherwise.
pub const DEFAULT_OBSERVERS: usize = 2;

impl LaunchArgs {
    /// Whether any of the multi-host flags was given.
    fn net_flags(&self) -> bool {
        self.host.is_some()
            || !self.listen.is_empty()
            || !self.connect.is_empty()
            || self.zenoh_config.is_some()
            || self.run.is_some()
    }
}

pub fn run(args: &LaunchArgs) -> anyhow::Result<Exit> {
    // From here on every signal that would end the launcher ends the run cleanly.
    interrupt::install();
    if let Some(parent) = args.with_parent {
        let _ =
            rustix::process::set_parent_process_death_signal(Some(rustix::process::Signal::TERM));
        let now = rustix::process::getppid().map_or(0, |p| p.as_raw_nonzero().get() as u32);
        anyhow::ensure!(
            now == parent,
            "the launcher that started this host (pid {parent}) is gone"
        );
    }
    if !(args.speed.is_finite() && args.speed > 0.0) {
        return Err(BadInput(format!(
            "--speed must be a positive number, got {}",
            args.speed
        ))
        .into());
    }
    if args.observers > MAX_OBSERVERS {
        return Err(BadInput(format!(
            "--observers must be 0 ..= {MAX_OBSERVERS}, got {}",
            args.observers
        ))
        .into());
    }
    if let Some(p) = args.rt_priority {
        if args.mode.mode() != formation_agents::Mode::Realtime {
            return Err(BadInput(
                "--rt-priority schedules the realtime loops: it needs --mode realtime".into(),
            )
            .into());
        }
        if let Err(e) = formation_agents::scheduling::may_use_fifo(p) {
            return Err(BadInput(format!(
                "--rt-priority {p}: this process may not use SCHED_FIFO at priority {p} \
                 (root, CAP_SYS_NICE or an RLIMIT_RTPRIO of at least {p} is needed): {e}"
            ))
            .into());
        }
    }
    // The text is kept: the agents read the copy of exactly what was validated.
    let text = scenario::read_text(&args.scenario)?;
    let any = scenario::parse_any(&text, &args.scenario)?;
    formation_runtime::on_group!(any, s => launch_on(args, &s, &text))
}

/// The scenario `s`, on its group: on this host, or across hosts.
fn launch_on<G: RunGroup>(args: &LaunchArgs, s: &Scenario<G>, text: &str) -> anyhow::Result<Exit> {
    super::export::check_launch(args, s)?;
    let file = args.scenario.display();
    if !s.is_multi_host() {
        if args.net_flags() {
            return Err(BadInput(format!(
                "{file}: --host, --listen, --connect, --zenoh-config and --run are for \
                 scenarios whose agents name more than one host"
            ))
            .into());
        }
        return launch_here(args, s, text, None);
    }
    if s.supervision.on_crash == scenario::OnCrash::Reparent {
        return Err(BadInput(format!(
            "{file}: supervision.on_crash = \"reparent\" is not supported across hosts \
             (use \"restart\" or \"abort\")"
        ))
        .into());
    }
    // Bad faults are refused before any host starts.
    faults::CliFaults::of(args).parse(s)?;
    match &args.host {
        None if args.net_flags() => Err(BadInput(format!(
            "{file}: --listen, --connect, --zenoh-config and --run need --host NAME \
             (without --host, every host runs on this machine)"
        ))
        .into()),
        None => crate::hosts::local::run(args, s),
        Some(host) => {
            let here = crate::hosts::per_host::join(args, s, text, host)?;
            launch_here(args, s, text, Some(here))
        }
    }
}

/// Runs the agents of this machine: every agent of a single-host scenario, or one
/// host's (with its gateway) of a multi-host one.
fn launch_here<G: RunGroup>(
    args: &LaunchArgs,
    s: &Scenario<G>,
    text: &str,
    mut here: Option<crate::hosts::per_host::HostRun>,
) -> anyhow::Result<Exit> {
    // Across hosts every host plans every host's command-line faults, in host order,
    // so that each fault has the same index everywhere.
    let own = faults::CliFaults::of(args);
    let everyone = match &here {
        Some(h) => h.cli_faults.clone(),
        None => vec![own],
    };
    let mut cli_faults: Vec<Fault> = Vec::new();
    for given in &everyone {
        cli_faults.extend(given.parse(s)?);
    }
    let plan = faults::plan(s, cli_faults);

    let mut agents = agent_specs(s, &args.misbehave)?;
    if let Some(h) = &here {
        // This host's agents only, and its gateway.
        agents.retain(|a| h.hosts_agent(s, &a.id));
        agents.push(h.gateway_spec());
    }
    // The monitor will hold the whole trajectory: refuse a run it cannot hold.
    let realtime = args.mode == ModeArg::Realtime;
    memory::ensure_fits(s, Holder::Monitor { realtime })?;
    // What dead runs left behind goes first (never a live run's); an entry it must
    // leave alone is reported and does not stop the launch.
    for line in clean_dead_runs(false).report_skipped() {
        eprintln!("formation: clean: {line}");
    }

    let dir = out_dir::resolve(args.out.as_deref(), &s.name);
    // Locked for the whole run (until `run` returns), the previous run's outputs gone.
    let out = OutDir::claim(&dir)?;
    let logs = dir.join("logs");
    for d in [&logs, &dir.join("journal")] {
        std::fs::create_dir_all(d).with_context(|| format!("cannot create {}", d.display()))?;
    }
    let copy = dir.join("scenario.toml");
    write_atomic(&copy, |w| w.write_all(text.as_bytes()))?;
    // What the agents read: the same scenario, already validated, named by the copy.
    let plan_file = dir.join("journal").join("plan.json");
    let mut planned = s.clone();
    planned.source = copy.clone();
    scenario::write_plan(&planned, &plan_file)?;
    let ns = RunNamespace::fresh();
    let mut claim = ns.claim()?;
    let prepared = (|| -> anyhow::Result<()> {
        // Where `formation top` finds the run's folder among this user's live runs.
        let abs = dir
            .canonicalize()
            .with_context(|| format!("cannot resolve {}", dir.display()))?;
        claim.record_folder(&abs)?;
        ns.secure_shared_memory()?;
        Ok(())
    })();
    if let Err(e) = prepared {
        let _ = cleanup(&ns, claim);
        return Err(e);
    }
    let mut run_file = RunFile::new(
        s,
        &ns,
        (args.mode.mode(), args.speed),
        args.observers,
        here.as_ref(),
    );
    run_file.rt_priority = args.rt_priority;
    if let Err(e) = write_run_file(&dir, &run_file) {
        let _ = cleanup(&ns, claim);
        return Err(e);
    }
    let run = RunSpec {
        run_id: ns.id().to_string(),
        scenario: copy,
        plan: plan_file,
        mode: args.mode.mode(),
        speed: args.speed,
        out: dir.clone(),
        logs,
        observers: args.observers,
        net: here
            .as_ref()
            .map(crate::hosts::per_host::HostRun::gateway_net),
        rt_priority: args.rt_priority,
    };
    let mut progress = Progress::new();
    if !plan.is_empty() {
        let list: Vec<String> = plan.iter().map(Fault::describe).collect();
        progress.phase(&format!("faults planned: {}", list.join(", ")));
    }
    let mut alone = crate::launch::coordinator::Alone::default();
    let coordinator: &mut dyn crate::launch::coordinator::Coordinator = match &mut here {
        Some(h) => &mut h.control,
        None => &mut alone,
    };
    let (outcome, record) = supervise(&run, s, &ns, &agents, plan, &mut progress, coordinator);
    let cleaned = cleanup(&ns, claim);
    let _ = std::fs::remove_dir_all(dir.join("journal"));
    if let Err(gone) = out.still_there() {
        // The real cause of whatever else failed (the monitor could not write either).
        let e = match outcome {
            Err(run) => run.context(gone),
            Ok(_) => gone.into(),
        };
        return Err(match cleaned {
            Err(clean) => e.context(format!("and cleaning up failed too: {clean:#}")),
            Ok(()) => e,
        });
    }
    write_json(&dir.join("supervision.json"), &record)?;
    let outcome = match (outcome, cleaned) {
        (Err(run), Err(clean)) => {
            Err(run.context(format!("and cleaning up failed too: {clean:#}")))
        }
        (outcome, cleaned) => cleaned.and(outcome),
    };
    let outcome = match (outcome.and_then(|o| interrupted().map(|()| o)), here) {
        (Ok(o), h) => (o, h),
        (Err(e), Some(mut h)) => {
            // Everyone else stops too.
            h.control.declare_abort();
            h.close();
            return Err(e);
        }
        (Err(e), None) => return Err(e),
    };
    let (outcome, here) = outcome;
    write_timing_file(&dir, &outcome, agents.len())?;
    let described = match &here {
        Some(h) => format!("host {}: {} processes", h.host, agents.len()),
        None => format!(
            "{} processes ({} vehicles, reference, monitor)",
            agents.len(),
            s.vehicles.len()
        ),
    };
    say!(
        "{described} ready in {:.2} s, ran in {:.2} s ({})",
        outcome.startup.as_secs_f64(),
        outcome.run.as_secs_f64(),
        args.mode.mode().name()
    );
    print_faults(&record);
    let monitor_here = agents.iter().any(|a| a.role == Role::Monitor);
    if !monitor_here {
        // The verdict is the monitor's host's.
        let Some(mut h) = here else {
            anyhow::bail!("no monitor in this run");
        };
        let offer = h.record_to_offer(&record, &dir);
        h.control.offer_record(&offer);
        let verdict = h
            .control
            .await_verdict(crate::hosts::per_host::VERDICT_TIMEOUT);
        h.close();
        let code = verdict.map_err(|why| anyhow::anyhow!("{why}"))?;
        say!("verdict of the monitor's host: exit {code}");
        return Ok(Exit::from_code(code));
    }
    let hosts = match &here {
        Some(h) => {
            let others = h
                .control
                .collect_records(crate::hosts::per_host::VERDICT_TIMEOUT);
            Some(h.hosts_report(s, &record, &dir, &others)?)
        }
        None => None,
    };
    let report = match patch_report(&dir, &record, hosts) {
        Ok(r) => r,
        Err(e) => {
            if let Some(mut h) = here {
                h.control.declare_abort();
                h.close();
            }
            return Err(e);
        }
    };
    say!("{}", summary::render(&report, &dir));
    let exit = Exit::from_passed(report.passed);
    if let Some(mut h) = here {
        h.control.declare_verdict(exit as i32);
        h.control
            .await_others_leaving(crate::hosts::per_host::VERDICT_TIMEOUT);
        h.close();
    }
    interrupted()?;
    super::export::after_launch(args.mcap, &dir, s, text)?;
    Ok(exit)
}

/// The reference, every vehicle in file order, and the monitor.
fn agent_specs<G: RunGroup>(
    s: &Scenario<G>,
    misbehave: &[String],
) -> anyhow::Result<Vec<AgentSpec>> {
    let spec = |id: &str, role, parent| AgentSpec {
        id: id.to_string(),
        role,
        parent,
        misbehave: None,
        startup_delay_ms: 0,
    };
    let mut agents = vec![spec("reference", Role::Reference, None)];
    agents.extend(s.vehicles.iter().map(|v| {
        spec(
            &v.id,
            Role::Vehicle,
            Some(s.parent_id(v.parent).to_string()),
        )
    }));
    agents.push(spec("monitor", Role::Monitor, None));
    for m in misbehave {
        let (id, what) = m
            .split_once('=')
            .ok_or_else(|| BadInput(format!("--misbehave {m}: expected ID=KIND@STEP")))?;
        // slow-start@MS: any agent sleeps MS before it connects.
        if let Some(ms) = what.strip_prefix("slow-start@") {
            let ms = ms
                .parse()
                .map_err(|_| BadInput(format!("--misbehave {m}: {ms:?} is not milliseconds")))?;
            let agent = agents
                .iter_mut()
                .find(|a| a.id == id)
                .ok_or_else(|| BadInput(format!("--misbehave {m}: {id:?} is not an agent")))?;
            agent.startup_delay_ms = ms;
            continue;
        }
        let agent = agents
            .iter_mut()
            .find(|a| a.id == id && a.role == Role::Vehicle)
            .ok_or_else(|| BadInput(format!("--misbehave {m}: {id:?} is not a vehicle")))?;
        let bad = what
            .parse()
            .map_err(|e| BadInput(format!("--misbehave {m}: {e}")))?;
        agent.misbehave = Some(bad);
    }
    Ok(agents)
}

/// Adds the supervisor's record to the monitor's report and judges it again.
/// A multi-host run also adds every host's part (`hosts`) and the other hosts'
/// per-agent records.
fn patch_report(
    dir: &Path,
    record: &SupervisionRecord,
    hosts: Option<(serde_json::Value, Vec<crate::launch::records::AgentRecord>)>,
) -> anyhow::Result<Report> {
    let path = dir.join("report.json");
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("the monitor left no {}", path.display()))?;
    let mut report: Report = serde_json::from_str(&text)
        .with_context(|| format!("{} is not a report", path.display()))?;
    let (hosts, remote) = hosts.map_or((None, Vec::new()), |(h, r)| (Some(h), r));
    for v in &mut report.vehicles {
        if let Some(a) = record.agents.iter().chain(&remote).find(|a| a.id == v.id) {
            v.restarts = a.restarts;
            v.downtime_s = a.downtime_s;
            v.lost |= a.lost;
        }
    }
    report.supervision = Some(serde_json::to_value(record)?);
    report.hosts = hosts;
    report.rejudge();
    write_json(&path, &report)?;
    Ok(report)
}

fn print_faults(record: &SupervisionRecord) {
    for f in &record.faults {
        let when = f.at.map_or(String::new(), |t| format!(" at t = {t}"));
        let step = f.step.map_or(String::new(), |s| format!(" (step {s})"));
        let detected = f
            .detected_after_ms
            .map_or(String::new(), |ms| format!(", detected in {ms:.1} ms"));
        let recovered = f.recovered_after_ms.map_or(String::new(), |ms| {
            format!(", publishing again after {ms:.1} ms")
        });
        say!(
            "fault: {} {}{when}{step} pid {}: {}{detected}{recovered}",
            f.kind,
            f.agent,
            f.pid,
            f.outcome
        );
    }
}

/// Writes `value` as `path` atomically (temporary name, then rename).
fn write_json(path: &Path, value: &impl serde::Serialize) -> anyhow::Result<()> {
    let text = serde_json::to_string_pretty(value)?;
    Ok(write_atomic(path, |w| w.write_all(text.as_bytes()))?)
}

/// `run.json` (see [`RunFile`]).
fn write_run_file(dir: &Path, file: &RunFile) -> anyhow::Result<()> {
    write_json(&dir.join("run.json"), file)
}

/// `launch.json`: the launcher's own timings (start-up: first spawn to every agent
/// connected; run: start broadcast to the last exit) and its own CPU usage
/// (getrusage(RUSAGE_SELF), see `formation_agents::cpu`) at the start broadcast, after
/// the last exit, and now.
fn write_timing_file(dir: &Path, outcome: &Outcome, processes: usize) -> anyhow::Result<()> {
    let info = serde_json::json!({
        "processes": processes,
        "startup_s": outcome.startup.as_secs_f64(),
        "run_s": outcome.run.as_secs_f64(),
        "cpu": {
            "start": outcome.cpu_start,
            "loop_end": outcome.cpu_end,
            "exit": formation_agents::cpu::Usage::now(),
        },
    });
    write_json(&dir.join("launch.json"), &info)
}

/// A signal that came after the agents were done still ends the launch with exit 3
/// (the run's files are gone by then).
fn interrupted() -> anyhow::Result<()> {
    match interrupt::received() {
        Some(signal) => anyhow::bail!("interrupted by {}", interrupt::name(signal)),
        None => Ok(()),
    }
}

/// Removes what dead agents left in the run's namespace, then every file of the
/// run, then the claim on it.
fn cleanup(ns: &RunNamespace, claim: OwnerLock) -> anyhow::Result<()> {
    let nodes = ns
        .remove_dead_nodes()
        .context("cleaning dead agents' resources");
    let mut wiped = ns.wipe().context("removing the run's shared memory");
    // A reader outside the run (an observer) may be creating its files just now:
    // what appears meanwhile goes too.
    for _ in 0..WIPE_RETRIES {
        if wiped.is_err() || ns.leftovers().is_empty() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
        wiped = ns.wipe().context("removing the run's shared memory");
    }
    ns.release(claim);
    nodes?;
    wiped?;
    let left = ns.leftovers();
    anyhow::ensure!(left.is_empty(), "files of run {} remain: {left:?}", ns.id());
    Ok(())
}

/// Wipes again after the first while files of the run remain.
const WIPE_RETRIES: usize = 3;
