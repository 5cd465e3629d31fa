//! The CPU floor of `bench tree`: the same processes as the launch (reference,
//! vehicles, monitor), on the same tree, each doing per tick one wake-up and one
//! iceoryx2 publish and nothing else ([`agent`]), paced at the same period; spawned
//! as `formation bench-floor-agent` processes in a namespace of their own, claimed
//! and owner-only like a launch's, wiped afterwards. Their CPU records are read the
//! same way as the launch's; beside them, the ages of the samples each took.
//!
//! [`measure_pipeline`] runs the deterministic pipeline's floor of `bench throughput`
//! the same way: the same processes passing batches on as fast as they can
//! ([`agent`]'s `--pipeline`), started at the broadcast itself as a deterministic
//! launch is.

pub mod agent;

use std::io::{BufRead, BufReader, Write};
use std::path::Path;
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};
use std::time::{Duration, Instant};

use anyhow::{Context, bail};
use formation_agents::cpu::{CpuRecord, read_records};
use formation_agents::protocol::{AgentLine, Order};
use formation_agents::topology::agents;
use formation_runtime::lie::Se2;
use formation_runtime::scenario::{MONITOR, Scenario};
use formation_runtime::transport::RunNamespace;
use rustix::process::{Pid, Signal, kill_process};

use super::super::throughput::tempdir;

/// How far ahead of "all ready" the start instant is set.
const START_MARGIN: Duration = Duration::from_millis(50);
/// How long past the last tick the processes may take to exit.
const EXIT_GRACE: Duration = Duration::from_secs(30);

/// The spawned floor processes; each still running is SIGKILLed (by its pid) and
/// reaped on drop.
struct Floor {
    children: Vec<Child>,
}

impl Drop for Floor {
    fn drop(&mut self) {
        for child in &mut self.children {
            if let Ok(None) = child.try_wait() {
                // Our own child, not yet reaped (try_wait said so): the pid is still its.
                let _ = kill_process(Pid::from_child(child), Signal::KILL);
            }
            let _ = child.wait();
        }
    }
}

/// Which floor the processes run.
#[derive(Debug, Clone, Copy)]
enum Kind {
    /// `bench tree`'s: one wake-up and one publish per tick of `period_ns`.
    Ticks {
        period_ns: f64,
        rt_priority: Option<u8>,
        wake: agent::Wake,
    },
    /// `bench throughput`'s: the deterministic pipeline, batches passed on; with
    /// `journal`, each written to its journal first, as a launch's agents do.
    Pipeline { journal: bool },
}

/// Runs the floor of scenario `s` (its file text `text`) at `period_ns`, its
/// processes woken by `wake`, and returns the CPU records of its processes and the
/// ages of the samples they took.
pub fn measure(
    exe: &Path,
    label: &str,
    s: &Scenario<Se2>,
    text: &str,
    period_ns: f64,
    rt_priority: Option<u8>,
    wake: agent::Wake,
) -> anyhow::Result<(Vec<CpuRecord>, Vec<agent::FloorAges>)> {
    let kind = Kind::Ticks {
        period_ns,
        rt_priority,
        wake,
    };
    in_namespace(exe, label, s, text, kind, |out| {
        Ok((read_records(out)?, agent::read_ages(out)?))
    })
}

/// Runs the deterministic pipeline's floor of scenario `s` (with `journal`, every
/// batch written to the process's journal before it is published, the write-ahead
/// of a launch) and returns the CPU records of its processes and when its monitor
/// place had every state, and how many states its journals hold (0 without).
pub fn measure_pipeline(
    exe: &Path,
    label: &str,
    s: &Scenario<Se2>,
    text: &str,
    journal: bool,
) -> anyhow::Result<(Vec<CpuRecord>, agent::PipelineEnd, u64)> {
    in_namespace(exe, label, s, text, Kind::Pipeline { journal }, |out| {
        Ok((
            read_records(out)?,
            agent::read_pipeline_end(out)?,
            journaled_states(&out.join("journal"))?,
        ))
    })
}

/// The states in the journals of folder `dir` (0 if there is none).
fn journaled_states(dir: &Path) -> anyhow::Result<u64> {
    let entries = match std::fs::read_dir(dir) {
        Ok(entries) => entries,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(0),
        Err(e) => return Err(e).with_context(|| format!("reading {}", dir.display())),
    };
    let record = std::mem::size_of::<formation_runtime::transport::StateMsg>() as u64;
    let mut states = 0;
    for entry in entries {
        let entry = entry.with_context(|| format!("reading {}", dir.display()))?;
        states += entry.metadata()?.len() / record;
    }
    Ok(states)
}

/// Runs the floor processes of `kind` in a fresh namespace of their own (claimed,
/// owner-only, wiped afterwards) and a temp folder, then reads their outputs.
fn in_namespace<T>(
    exe: &Path,
    label: &str,
    s: &Scenario<Se2>,
    text: &str,
    kind: Kind,
    read: impl FnOnce(&Path) -> anyhow::Result<T>,
) -> anyhow::Result<T> {
    let tmp = tempdir::new(&format!("floor-{label}"))?;
    let file = tmp.path().join("scenario.toml");
    std::fs::write(&file, text).with_context(|| format!("cannot write {}", file.display()))?;
    let out = tmp.path().join("out");
    let ns = RunNamespace::fresh();
    let claim = ns.claim()?;
    let result = ns
        .secure_shared_memory()
        .map_err(anyhow::Error::from)
        .and_then(|()| run(exe, &ns, s, &file, &out, kind));
    // Every process is gone here (exited, or killed by the guard): clean up after them.
    let cleanup = ns
        .remove_dead_nodes()
        .and_then(|_| ns.wipe())
        .with_context(|| format!("cleaning up floor run {}", ns.id()));
    ns.release(claim);
    result?;
    cleanup?;
    read(&out)
}

fn run(
    exe: &Path,
    ns: &RunNamespace,
    s: &Scenario<Se2>,
    file: &Path,
    out: &Path,
    kind: Kind,
) -> anyhow::Result<()> {
    let ids: Vec<&str> = agents(s)
        .map(|a| s.parent_id(a))
        .chain(std::iter::once(MONITOR))
        .collect();
    let mut floor = Floor {
        children: Vec::new(),
    };
    let mut pipes: Vec<(ChildStdin, BufReader<ChildStdout>)> = Vec::new();
    for id in &ids {
        let mut command = Command::new(exe);
        command.arg("bench-floor-agent");
        let period_ns = match kind {
            Kind::Ticks {
                period_ns,
                rt_priority,
                wake,
            } => {
                // As in the launch: the monitor stays an ordinary process.
                if let (Some(p), false) = (rt_priority, *id == MONITOR) {
                    command.args(["--rt-priority", &p.to_string()]);
                }
                command.args(["--wake", wake.name()]);
                period_ns
            }
            Kind::Pipeline { journal } => {
                command.arg("--pipeline");
                if journal {
                    command.arg("--journal");
                }
                0.0
            }
        };
        let mut child = command
            .args(["--run", ns.id(), "--id", id])
            .arg("--scenario")
            .arg(file)
            .arg("--out")
            .arg(out)
            .args(["--period-ns", &(period_ns as u64).to_string()])
            .args(["--bench-pid", &std::process::id().to_string()])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .with_context(|| format!("spawning the floor process {id}"))?;
        let (Some(stdin), Some(stdout)) = (child.stdin.take(), child.stdout.take()) else {
            bail!("the floor process {id} has no pipes");
        };
        floor.children.push(child);
        pipes.push((stdin, BufReader::new(stdout)));
    }
    // A process that fails before `ready` closes its stdout: the read ends.
    for ((_, stdout), id) in pipes.iter_mut().zip(&ids) {
        let mut line = String::new();
        stdout
            .read_line(&mut line)
            .with_context(|| format!("reading `ready` of floor process {id}"))?;
        if line.trim().parse() != Ok(AgentLine::Ready) {
            bail!("floor process {id} did not say ready (said {line:?})");
        }
    }
    // A deterministic launch starts at the broadcast itself; a realtime one a margin on.
    let (margin, run_ns) = match kind {
        Kind::Ticks { period_ns, .. } => (START_MARGIN, period_ns * (s.steps_total + 1) as f64),
        // Its processes give up by themselves 30 s after their last state.
        Kind::Pipeline { .. } => (Duration::ZERO, 600e9),
    };
    let start_ns = formation_runtime::transport::monotonic_ns() + margin.as_nanos() as u64;
    for ((stdin, _), id) in pipes.iter_mut().zip(&ids) {
        // One write per line (see the supervisor's `send`).
        stdin
            .write_all(format!("{}\n", Order::<Se2>::Start(start_ns)).as_bytes())
            .and_then(|()| stdin.flush())
            .with_context(|| format!("starting floor process {id}"))?;
    }
    let deadline = Instant::now() + Duration::from_nanos(run_ns as u64) + margin + EXIT_GRACE;
    if let Kind::Pipeline { .. } = kind {
        // The monitor's place (the last process) first; then the others may go.
        let last = floor.children.len() - 1;
        wait_exit(&mut floor.children[last], MONITOR, deadline)?;
        for ((stdin, _), id) in pipes.iter_mut().zip(&ids).take(last) {
            stdin
                .write_all(format!("{}\n", Order::<Se2>::Finish).as_bytes())
                .and_then(|()| stdin.flush())
                .with_context(|| format!("finishing floor process {id}"))?;
        }
    }
    for (child, id) in floor.children.iter_mut().zip(&ids) {
        wait_exit(child, id, deadline)?;
    }
    Ok(())
}

/// Waits for floor process `id` to exit successfully, until `deadline`.
fn wait_exit(child: &mut Child, id: &str, deadline: Instant) -> anyhow::Result<()> {
    loop {
        if let Some(status) = child.try_wait()? {
            if !status.success() {
                bail!("floor process {id} failed: {status}");
            }
            return Ok(());
        }
        if Instant::now() > deadline {
            bail!("floor process {id} did not finish in time");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}
