//! The control plane of a multi-host run, between the hosts' launchers: one Zenoh
//! session per launcher, and the run's state as liveliness tokens (see
//! `formation_runtime::transport::RunKeys`), which late joiners see (history) and
//! which vanish with their session, so that a lost host is noticed by everyone.
//!
//! Join: every launcher declares `host/<name>/<scenario hash>`; the run goes on when
//! every host of the scenario has joined with the same hash. Start: each host says
//! `ready/<name>` when its agents are; the reference's host then declares
//! `start/<CLOCK_REALTIME ns>`. End: the monitor's host declares `released` when the
//! record is complete and `verdict/<exit code>` when the report is judged. Besides
//! the tokens, each host serves two typed messages as JSON (`super::messages`): the
//! faults of its command line (`faults/<host>`) and, at the end, its record
//! (`record/<host>`).

use super::messages::{GatewayEndpoints, HostRecord};
use crate::exit::Exit;
use crate::launch::coordinator::{Coordinator, Trouble};
use crate::launch::faults::CliFaults;
use formation_runtime::transport::{
    RunKeys, Said, Token, realtime_minus_monotonic_ns, realtime_ns,
};
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::collections::{BTreeMap, BTreeSet};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant};
use zenoh::Wait as _;
use zenoh::sample::SampleKind;

/// Why a host has no verdict of the monitor's host.
#[derive(Debug, thiserror::Error)]
pub enum VerdictError {
    /// Another host gave up, left, or was lost.
    #[error("{0}")]
    Trouble(Trouble),
    #[error("no verdict from host {host} within {timeout:?}")]
    Silent { host: String, timeout: Duration },
    #[error("interrupted by {0}")]
    Interrupted(String),
}

/// Realtime across hosts: how far ahead of "all ready" the start instant is set.
pub const NET_START_MARGIN: Duration = Duration::from_millis(300);

/// What this launcher has seen of the run.
#[derive(Debug, Default, Clone)]
pub struct Seen {
    /// Live hosts and the hash of their scenario.
    pub hosts: BTreeMap<String, u64>,
    /// Hosts that joined and have since vanished.
    pub lost: BTreeSet<String>,
    pub ready: BTreeSet<String>,
    pub start: Option<u64>,
    pub released: bool,
    /// The monitor's host's verdict (a code other than the documented ones is a
    /// runtime failure).
    pub verdict: Option<Exit>,
    pub aborted: BTreeSet<String>,
    /// Planned faults injected (by index).
    pub faults: BTreeSet<usize>,
    /// Tokens refused: a host that is not the scenario's, or a token that only
    /// another host's role may declare (a start not from the reference's host, a
    /// release or a verdict not from the monitor's host, a code that is not an exit
    /// code).
    pub refused: u64,
}

/// Who may say what on the control plane: the scenario's hosts, the reference's host
/// (which declares the start) and the monitor's host (the release and the verdict).
#[derive(Debug, Clone)]
struct Roles {
    hosts: Vec<String>,
    monitor: String,
}

impl Roles {
    fn reference(&self) -> &str {
        &self.hosts[0]
    }

    /// Whether `said` comes from a host that may declare it.
    fn allows(&self, said: &Said) -> bool {
        if !self.hosts.contains(&said.host) {
            return false;
        }
        match said.token {
            Token::Start(_) => said.host == self.reference(),
            Token::Released => said.host == self.monitor,
            Token::Verdict(code) => said.host == self.monitor && (0..=3).contains(&code),
            Token::Host { .. } | Token::Gateway | Token::Ready | Token::Abort | Token::Fault(_) => {
                true
            }
        }
    }
}

/// Why a host could not join.
#[derive(Debug, thiserror::Error)]
pub enum JoinError {
    #[error("host {host} runs another scenario (its hash {theirs:016x}, this one's {ours:016x})")]
    OtherScenario {
        host: String,
        theirs: u64,
        ours: u64,
    },
    #[error("hosts {} did not join within {waited:?}", missing.join(", "))]
    Missing {
        missing: Vec<String>,
        waited: Duration,
    },
    #[error("another launcher already runs host {0} in this run")]
    Duplicate(String),
    #[error("{0}")]
    Network(String),
}

pub struct Control {
    pub session: zenoh::Session,
    keys: RunKeys,
    host: String,
    /// The hosts of the scenario; the first is the reference's.
    hosts: Vec<String>,
    monitor_host: String,
    seen: Arc<Mutex<Seen>>,
    tokens: Vec<zenoh::liveliness::LivelinessToken>,
    _watch: zenoh::pubsub::Subscriber<()>,
    _clock: zenoh::query::Queryable<()>,
    /// CLOCK_REALTIME of each other host minus this one's (ns) and the round trip.
    pub clocks: Vec<ClockSample>,
    complete: bool,
    said_ready: bool,
    offered: Option<zenoh::query::Queryable<()>>,
    offered_faults: Option<zenoh::query::Queryable<()>>,
    offered_endpoints: Option<zenoh::query::Queryable<()>>,
}

/// A clock offset measured at join.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ClockSample {
    pub host: String,
    pub clock_offset_ns: i64,
    pub round_trip_ns: u64,
}

fn net(what: &str, e: impl std::fmt::Display) -> JoinError {
    JoinError::Network(format!("{what}: {e}"))
}

impl Control {
    /// Opens the session, declares this host, and watches the run's tokens.
    pub fn open(
        session: zenoh::Session,
        keys: RunKeys,
        host: &str,
        hosts: Vec<String>,
        monitor_host: &str,
        scenario_hash: u64,
    ) -> Result<Control, JoinError> {
        let seen = Arc::new(Mutex::new(Seen::default()));
        let roles = Roles {
            hosts: hosts.clone(),
            monitor: monitor_host.to_owned(),
        };
        let watch = {
            let (seen, keys) = (seen.clone(), keys.clone());
            session
                .liveliness()
                .declare_subscriber(keys.all())
                .history(true)
                .callback(move |sample| {
                    let live = sample.kind() == SampleKind::Put;
                    let mut seen = lock(&seen);
                    match keys.parse(sample.key_expr().as_str()) {
                        Some(said) if roles.allows(&said) => note(&mut seen, said, live),
                        // Refused once, when declared (not again when it vanishes).
                        _ if !live => {}
                        _ => seen.refused += 1,
                    }
                })
                .wait()
                .map_err(|e| net("watching the run's hosts", e))?
        };
        let clock = session
            .declare_queryable(keys.clock(host))
            .callback(|query| {
                let now = realtime_ns().to_le_bytes().to_vec();
                let _ = query.reply(query.key_expr().clone(), now).wait();
            })
            .wait()
            .map_err(|e| net("declaring the clock", e))?;
        let mut control = Control {
            session,
            keys,
            host: host.to_owned(),
            hosts,
            monitor_host: monitor_host.to_owned(),
            seen,
            tokens: Vec::new(),
            _watch: watch,
            _clock: clock,
            clocks: Vec::new(),
            complete: false,
            said_ready: false,
            offered: None,
            offered_faults: None,
            offered_endpoints: None,
        };
        if lock(&control.seen).hosts.contains_key(host) {
            return Err(JoinError::Duplicate(host.to_owned()));
        }
        let key = control.keys.host(host, scenario_hash);
        control.declare(&key)?;
        Ok(control)
    }

    fn declare(&mut self, key: &str) -> Result<(), JoinError> {
        let token = self
            .session
            .liveliness()
            .declare_token(key.to_owned())
            .wait()
            .map_err(|e| net(key, e))?;
        self.tokens.push(token);
        Ok(())
    }

    pub fn seen(&self) -> Seen {
        lock(&self.seen).clone()
    }

    /// Waits until every host has joined with the same scenario.
    pub fn await_hosts(&self, hash: u64, timeout: Duration) -> Result<(), JoinError> {
        let began = Instant::now();
        loop {
            let seen = self.seen();
            if let Some((host, &theirs)) = seen.hosts.iter().find(|(_, h)| **h != hash) {
                return Err(JoinError::OtherScenario {
                    host: host.clone(),
                    theirs,
                    ours: hash,
                });
            }
            let missing: Vec<String> = self
                .hosts
                .iter()
                .filter(|h| !seen.hosts.contains_key(*h))
                .cloned()
                .collect();
            if missing.is_empty() {
                return Ok(());
            }
            if began.elapsed() >= timeout {
                return Err(JoinError::Missing {
                    missing,
                    waited: timeout,
                });
            }
            if crate::launch::interrupt::received().is_some() {
                return Err(JoinError::Network("interrupted while joining".into()));
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    /// Measures every other host's clock against this one's (the best of a few
    /// NTP-style exchanges: the offset of the one with the shortest round trip).
    pub fn measure_clocks(&mut self) {
        const EXCHANGES: usize = 8;
        for other in self.hosts.iter().filter(|h| **h != self.host) {
            let mut best: Option<ClockSample> = None;
            for _ in 0..EXCHANGES {
                let t1 = realtime_ns();
                let Ok(replies) = self
                    .session
                    .get(self.keys.clock(other))
                    .timeout(Duration::from_secs(2))
                    .wait()
                else {
                    continue;
                };
                let Ok(reply) = replies.recv() else { continue };
                let t4 = realtime_ns();
                let Some(theirs) = reply.result().ok().and_then(|s| {
                    let b = s.payload().to_bytes();
                    Some(u64::from_le_bytes(b.get(..8)?.try_into().ok()?))
                }) else {
                    continue;
                };
                let round_trip_ns = t4.saturating_sub(t1);
                let clock_offset_ns = theirs as i64 - (t1 / 2 + t4 / 2) as i64;
                if best
                    .as_ref()
                    .is_none_or(|b| round_trip_ns < b.round_trip_ns)
                {
                    best = Some(ClockSample {
                        host: other.clone(),
                        clock_offset_ns,
                        round_trip_ns,
                    });
                }
            }
            self.clocks.extend(best);
        }
    }

    fn offset_to(&self, host: &str) -> i64 {
        self.clocks
            .iter()
            .find(|c| c.host == host)
            .map_or(0, |c| c.clock_offset_ns)
    }

    /// This host's verdict for everyone (the monitor's host).
    pub fn declare_verdict(&mut self, exit: Exit) {
        let key = self.keys.verdict(&self.host, exit as i32);
        let _ = self.declare(&key);
    }

    /// This host gives up: everyone else stops too.
    pub fn declare_abort(&mut self) {
        let key = self.keys.abort(&self.host);
        let _ = self.declare(&key);
    }

    /// Waits for the verdict of the monitor's host (or trouble, or `timeout`).
    pub fn await_verdict(&self, timeout: Duration) -> Result<Exit, VerdictError> {
        let began = Instant::now();
        loop {
            if let Some(exit) = self.seen().verdict {
                return Ok(exit);
            }
            if let Some(why) = self.trouble() {
                return Err(VerdictError::Trouble(why));
            }
            if began.elapsed() >= timeout {
                return Err(VerdictError::Silent {
                    host: self.monitor_host.clone(),
                    timeout,
                });
            }
            if let Some(signal) = crate::launch::interrupt::received() {
                return Err(VerdictError::Interrupted(crate::launch::interrupt::name(
                    signal,
                )));
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    /// After the verdict: until the other hosts have left (they have read it), or `timeout`.
    pub fn await_others_leaving(&self, timeout: Duration) {
        let began = Instant::now();
        while began.elapsed() < timeout {
            let seen = self.seen();
            if seen.hosts.keys().all(|h| *h == self.host) {
                return;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    pub fn keys(&self) -> &RunKeys {
        &self.keys
    }

    /// Offers the faults given on this host's command line to the other hosts.
    pub fn offer_faults(&mut self, faults: &CliFaults) {
        self.offered_faults = self.serve(self.keys.faults(&self.host), faults);
    }

    /// The faults given on `host`'s command line, asked until it answers or `timeout`.
    pub fn fetch_faults(&self, host: &str, timeout: Duration) -> Option<CliFaults> {
        self.fetch(&self.keys.faults(host), timeout)
    }

    /// Offers where this host's gateway listens to the other hosts.
    pub fn offer_endpoints(&mut self, endpoints: &GatewayEndpoints) {
        self.offered_endpoints = self.serve(self.keys.endpoints(&self.host), endpoints);
    }

    /// Where `host`'s gateway listens, asked until it answers or `timeout`.
    pub fn fetch_endpoints(&self, host: &str, timeout: Duration) -> Option<GatewayEndpoints> {
        self.fetch(&self.keys.endpoints(host), timeout)
    }

    /// Answers every query on `key` with `message` as JSON.
    fn serve(&self, key: String, message: &impl Serialize) -> Option<zenoh::query::Queryable<()>> {
        let text = serde_json::to_string(message).ok()?;
        self.session
            .declare_queryable(key)
            .callback(move |query| {
                let _ = query.reply(query.key_expr().clone(), text.clone()).wait();
            })
            .wait()
            .ok()
    }

    /// The message another host serves on `key`, asked until an answer is one or
    /// `timeout`.
    fn fetch<T: DeserializeOwned>(&self, key: &str, timeout: Duration) -> Option<T> {
        let began = Instant::now();
        while began.elapsed() < timeout {
            if let Ok(replies) = self.session.get(key).timeout(Duration::from_secs(1)).wait() {
                if let Ok(reply) = replies.recv() {
                    if let Some(v) = reply
                        .result()
                        .ok()
                        .and_then(|s| serde_json::from_slice(&s.payload().to_bytes()).ok())
                    {
                        return Some(v);
                    }
                }
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        None
    }

    /// Offers this host's part of the record (its supervision, once its agents are
    /// done) to the monitor's host, until this launcher leaves.
    pub fn offer_record(&mut self, record: &HostRecord) {
        self.offered = self.serve(self.keys.record(&self.host), record);
    }

    /// The other hosts' records, each as soon as it is offered (None for a host
    /// that offered none within `timeout`).
    pub fn collect_records(&self, timeout: Duration) -> Vec<(String, Option<HostRecord>)> {
        let began = Instant::now();
        let mut got: Vec<(String, Option<HostRecord>)> = self
            .hosts
            .iter()
            .filter(|h| **h != self.host)
            .map(|h| (h.clone(), None))
            .collect();
        for (host, record) in &mut got {
            let left = timeout.saturating_sub(began.elapsed());
            *record = self.fetch(&self.keys.record(host), left);
        }
        got
    }

    pub fn close(self) {
        drop(self.offered);
        drop(self.offered_faults);
        drop(self.offered_endpoints);
        drop(self.tokens);
        let _ = self.session.close().wait();
    }
}

impl Coordinator for Control {
    fn start(&mut self, locally_ready: bool, margin: Duration) -> anyhow::Result<Option<u64>> {
        if locally_ready && !self.said_ready {
            self.said_ready = true;
            let key = self.keys.ready(&self.host);
            self.declare(&key)?;
        }
        let seen = self.seen();
        let leader = self.hosts[0].clone();
        if self.host == leader && seen.start.is_none() {
            let all = self.hosts.iter().all(|h| seen.ready.contains(h));
            if all {
                let margin = if margin.is_zero() {
                    Duration::ZERO
                } else {
                    margin.max(NET_START_MARGIN)
                };
                let at = realtime_ns() + margin.as_nanos() as u64;
                let key = self.keys.start(&self.host, at);
                self.declare(&key)?;
            }
        }
        // The start instant is on the reference host's clock: on this host's it is
        // that minus the offset, and on this host's CLOCK_MONOTONIC that minus
        // (realtime - monotonic).
        Ok(seen.start.map(|at| {
            let local = at as i64 - self.offset_to(&leader) - realtime_minus_monotonic_ns();
            local.max(0) as u64
        }))
    }

    fn record_complete(&mut self) {
        if !self.complete {
            self.complete = true;
            let key = self.keys.released(&self.host);
            let _ = self.declare(&key);
        }
    }

    fn released(&self) -> bool {
        self.complete || self.seen().released
    }

    fn fault_done(&self, index: usize) -> bool {
        self.seen().faults.contains(&index)
    }

    fn announce_fault(&mut self, index: usize) {
        let key = self.keys.fault(&self.host, index);
        let _ = self.declare(&key);
    }

    fn trouble(&self) -> Option<Trouble> {
        let seen = self.seen();
        if let Some(host) = seen.aborted.iter().find(|h| **h != self.host) {
            return Some(Trouble::GaveUp(host.clone()));
        }
        // A host that leaves after the verdict has done its part.
        if seen.verdict.is_none() {
            if let Some(host) = seen.lost.iter().next() {
                return Some(Trouble::Lost(host.clone()));
            }
        }
        None
    }
}

fn lock(seen: &Mutex<Seen>) -> MutexGuard<'_, Seen> {
    seen.lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

fn note(seen: &mut Seen, said: Said, live: bool) {
    let Said { host, token } = said;
    match token {
        Token::Host { scenario_hash } => {
            if live {
                seen.lost.remove(&host);
                seen.hosts.insert(host, scenario_hash);
            } else if seen.hosts.remove(&host).is_some() {
                seen.lost.insert(host);
            }
        }
        Token::Ready if live => {
            seen.ready.insert(host);
        }
        Token::Start(at) if live => seen.start = Some(at),
        Token::Released if live => seen.released = true,
        Token::Verdict(code) if live => seen.verdict = Some(Exit::from_code(code)),
        Token::Abort if live => {
            seen.aborted.insert(host);
        }
        Token::Fault(index) if live => {
            seen.faults.insert(index);
        }
        _ => {}
    }
}
