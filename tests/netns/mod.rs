//! Two test hosts on one machine, as if on separate machines: each host is a network
//! namespace and a private mount namespace with a tmpfs of its own on /dev/shm (a
//! network namespace alone shares /dev/shm, and iceoryx2 would connect the "hosts"
//! directly), the two joined by a veth pair on a private /30. Commands run in a host
//! through `nsenter` into a holder process that keeps the host's namespaces (and so
//! its /dev/shm) alive until the test ends, so that what a run left in a host's
//! /dev/shm can be checked after it exits ([`Host::seen`]).
//!
//! [`TestNet`] removes every namespace and interface it created when dropped (also
//! when the test panics); names carry the test process's pid and a counter, so
//! tests may run in parallel. Needs root: without it (or when `ip netns add`
//! fails) the test says why and passes vacuously, except under
//! `FORMATION_REQUIRE_NETNS=1` (set by `.ci/run`, which runs as root), where a
//! missing capability fails it (as in `tests/privileged`).

#![allow(dead_code)]

use std::ffi::OsStr;
use std::io::{BufRead, BufReader, Read};
use std::net::Ipv4Addr;
use std::os::unix::fs::MetadataExt;
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, ExitStatus, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Every namespace this harness creates is named `PREFIX<pid>-<n>-<host>`.
const PREFIX: &str = "formation-test-";

static COUNTER: AtomicU32 = AtomicU32::new(0);

/// One test host: its network namespace, its end of the link and the process that
/// holds its mount namespace (the one with the host's own /dev/shm).
pub struct Host {
    pub name: String,
    pub netns: String,
    /// Its end of the veth pair.
    pub dev: String,
    pub addr: Ipv4Addr,
    holder: Option<Child>,
    /// The holder (`cat`) ends when this closes, also if the test process dies.
    holder_stdin: Option<ChildStdin>,
}

impl Host {
    fn holder_pid(&self) -> u32 {
        self.holder.as_ref().map_or(0, Child::id)
    }

    /// `program` to run in this host (its network and mount namespaces): `nsenter`
    /// execs it, so the spawned child's pid is the program's. The working directory
    /// becomes `/` on entering the mount namespace: give absolute paths.
    pub fn command(&self, program: impl AsRef<OsStr>) -> Command {
        let mut c = Command::new("nsenter");
        c.arg(format!("--target={}", self.holder_pid()))
            .args(["--mount", "--net", "--"])
            .arg(program);
        c
    }

    /// `path` of this host's file system as seen from outside it (through
    /// `/proc/<holder>/root`): its /dev/shm is the host's own.
    pub fn seen(&self, path: &Path) -> PathBuf {
        let rel = path.strip_prefix("/").unwrap_or(path);
        PathBuf::from(format!("/proc/{}/root", self.holder_pid())).join(rel)
    }

    /// A Zenoh TCP endpoint on this host's address.
    pub fn tcp(&self, port: u16) -> String {
        format!("tcp/{}:{port}", self.addr)
    }

    /// A Zenoh TLS endpoint on this host's address.
    pub fn tls(&self, port: u16) -> String {
        format!("tls/{}:{port}", self.addr)
    }
}

/// Two hosts joined by a veth pair; dropping it removes both namespaces and the link.
pub struct TestNet {
    test: String,
    hosts: Vec<Host>,
}

fn required() -> bool {
    std::env::var("FORMATION_REQUIRE_NETNS").is_ok_and(|v| v == "1")
}

/// `ip ARGS...`, its stderr on failure.
fn ip(args: &[&str]) -> Result<(), String> {
    let out = Command::new("ip")
        .args(args)
        .stdin(Stdio::null())
        .output()
        .map_err(|e| format!("ip {}: {e}", args.join(" ")))?;
    if out.status.success() {
        Ok(())
    } else {
        Err(format!(
            "ip {}: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr).trim()
        ))
    }
}

fn netns_names() -> Vec<String> {
    let out = Command::new("ip")
        .args(["netns", "list"])
        .stdin(Stdio::null())
        .output();
    let text = out.map(|o| String::from_utf8_lossy(&o.stdout).into_owned());
    text.unwrap_or_default()
        .lines()
        .filter_map(|l| l.split_whitespace().next().map(str::to_owned))
        .collect()
}

/// Namespaces of this harness left by a test process that no longer lives (one
/// killed before its guard ran).
fn remove_stale() {
    for name in netns_names() {
        let Some(pid) = name
            .strip_prefix(PREFIX)
            .and_then(|rest| rest.split('-').next())
            .and_then(|p| p.parse::<u32>().ok())
        else {
            continue;
        };
        if !Path::new(&format!("/proc/{pid}")).exists() {
            let _ = ip(&["netns", "del", &name]);
        }
    }
}

impl TestNet {
    /// Hosts `names[0]` (10.213.X.1/30) and `names[1]` (10.213.X.2/30) joined by a
    /// veth pair, for test `test`. `None` when the machine does not allow it (the
    /// test then returns); a panic instead under `FORMATION_REQUIRE_NETNS=1`.
    pub fn new(test: &str, names: [&str; 2]) -> Option<TestNet> {
        let why = if rustix::process::geteuid().is_root() {
            remove_stale();
            let mut net = TestNet {
                test: test.to_owned(),
                hosts: Vec::new(),
            };
            match net.build(names) {
                Ok(()) => return Some(net),
                Err(e) => e,
            }
        } else {
            "needs root (ip netns add, unshare --mount)".to_owned()
        };
        assert!(
            !required(),
            "{test}: cannot create the test hosts but FORMATION_REQUIRE_NETNS=1: {why}"
        );
        eprintln!("{test}: skipped: cannot create test hosts in network namespaces: {why}");
        None
    }

    fn build(&mut self, names: [&str; 2]) -> Result<(), String> {
        let pid = std::process::id();
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        // Each pair of namespaces is a network of its own: the /30 never meets
        // another test's, X only keeps concurrent tests' addresses apart to the eye.
        let x = ((pid.wrapping_mul(31)).wrapping_add(n) % 254 + 1) as u8;
        for (k, host) in names.iter().enumerate() {
            let netns = format!("{PREFIX}{pid}-{n}-{host}");
            let dev = format!("fm{pid}-{n}{}", ['a', 'b'][k]);
            assert!(dev.len() <= 15, "interface name {dev} too long");
            ip(&["netns", "add", &netns])?;
            self.hosts.push(Host {
                name: (*host).to_owned(),
                netns,
                dev,
                addr: Ipv4Addr::new(10, 213, x, k as u8 + 1),
                holder: None,
                holder_stdin: None,
            });
        }
        let (a, b) = (&self.hosts[0], &self.hosts[1]);
        // Both ends are made inside their namespaces: nothing appears in the
        // machine's own `ip link`.
        ip(&[
            "link", "add", &a.dev, "netns", &a.netns, "type", "veth", "peer", "name", &b.dev,
            "netns", &b.netns,
        ])?;
        for h in &self.hosts {
            ip(&["-n", &h.netns, "link", "set", "lo", "up"])?;
            ip(&[
                "-n",
                &h.netns,
                "addr",
                "add",
                &format!("{}/30", h.addr),
                "dev",
                &h.dev,
            ])?;
            ip(&["-n", &h.netns, "link", "set", &h.dev, "up"])?;
        }
        for k in 0..self.hosts.len() {
            self.hold(k)?;
        }
        Ok(())
    }

    /// Starts host `k`'s holder: in its network namespace, a private mount namespace
    /// with a fresh tmpfs on /dev/shm, kept by `cat` reading a pipe of this process.
    fn hold(&mut self, k: usize) -> Result<(), String> {
        let netns = self.hosts[k].netns.clone();
        // `ip netns exec` and `unshare` (no --fork) exec, and so does `sh`: the
        // child's pid ends up being cat's.
        let mut child = Command::new("ip")
            .args(["netns", "exec", &netns])
            .args(["unshare", "--mount", "--propagation", "private"])
            .args([
                "sh",
                "-c",
                "mount -t tmpfs -o mode=1777 tmpfs /dev/shm && exec cat",
            ])
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| format!("starting the holder of {netns}: {e}"))?;
        let pid = child.id();
        let stdin = child.stdin.take();
        let began = Instant::now();
        loop {
            if let Ok(Some(status)) = child.try_wait() {
                let mut err = String::new();
                if let Some(mut e) = child.stderr.take() {
                    let _ = e.read_to_string(&mut err);
                }
                return Err(format!("the holder of {netns} ({status}): {}", err.trim()));
            }
            let cmdline = std::fs::read(format!("/proc/{pid}/cmdline")).unwrap_or_default();
            if cmdline == b"cat\0" {
                break;
            }
            if began.elapsed() > Duration::from_secs(10) {
                let _ = child.kill();
                let _ = child.wait();
                return Err(format!("the holder of {netns} did not start"));
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        let host = &mut self.hosts[k];
        host.holder = Some(child);
        host.holder_stdin = stdin;
        // The holder is in the host's network namespace and has /dev/shm of its own.
        let ino = |p: &str| std::fs::metadata(p).map(|m| (m.dev(), m.ino())).ok();
        let (ns, want) = (
            ino(&format!("/proc/{pid}/ns/net")),
            ino(&format!("/run/netns/{netns}")),
        );
        if ns.is_none() || ns != want {
            return Err(format!("the holder of {netns} is not in it"));
        }
        let dev = |p: &Path| std::fs::metadata(p).map(|m| m.dev()).ok();
        let shm = dev(&host.seen(Path::new("/dev/shm")));
        if shm.is_none() || shm == dev(Path::new("/dev/shm")) {
            return Err(format!("{netns} has no /dev/shm of its own"));
        }
        Ok(())
    }

    pub fn host(&self, name: &str) -> &Host {
        self.hosts
            .iter()
            .find(|h| h.name == name)
            .unwrap_or_else(|| panic!("{}: no test host {name}", self.test))
    }

    /// Sets `name`'s end of the link down (the other end loses its carrier).
    /// `formation certs` for alpha and bravo, with their addresses, into `out`.
    pub fn certs(&self, out: &Path) -> PathBuf {
        let ip = |h: &str| format!("{h}={}", self.host(h).addr);
        let (a, b) = (ip("alpha"), ip("bravo"));
        let made = crate::common::formation(&[
            "certs",
            "--hosts",
            "alpha,bravo",
            "--ip",
            &a,
            "--ip",
            &b,
            "--out",
            out.to_str().unwrap(),
        ]);
        let said = String::from_utf8_lossy(&made.stderr);
        assert_eq!(made.status.code(), Some(0), "{said}");
        out.to_path_buf()
    }

    pub fn link_down(&self, name: &str) {
        let h = self.host(name);
        ip(&["-n", &h.netns, "link", "set", &h.dev, "down"]).unwrap_or_else(|e| panic!("{e}"));
    }

    pub fn link_up(&self, name: &str) {
        let h = self.host(name);
        ip(&["-n", &h.netns, "link", "set", &h.dev, "up"]).unwrap_or_else(|e| panic!("{e}"));
    }
}

impl Drop for TestNet {
    fn drop(&mut self) {
        let mut failed = Vec::new();
        for h in &mut self.hosts {
            h.holder_stdin.take();
            if let Some(mut holder) = h.holder.take() {
                // SIGKILL to the holder this harness started and has not reaped.
                let _ = holder.kill();
                let _ = holder.wait();
            }
        }
        if let Some(a) = self.hosts.first() {
            // Deleting one end deletes the pair (a namespace's deletion would too).
            let _ = ip(&["-n", &a.netns, "link", "del", &a.dev]);
        }
        for h in &self.hosts {
            if let Err(e) = ip(&["netns", "del", &h.netns]) {
                failed.push(e);
            }
        }
        let left: Vec<String> = netns_names()
            .into_iter()
            .filter(|n| self.hosts.iter().any(|h| h.netns == *n))
            .collect();
        if !left.is_empty() {
            failed.push(format!("still there: {left:?}"));
        }
        if !failed.is_empty() {
            let text = format!(
                "{}: removing the test hosts: {}",
                self.test,
                failed.join("; ")
            );
            if std::thread::panicking() {
                eprintln!("{text}");
            } else {
                panic!("{text}");
            }
        }
    }
}

/// stderr lines as they come, each with the instant it was read.
type Lines = Arc<(Mutex<Vec<(Instant, String)>>, Condvar)>;

/// A process started in a test host, its stderr read line by line as it comes (with
/// the instant of each line) and its stdout collected. Killed (SIGKILL) and reaped
/// when dropped before [`HostProcess::finish`].
pub struct HostProcess {
    child: Option<Child>,
    pub pid: u32,
    pub started: Instant,
    lines: Lines,
    stderr: Option<JoinHandle<()>>,
    stdout: Option<JoinHandle<String>>,
}

/// How a [`HostProcess`] ended.
pub struct Finished {
    pub status: ExitStatus,
    /// The exit code, -1 when a signal ended it.
    pub code: i32,
    pub stdout: String,
    pub stderr: String,
    pub lines: Vec<(Instant, String)>,
    /// When the wait for it returned.
    pub ended: Instant,
    pub wall: Duration,
}

impl Finished {
    /// The signal that ended it, if one did.
    pub fn signal(&self) -> Option<i32> {
        self.status.signal()
    }
}

impl HostProcess {
    /// Spawns `cmd` (from [`Host::command`]) with stdin closed and both outputs read.
    pub fn spawn(mut cmd: Command) -> HostProcess {
        let mut child = cmd
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("starting a process in a test host");
        let started = Instant::now();
        let pid = child.id();
        let lines: Lines = Arc::new((Mutex::new(Vec::new()), Condvar::new()));
        let err = child.stderr.take().expect("stderr piped");
        let sink = Arc::clone(&lines);
        let stderr = std::thread::spawn(move || {
            for line in BufReader::new(err).lines() {
                let Ok(line) = line else { break };
                let (lock, cv) = &*sink;
                lock.lock().unwrap().push((Instant::now(), line));
                cv.notify_all();
            }
        });
        let mut out = child.stdout.take().expect("stdout piped");
        let stdout = std::thread::spawn(move || {
            let mut text = String::new();
            let _ = out.read_to_string(&mut text);
            text
        });
        HostProcess {
            child: Some(child),
            pid,
            started,
            lines,
            stderr: Some(stderr),
            stdout: Some(stdout),
        }
    }

    /// The first stderr line that `want` accepts, with when it was read; `None` if
    /// none came within `timeout`.
    pub fn wait_line(
        &self,
        timeout: Duration,
        want: impl Fn(&str) -> bool,
    ) -> Option<(Instant, String)> {
        let deadline = Instant::now() + timeout;
        let (lock, cv) = &*self.lines;
        let mut lines = lock.lock().unwrap();
        loop {
            if let Some(found) = lines.iter().find(|(_, l)| want(l)) {
                return Some(found.clone());
            }
            let now = Instant::now();
            if now >= deadline {
                return None;
            }
            lines = cv.wait_timeout(lines, deadline - now).unwrap().0;
        }
    }

    /// Every stderr line read so far (for a failure's message).
    pub fn so_far(&self) -> String {
        let lines = self.lines.0.lock().unwrap();
        lines
            .iter()
            .map(|(_, l)| l.as_str())
            .collect::<Vec<_>>()
            .join("\n")
    }

    /// SIGKILL, after checking that the pid is still `program`'s (`nsenter` exec'd
    /// it) and not reaped; returns when it was sent.
    pub fn sigkill(&mut self, program: &str) -> Instant {
        let child = self.child.as_mut().expect("not finished");
        assert!(
            child.try_wait().expect("try_wait").is_none(),
            "pid {} already exited",
            self.pid
        );
        let cmdline = std::fs::read(format!("/proc/{}/cmdline", self.pid)).unwrap_or_default();
        let argv0 = cmdline.split(|b| *b == 0).next().unwrap_or_default();
        assert_eq!(
            String::from_utf8_lossy(argv0),
            program,
            "pid {} runs something else",
            self.pid
        );
        child.kill().expect("SIGKILL");
        Instant::now()
    }

    /// Waits for the end, then for both outputs.
    pub fn finish(mut self) -> Finished {
        let status = self
            .child
            .take()
            .expect("not finished")
            .wait()
            .expect("waiting for a process in a test host");
        let ended = Instant::now();
        if let Some(t) = self.stderr.take() {
            let _ = t.join();
        }
        let stdout = self
            .stdout
            .take()
            .and_then(|t| t.join().ok())
            .unwrap_or_default();
        let lines = self.lines.0.lock().unwrap().clone();
        let stderr = lines
            .iter()
            .map(|(_, l)| l.as_str())
            .collect::<Vec<_>>()
            .join("\n");
        Finished {
            code: status.code().unwrap_or(-1),
            status,
            stdout,
            stderr,
            lines,
            ended,
            wall: ended - self.started,
        }
    }
}

impl Drop for HostProcess {
    fn drop(&mut self) {
        if let Some(mut child) = self.child.take() {
            // SIGKILL to the process this test started and has not reaped (a
            // launcher's agents die with it).
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}
