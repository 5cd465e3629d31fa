//! `formation launch SCENARIO` on a scenario with hosts: every host on this machine,
//! one launcher process per host (each with its own iceoryx2 namespace, so no edge
//! can shortcut through local shared memory), joined by Zenoh over loopback with
//! explicit endpoints and multicast scouting off, and secured as a run across
//! machines is: mutual TLS with a CA and host certificates made for this run alone
//! (in `DIR/tls/`, readable by this user only, the CA's key thrown away once
//! they are signed, the folder removed at the end), so that no other user of the
//! machine can join it. The monitor's host's outputs are moved to `DIR`; each host's
//! own files stay in `DIR/hosts/<name>/`.

use crate::exit::Exit;
use crate::launch::interrupt;
use crate::launch::plan::LaunchPlan;
use crate::out_dir::{self, OutDir};
use crate::tls::make::{CertRequest, make};
use anyhow::Context;
use formation_runtime::RunGroup;
use formation_runtime::record::PLANT_FILE;
use formation_runtime::scenario::{Agent, Scenario};
use std::io::{BufRead, BufReader, Write};
use std::os::unix::process::CommandExt;

use std::process::{Child, Command, Stdio};
use std::time::Duration;

/// The monitor's outputs, moved from its host's folder to the run's.
const OUTPUTS: [&str; 7] = [
    "report.json",
    "trajectory.csv",
    PLANT_FILE,
    "plane.svg",
    "states.svg",
    "error.svg",
    "scenario.toml",
];

pub fn run<G: RunGroup>(plan: &LaunchPlan, s: &Scenario<G>) -> anyhow::Result<Exit> {
    let dir = out_dir::resolve(plan.out.as_deref(), &s.name);
    let out = OutDir::claim(&dir)?;
    let hosts = s.placement.hosts().to_vec();
    let ports = super::ports::free_loopback_ports(hosts.len())?;
    // A name of its own: two such runs of one scenario never meet (they do not
    // share endpoints either).
    let run_name = format!("{}-{}", out_dir::safe_name(&s.name), std::process::id());
    let exe = std::env::current_exe().context("cannot find the formation executable")?;
    // `--insecure`: plain TCP on loopback, no certificates (README, "Security").
    let tls = if plan.net.insecure {
        None
    } else {
        Some(Ephemeral::make(&dir.join("tls"), &hosts)?)
    };
    let protocol = if tls.is_some() { "tls" } else { "tcp" };
    let mut children: Vec<(String, Child)> = Vec::new();
    let mut readers = Vec::new();
    for (i, host) in hosts.iter().enumerate() {
        let host_dir = dir.join("hosts").join(host);
        let mut c = Command::new(&exe);
        c.arg("launch")
            .arg(&plan.scenario)
            .args(["--host", host, "--run", &run_name])
            .args(["--listen", &endpoint(protocol, ports[i])])
            .arg("--out")
            .arg(&host_dir)
            .args(["--mode", plan.mode.name()])
            .args(["--speed", &plan.speed.to_string()])
            .args(["--observers", &plan.observers.to_string()])
            .args(["--join-timeout", &plan.net.join_timeout.to_string()])
            .args(["--with-parent", &std::process::id().to_string()]);
        match &tls {
            Some(tls) => c.arg("--tls").arg(&tls.dir),
            None => c.arg("--insecure"),
        };
        if let Some(p) = plan.rt_priority {
            c.args(["--rt-priority", &p.to_string()]);
        }
        // Each host reaches the hosts before it; gossip does the rest.
        for &p in &ports[..i] {
            c.args(["--connect", &endpoint(protocol, p)]);
        }
        // The command line's faults go to one host, which hands them to the others.
        if i == 0 {
            for k in &plan.faults.kill {
                c.args(["--kill", k]);
            }
            for st in &plan.faults.stop {
                c.args(["--stop", st]);
            }
            if let Some((n, seed)) = plan.faults.chaos {
                c.args(["--chaos", &n.to_string(), "--seed", &seed.to_string()]);
            }
        }
        for q in &plan.quirks {
            c.args(["--misbehave", &q.to_string()]);
        }
        let mut child = c
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .process_group(0)
            .spawn()
            .with_context(|| format!("cannot start the launcher of host {host}"))?;
        if let (Some(o), Some(e)) = (child.stdout.take(), child.stderr.take()) {
            readers.push(relay(host, o, false));
            readers.push(relay(host, e, true));
        }
        children.push((host.clone(), child));
    }
    let list: Vec<String> = children
        .iter()
        .map(|(h, c)| format!("{h} (pid {})", c.id()))
        .collect();
    eprintln!(
        "formation: {} hosts on this machine: {} -> {}",
        hosts.len(),
        list.join(", "),
        dir.join("hosts").display()
    );
    let codes = wait_all(&mut children);
    for r in readers {
        let _ = r.join();
    }
    drop(tls);
    let monitor_host = s.host_of(Agent::Monitor);
    let from = dir.join("hosts").join(monitor_host);
    for name in OUTPUTS {
        if from.join(name).exists() {
            std::fs::rename(from.join(name), dir.join(name))
                .with_context(|| format!("moving {name} to {}", dir.display()))?;
        }
    }
    out.still_there()?;
    if let Some(signal) = interrupt::received() {
        anyhow::bail!("interrupted by {}", interrupt::name(signal));
    }
    let described: Vec<String> = hosts
        .iter()
        .zip(&codes)
        .map(|(h, c)| {
            format!(
                "{h} {}",
                c.map_or("killed".to_string(), |c| format!("exit {c}"))
            )
        })
        .collect();
    println!(
        "hosts: {}; outputs in {}",
        described.join(", "),
        dir.display()
    );
    // Every host exits with the run's code; if they disagree, the worst counts.
    let worst = codes.iter().map(|c| c.unwrap_or(3)).max().unwrap_or(3);
    if worst == 2 {
        let hosts = failed(&hosts, &codes).join(", ");
        return Err(crate::exit::BadInput(format!("host(s) {hosts} refused the run")).into());
    }
    if worst > 2 {
        anyhow::bail!(
            "the run failed on host(s) {}",
            failed(&hosts, &codes).join(", ")
        );
    }
    Ok(Exit::from_code(worst))
}

fn failed(hosts: &[String], codes: &[Option<i32>]) -> Vec<String> {
    hosts
        .iter()
        .zip(codes)
        .filter(|(_, c)| c.is_none_or(|c| c >= 2))
        .map(|(h, _)| h.clone())
        .collect()
}

fn endpoint(protocol: &str, port: u16) -> String {
    format!("{protocol}/127.0.0.1:{port}")
}

/// The certificates of one local run, removed with it.
struct Ephemeral {
    dir: std::path::PathBuf,
}

impl Ephemeral {
    fn make(dir: &std::path::Path, hosts: &[String]) -> anyhow::Result<Ephemeral> {
        use std::os::unix::fs::DirBuilderExt;
        std::fs::DirBuilder::new()
            .recursive(true)
            .mode(0o700)
            .create(dir)
            .with_context(|| format!("creating {}", dir.display()))?;
        let made = Ephemeral {
            dir: dir.to_path_buf(),
        };
        let request = CertRequest {
            hosts: hosts.to_vec(),
            ips: Vec::new(),
            days: 1,
        };
        make(dir, &request)?;
        // Nothing else is ever signed for this run.
        std::fs::remove_file(dir.join(crate::tls::files::CA_KEY))
            .with_context(|| format!("removing the CA's key from {}", dir.display()))?;
        Ok(made)
    }
}

impl Drop for Ephemeral {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// Copies a host launcher's output to ours, each line prefixed with its host.
fn relay(
    host: &str,
    from: impl std::io::Read + Send + 'static,
    to_stderr: bool,
) -> std::thread::JoinHandle<()> {
    let prefix = format!("[{host}] ");
    std::thread::spawn(move || {
        for line in BufReader::new(from).lines() {
            let Ok(line) = line else { break };
            let _ = if to_stderr {
                writeln!(std::io::stderr(), "{prefix}{line}")
            } else {
                writeln!(std::io::stdout(), "{prefix}{line}")
            };
        }
    })
}

/// Waits for every host launcher; on a signal to us, SIGTERMs each (by pid), which
/// ends its part of the run cleanly. Their exit codes (None: killed by a signal).
fn wait_all(children: &mut [(String, Child)]) -> Vec<Option<i32>> {
    let mut codes: Vec<Option<Option<i32>>> = vec![None; children.len()];
    let mut forwarded = false;
    while codes.iter().any(Option::is_none) {
        if interrupt::received().is_some() && !forwarded {
            forwarded = true;
            for (i, (_, child)) in children.iter().enumerate() {
                if codes[i].is_none() {
                    if let Some(pid) = rustix::process::Pid::from_raw(child.id() as i32) {
                        let _ = rustix::process::kill_process(pid, rustix::process::Signal::TERM);
                    }
                }
            }
        }
        for (i, (_, child)) in children.iter_mut().enumerate() {
            if codes[i].is_none() {
                if let Ok(Some(status)) = child.try_wait() {
                    codes[i] = Some(status.code());
                }
            }
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    codes.into_iter().map(Option::flatten).collect()
}
