//! The peer process: spawned by re-executing this binary, killed by pid if the row fails.

use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use anyhow::{Context, bail};
use formation_runtime::transport::RunNamespace;
use rustix::process::{Pid, Signal, kill_process};

use super::{Plan, Transport, Wait};

/// The spawned `formation bench-peer`; SIGKILLed (by its pid) and reaped on drop unless it
/// already exited.
pub struct Peer {
    child: Child,
}

impl Peer {
    pub fn spawn(
        ns: &RunNamespace,
        transport: Transport,
        wait: Wait,
        plan: &Plan,
    ) -> anyhow::Result<Peer> {
        Peer::spawn_with(ns, transport, wait, plan, &[])
    }

    /// As [`Peer::spawn`], with more arguments for the peer.
    pub fn spawn_with(
        ns: &RunNamespace,
        transport: Transport,
        wait: Wait,
        plan: &Plan,
        extra: &[&str],
    ) -> anyhow::Result<Peer> {
        let exe = std::env::current_exe().context("locating the formation executable")?;
        let child = Command::new(exe)
            .arg("bench-peer")
            .args(["--transport", transport.label()])
            .args(["--wait", wait.label()])
            .args(["--run", ns.id()])
            .args(["--count", &plan.count().to_string()])
            .args(["--spin-us", &plan.spin.as_micros().to_string()])
            .args(extra)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::inherit())
            .spawn()
            .context("spawning the bench peer")?;
        Ok(Peer { child })
    }

    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// Fails if the peer already exited (used while waiting for it to come up).
    pub fn check_alive(&mut self) -> anyhow::Result<()> {
        if let Some(status) = self.child.try_wait()? {
            bail!("bench peer exited early: {status}");
        }
        Ok(())
    }

    /// Waits for the peer's successful exit.
    pub fn finish(mut self, timeout: Duration) -> anyhow::Result<()> {
        let start = Instant::now();
        loop {
            if let Some(status) = self.child.try_wait()? {
                if !status.success() {
                    bail!("bench peer failed: {status}");
                }
                return Ok(());
            }
            if start.elapsed() > timeout {
                bail!("bench peer did not exit within {timeout:?}");
            }
            std::thread::sleep(Duration::from_millis(1));
        }
    }
}

impl Drop for Peer {
    fn drop(&mut self) {
        if let Ok(None) = self.child.try_wait() {
            // Our own child, not yet reaped (try_wait said so): the pid is still its.
            let _ = kill_process(Pid::from_child(&self.child), Signal::KILL);
        }
        let _ = self.child.wait();
    }
}

/// Polls `ready` every 100 us until it holds; fails after `timeout` or if the peer died.
pub fn wait_ready(
    peer: &mut Peer,
    timeout: Duration,
    what: &str,
    mut ready: impl FnMut() -> anyhow::Result<bool>,
) -> anyhow::Result<()> {
    let start = Instant::now();
    while !ready()? {
        peer.check_alive()?;
        if start.elapsed() > timeout {
            bail!("timed out after {timeout:?} waiting for {what}");
        }
        std::thread::sleep(Duration::from_micros(100));
    }
    Ok(())
}

/// A deadline check that reads the clock only every 1024 calls (cheap inside spin loops).
pub struct Deadline {
    end: Instant,
    calls: u32,
}

impl Deadline {
    pub fn after(timeout: Duration) -> Deadline {
        Deadline {
            end: Instant::now() + timeout,
            calls: 0,
        }
    }

    pub fn check(&mut self, what: &str) -> anyhow::Result<()> {
        self.calls = self.calls.wrapping_add(1);
        if self.calls % 1024 == 0 && Instant::now() > self.end {
            bail!("no {what} within the round-trip timeout");
        }
        Ok(())
    }

    /// Checks the clock now (for blocking loops, where each iteration is slow anyway).
    pub fn check_now(&self, what: &str) -> anyhow::Result<()> {
        if Instant::now() > self.end {
            bail!("no {what} within the round-trip timeout");
        }
        Ok(())
    }
}
