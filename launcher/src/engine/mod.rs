//! The launch engine: runs a [`LaunchPlan`] of a scenario on this machine (every
//! agent of a single-host scenario, or one host's with its gateway), or every host
//! of a multi-host scenario here (`crate::hosts::local`). It claims the output
//! folder and a namespace (released whatever happens), writes run.json, supervises
//! the agents, adds the supervisor's record to the monitor's report, and says the
//! verdict. It knows nothing of the command line: `formation launch` builds the plan.

pub mod run_file;

use crate::exit::{BadInput, Exit};
use crate::launch::dead_runs::clean_dead_runs;
use crate::launch::faults;
use crate::launch::plan::{LaunchPlan, Quirk, QuirkKind};
use crate::launch::progress::Progress;
use crate::launch::records::SupervisionRecord;
use crate::launch::run_claim::RunClaim;
use crate::launch::spawn::{AgentSpec, RunSpec};
use crate::launch::{Outcome, interrupt, supervise};
use crate::out_dir::{self, OutDir};
use crate::robots::{NoRobots, RobotStops, Robots};
use crate::summary;
use anyhow::Context;
use formation_agents::ros2::record::{Heard, RobotRecord};
use formation_agents::{Mode, Role};
use formation_runtime::RunGroup;
use formation_runtime::record::bounded_read::{bounds, read_string};
use formation_runtime::record::memory::{self, Holder};
use formation_runtime::record::{Report, check_finite, write_atomic};
use formation_runtime::scenario::{self, Fault, Scenario};
use run_file::RunFile;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// println! that ignores a closed stdout (SIGPIPE is ignored while supervising).
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

/// How a launch ended.
pub struct Launched {
    pub exit: Exit,
    /// The monitor's outputs, when they were written here.
    pub outputs: Option<Outputs>,
}

/// The folder of a run's outputs, still claimed (no other launch clears it) until
/// this is dropped: `launch --mcap` writes run.mcap from them meanwhile.
pub struct Outputs {
    pub dir: PathBuf,
    _claim: OutDir,
}

/// The scenario `s`, on its group: on this host, or across hosts.
pub fn launch<G: RunGroup>(
    plan: &LaunchPlan,
    s: &Scenario<G>,
    text: &str,
) -> anyhow::Result<Launched> {
    let file = plan.scenario.display();
    refuse_robots_outside_realtime(plan, s)?;
    if !s.is_multi_host() {
        if plan.net.given() {
            return Err(BadInput(format!(
                "{file}: --host, --listen, --connect, --zenoh-config, --run, --tls* and \
                 --insecure are for scenarios whose agents name more than one host"
            ))
            .into());
        }
        return launch_here(plan, s, text, None);
    }
    if s.supervision.on_crash == scenario::OnCrash::Reparent {
        return Err(BadInput(format!(
            "{file}: supervision.on_crash = \"reparent\" is not supported across hosts \
             (use \"restart\" or \"abort\")"
        ))
        .into());
    }
    // Bad faults are refused before any host starts.
    plan.faults.parse(s)?;
    match &plan.net.host {
        None if plan.net.given_for_a_host() => Err(BadInput(format!(
            "{file}: --listen, --connect, --zenoh-config, --run and --tls* need --host NAME \
             (without --host, every host runs on this machine, over mutual TLS with \
             certificates of its own, or plain TCP with --insecure)"
        ))
        .into()),
        None => Ok(Launched {
            exit: crate::hosts::local::run(plan, s)?,
            outputs: None,
        }),
        Some(host) => {
            let here = crate::hosts::per_host::join(plan, s, text, host)?;
            launch_here(plan, s, text, Some(here))
        }
    }
}

/// Runs the agents of this machine: every agent of a single-host scenario, or one
/// host's (with its gateway) of a multi-host one.
fn launch_here<G: RunGroup>(
    plan: &LaunchPlan,
    s: &Scenario<G>,
    text: &str,
    mut here: Option<crate::hosts::per_host::HostRun>,
) -> anyhow::Result<Launched> {
    // Across hosts every host plans every host's command-line faults, in host order,
    // so that each fault has the same index everywhere.
    let own = plan.faults.clone();
    let everyone = match &here {
        Some(h) => h.cli_faults.clone(),
        None => vec![own],
    };
    let mut cli_faults: Vec<Fault> = Vec::new();
    for given in &everyone {
        cli_faults.extend(given.parse(s)?);
    }
    let planned_faults = faults::plan(s, cli_faults);

    let mut agents = agent_specs(s, &plan.quirks)?;
    if let Some(h) = &here {
        // This host's agents only, and its gateway.
        agents.retain(|a| h.hosts_agent(s, &a.id));
        agents.push(h.gateway_spec());
    }
    let realtime = plan.mode == Mode::Realtime;
    // This host's robots: each answered, each where the scenario starts it (or its
    // pose taken); stopped whatever way this function returns.
    let mut robots = match realtime {
        true => Robots::connect(
            &plan.robots.net,
            s,
            |id| here.as_ref().is_none_or(|h| h.hosts_agent(s, id)),
            std::time::Duration::from_secs_f64(plan.net.join_timeout),
        )?,
        false => None,
    };
    let with_robots;
    let mut poses_taken = Vec::new();
    let s = match &mut robots {
        Some(r) => {
            let mut launched = s.clone().with_robots_as_bodies();
            poses_taken = r.check_start(&mut launched, plan.robots.take_poses)?;
            with_robots = launched;
            &with_robots
        }
        None => s,
    };
    // The monitor will hold the whole trajectory: refuse a run it cannot hold.
    memory::ensure_fits(s, Holder::Monitor { realtime })?;
    // What dead runs left behind goes first (never a live run's); an entry it must
    // leave alone is reported and does not stop the launch.
    for line in clean_dead_runs(false).report_skipped() {
        eprintln!("formation: clean: {line}");
    }

    let dir = out_dir::resolve(plan.out.as_deref(), &s.name);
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
    let claim = RunClaim::fresh(&dir)?;
    let ns = claim.ns();
    let mut run_file = RunFile::new(
        s,
        ns,
        (plan.mode, plan.speed),
        plan.observers,
        here.as_ref(),
    );
    run_file.rt_priority = plan.rt_priority;
    write_run_file(&dir, &run_file)?;
    let run = RunSpec {
        run_id: ns.id().to_string(),
        scenario: copy,
        plan: plan_file,
        mode: plan.mode,
        speed: plan.speed,
        out: dir.clone(),
        logs,
        observers: plan.observers,
        net: here
            .as_ref()
            .map(crate::hosts::per_host::HostRun::gateway_net),
        rt_priority: plan.rt_priority,
    };
    let mut progress = Progress::new();
    for id in &poses_taken {
        progress.phase(&format!("robot {id}: its pose taken as the initial one"));
    }
    if !planned_faults.is_empty() {
        let list: Vec<String> = planned_faults.iter().map(Fault::describe).collect();
        progress.phase(&format!("faults planned: {}", list.join(", ")));
    }
    let mut alone = crate::launch::coordinator::Alone::default();
    let coordinator: &mut dyn crate::launch::coordinator::Coordinator = match &mut here {
        Some(h) => &mut h.control,
        None => &mut alone,
    };
    if let Some(r) = &mut robots {
        r.start_bridge(ns, s, || interrupt::received().is_some())?;
    }
    let stops: &dyn RobotStops = match &robots {
        Some(r) => r,
        None => &NoRobots,
    };
    let (outcome, mut record) = supervise(
        &run,
        s,
        ns,
        &agents,
        planned_faults,
        &mut progress,
        crate::launch::Around {
            coordinator,
            robots: stops,
        },
    );
    // The run is over here: every robot at rest before anything else is done.
    if let Some(r) = &mut robots {
        r.stop_bridge();
        r.stop_all();
        // Each robot's outages are faults of the run (what its vehicle wrote).
        record
            .faults
            .extend(stale_faults(&robot_records(&dir, &[])?));
    }
    let cleaned = claim.release();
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
        plan.mode.name()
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
        let exit = verdict?;
        say!("verdict of the monitor's host: exit {}", exit as i32);
        return Ok(Launched {
            exit,
            outputs: None,
        });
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
    let robots_record = match &robots {
        Some(r) => {
            add_pose_ages(&dir, s)?;
            Some(robots_report(&dir, &poses_taken, &r.heard())?)
        }
        None => None,
    };
    let report = match patch_report(&dir, &record, hosts, robots_record) {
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
        h.control.declare_verdict(exit);
        h.control
            .await_others_leaving(crate::hosts::per_host::VERDICT_TIMEOUT);
        h.close();
    }
    interrupted()?;
    Ok(Launched {
        exit,
        outputs: Some(Outputs { dir, _claim: out }),
    })
}

/// The reference, every vehicle in file order, and the monitor, with the quirks
/// the plan gives them (a slow start for any agent, a bad sample for a vehicle).
fn agent_specs<G: RunGroup>(s: &Scenario<G>, quirks: &[Quirk]) -> anyhow::Result<Vec<AgentSpec>> {
    let spec = |id: &str, role, parent| AgentSpec {
        id: id.to_string(),
        role,
        parent,
        misbehave: None,
        startup_delay_ms: 0,
    };
    // The monitor first: it opens a port for every agent (at 1024 agents, most of a
    // second of CPU), which then overlaps the start of the others instead of
    // following it. Then the tree, every parent before its children.
    let mut agents = vec![
        spec("monitor", Role::Monitor, None),
        spec("reference", Role::Reference, None),
    ];
    agents.extend(s.vehicles.iter().map(|v| {
        spec(
            &v.id,
            Role::Vehicle,
            Some(s.parent_id(v.parent).to_string()),
        )
    }));
    for q in quirks {
        let id = q.agent.as_str();
        match q.what {
            QuirkKind::SlowStart { ms } => {
                let agent = agents
                    .iter_mut()
                    .find(|a| a.id == id)
                    .ok_or_else(|| BadInput(format!("--misbehave {q}: {id:?} is not an agent")))?;
                agent.startup_delay_ms = ms;
            }
            QuirkKind::BadSample(bad) => {
                let agent = agents
                    .iter_mut()
                    .find(|a| a.id == id && a.role == Role::Vehicle)
                    .ok_or_else(|| BadInput(format!("--misbehave {q}: {id:?} is not a vehicle")))?;
                agent.misbehave = Some(bad);
            }
        }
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
    robots: Option<serde_json::Value>,
) -> anyhow::Result<Report> {
    let path = dir.join("report.json");
    let text = read_string(&path, &bounds::REPORT)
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
    // As JSON a number that is not finite would be null: refused before.
    check_finite(record, "report.supervision")?;
    report.supervision = Some(serde_json::to_value(record)?);
    report.hosts = hosts;
    report.robots = robots;
    report.rejudge();
    let text = report.to_json()?;
    write_atomic(&path, |w| w.write_all(text.as_bytes()))?;
    Ok(report)
}

/// A launch with ROS 2 robots in deterministic mode, or at another speed than the
/// robots' own (they move in wall-clock time), is refused.
fn refuse_robots_outside_realtime<G: RunGroup>(
    plan: &LaunchPlan,
    s: &Scenario<G>,
) -> Result<(), BadInput> {
    let ids: Vec<&str> = s.robots().map(|(_, v, _)| v.id.as_str()).collect();
    if ids.is_empty() {
        if plan.robots.take_poses {
            return Err(BadInput(format!(
                "{}: --ros2-take-poses is for scenarios with ROS 2 robots (a vehicle's ros2 key)",
                plan.scenario.display()
            )));
        }
        return Ok(());
    }
    let file = plan.scenario.display();
    if plan.mode != Mode::Realtime {
        return Err(BadInput(format!(
            "{file}: vehicles {} are ROS 2 robots (their ros2 key): a run with robots is a              realtime launch (--mode realtime); `formation simulate` runs the scenario with              their in-tree plants",
            ids.join(", ")
        )));
    }
    if plan.speed != 1.0 {
        return Err(BadInput(format!(
            "{file}: --speed {} with ROS 2 robots ({}): robots move in wall-clock time, so a              run with them runs at speed 1",
            plan.speed,
            ids.join(", ")
        )));
    }
    plan.robots
        .net
        .check()
        .map_err(|e| BadInput(format!("--ros2-listen: {e}")))
}

/// Every robot vehicle's record (`robots/<id>.json`, written by each vehicle at the
/// end of its loop), in file-name order, with what this launcher `heard` on its
/// robot's pose topic.
fn robot_records(dir: &Path, heard: &[(String, Heard)]) -> anyhow::Result<Vec<RobotRecord>> {
    let folder = formation_agents::ros2::record::dir(dir);
    let mut records = Vec::new();
    if let Ok(entries) = std::fs::read_dir(&folder) {
        let mut paths: Vec<PathBuf> = entries
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|x| x == "json"))
            .collect();
        paths.sort();
        for path in paths {
            let text = read_string(&path, &bounds::REPORT)
                .with_context(|| format!("cannot read {}", path.display()))?;
            let mut record: RobotRecord = serde_json::from_str(&text)
                .with_context(|| format!("{} is not a robot record", path.display()))?;
            if let Some((_, h)) = heard.iter().find(|(id, _)| *id == record.id) {
                record.heard = Some(h.clone());
            }
            records.push(record);
        }
    }
    Ok(records)
}

/// Each robot vehicle's pose ages (`robots/<id>.csv`, written by the vehicle) into
/// the run's `inputs.csv`, as its `pose_age_ns` column. A vehicle that wrote none
/// (it never finished its loop) leaves its rows empty.
fn add_pose_ages<G: RunGroup>(dir: &Path, s: &Scenario<G>) -> anyhow::Result<()> {
    let inputs = dir.join(formation_runtime::record::INPUTS_FILE);
    if !inputs.exists() {
        return Ok(());
    }
    let steps = s.steps_total + 1;
    let mut ages = formation_runtime::record::PoseAges::new();
    for (_, v, _) in s.robots() {
        let file = formation_agents::ros2::record::dir(dir).join(format!("{}.csv", v.id));
        if file.exists() {
            let read = formation_agents::ros2::record::read_step_ages(dir, &v.id, steps)?;
            ages.insert(v.id.clone(), read);
        }
    }
    formation_runtime::record::add_pose_ages(&inputs, &ages)?;
    Ok(())
}

/// One `plant-stale` fault per outage of a robot's poses.
fn stale_faults(records: &[RobotRecord]) -> Vec<crate::launch::records::FaultRecord> {
    use crate::launch::records::{FaultKind, FaultRecord, Outcome, Phase};
    records
        .iter()
        .flat_map(|r| {
            let last = r.outages.len().saturating_sub(1);
            r.outages.iter().enumerate().map(move |(i, o)| FaultRecord {
                kind: FaultKind::PlantStale,
                agent: r.id.clone(),
                phase: Phase::Running,
                at: Some(o.from_t),
                step: None,
                pid: r.pid,
                injected: false,
                detected_after_ms: None,
                recovered_after_ms: None,
                outcome: if i == last && r.stale_at_end {
                    Outcome::StaleToTheEnd
                } else {
                    Outcome::PosesReturned
                },
                duration_s: Some(o.duration_s),
                signalled_ns: None,
            })
        })
        .collect()
}

/// The `robots` part of the report: every robot vehicle's record, and which poses
/// were taken.
fn robots_report(
    dir: &Path,
    poses_taken: &[String],
    heard: &[(String, Heard)],
) -> anyhow::Result<serde_json::Value> {
    let records = robot_records(dir, heard)?;
    Ok(serde_json::json!({
        "measured": true,
        "poses_taken": poses_taken,
        "vehicles": records,
    }))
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
