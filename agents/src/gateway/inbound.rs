//! In: the gateway's main loop. States of other hosts' agents arrive from the network
//! and are republished into this host's shared memory under the agent's own name,
//! with a mirror journal from which this host's receivers fill their gaps as from any
//! local sender's.
//!
//! Deterministic: Zenoh's callbacks put the batches on a channel (never blocking the
//! network); this loop checks them as a local receiver does, in order and gap-free,
//! and forwards them journal first. Realtime: the callbacks publish at once
//! ([`super::live`]) and this loop journals what they forwarded, in order, filling the
//! journal's gaps from the sender's.

use super::journals::RemoteJournal;
use super::live::{MirrorService, SharedLive};
use crate::config::Mode;
use crate::inbox::Inbox;
use crate::launcher_link::{AgentLine, LauncherLink, Order};
use crate::outlet::Outlet;
use crate::{AgentError, Msg, launcher_link};
use formation_runtime::RunGroup;
use formation_runtime::transport::{
    RunKeys, StateSample, decode, monotonic_ns, realtime_minus_monotonic_ns,
};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

/// Deterministic: with nothing arriving, ask the senders' journals this often.
const IDLE_QUERY: Duration = Duration::from_millis(200);
/// Realtime: journal what the callbacks forwarded this often.
const JOURNAL_TICK: Duration = Duration::from_millis(20);

/// One remote agent's stream into this host.
pub struct Stream<G: RunGroup> {
    pub outlet: Outlet<G, MirrorService>,
    /// Deterministic: in order and gap-free, gaps filled from the remote journal.
    pub inbox: Inbox<Msg<G>>,
    /// CLOCK_REALTIME of the sender's host minus this host's (ns).
    pub offset_ns: i64,
    /// Realtime: states forwarded but not journaled yet (a gap before them).
    pub unrecorded: Vec<Msg<G>>,
    /// Realtime: what was last taken from the callback's side (emptied after use).
    pub taken: Vec<Msg<G>>,
    /// Realtime: the sender's journal, to fill the mirror journal's gaps.
    pub remote: Box<RemoteJournal<Msg<G>>>,
    /// The agent's host: the only one whose states and journal answers are taken.
    pub from: String,
    /// The last step of the run has come in.
    pub complete: bool,
}

/// What the network's callbacks hand to the main loop (deterministic): a batch of
/// stream `.0`, as it came.
pub type Arrival = (usize, Vec<u8>);

pub struct Inbound<'a, G: RunGroup> {
    pub streams: Vec<Stream<G>>,
    /// Realtime: the callbacks' side of each stream, in the same order.
    pub lives: &'a [SharedLive<Msg<G>>],
    pub arrivals: Receiver<Arrival>,
    pub link: &'a LauncherLink<G>,
    pub mode: Mode,
    pub tag: u64,
    pub total: u64,
    pub cut: Arc<AtomicBool>,
    pub resume: bool,
    /// Batches that were not this run's, or malformed.
    pub rejected: u64,
    /// States forwarded into this host.
    pub forwarded: u64,
}

impl<G: RunGroup> Inbound<'_, G> {
    /// Forwards until the launcher says `finish`.
    pub fn run(&mut self) -> Result<(), AgentError> {
        let mut states = Vec::new();
        let mut out = Vec::new();
        let mut last_query = Instant::now();
        let mut announced = !self.resume;
        let mut healed_at: Option<Instant> = None;
        loop {
            for order in self.link.poll() {
                match order {
                    Order::Finish => return Ok(()),
                    Order::Cut(ms) => {
                        self.cut.store(true, Ordering::Relaxed);
                        healed_at = Some(Instant::now() + Duration::from_millis(ms));
                        eprintln!("gateway: cut for {ms} ms");
                    }
                    _ => {}
                }
            }
            if healed_at.is_some_and(|t| Instant::now() >= t) {
                healed_at = None;
                self.cut.store(false, Ordering::Relaxed);
                eprintln!("gateway: cut healed");
            }
            let wait = match self.mode {
                Mode::Deterministic => IDLE_QUERY,
                Mode::Realtime => JOURNAL_TICK,
            };
            match self.arrivals.recv_timeout(wait) {
                Ok((i, bytes)) => {
                    if self.cut.load(Ordering::Relaxed) {
                        continue;
                    }
                    states.clear();
                    if decode(self.tag, &bytes, &mut states).is_err() {
                        self.rejected += 1;
                        continue;
                    }
                    self.take(i, &mut states, &mut out)?;
                }
                Err(RecvTimeoutError::Timeout) => {}
                Err(RecvTimeoutError::Disconnected) => {
                    return Err(AgentError::Network("the network session closed".into()));
                }
            }
            if self.mode == Mode::Realtime {
                self.journal_live()?;
            }
            if last_query.elapsed() >= IDLE_QUERY {
                last_query = Instant::now();
                match self.mode {
                    Mode::Deterministic => self.catch_up(&mut out)?,
                    Mode::Realtime => {
                        for stream in &mut self.streams {
                            record_realtime(stream, true)?;
                        }
                    }
                }
            }
            if !announced && self.streams.iter().any(|s| s.outlet.recorded() > 0) {
                announced = true;
                launcher_link::say(AgentLine::Resumed {
                    step: 0,
                    at_ns: monotonic_ns(),
                })?;
            }
        }
    }

    /// Deterministic: checks and forwards the states of one batch of stream `i`.
    fn take(
        &mut self,
        i: usize,
        states: &mut [Msg<G>],
        out: &mut Vec<Msg<G>>,
    ) -> Result<(), AgentError> {
        let stream = &mut self.streams[i];
        // The sender's realtime stamp, on this host's monotonic clock.
        let shift = realtime_minus_monotonic_ns() + stream.offset_ns;
        out.clear();
        for m in states.iter_mut() {
            *m = m.stamped((m.sent_ns() as i64 - shift).max(0) as u64);
            stream.inbox.accept(m, out)?;
        }
        self.forwarded += out.len() as u64;
        forward(stream, out, self.total)
    }

    /// Realtime: takes what the callbacks forwarded and journals it.
    fn journal_live(&mut self) -> Result<(), AgentError> {
        for (stream, live) in self.streams.iter_mut().zip(self.lives) {
            {
                let Ok(mut live) = live.lock() else {
                    return Err(AgentError::Network("a receive callback panicked".into()));
                };
                if let Some(why) = live.failed.take() {
                    return Err(AgentError::Network(why));
                }
                // Buffers swap, so that neither side allocates in the steady state.
                std::mem::swap(&mut live.pending, &mut stream.taken);
            }
            if stream.taken.is_empty() {
                continue;
            }
            self.forwarded += stream.taken.len() as u64;
            stream.unrecorded.append(&mut stream.taken);
            record_realtime(stream, false)?;
        }
        Ok(())
    }

    /// Deterministic: asks the journal of every stream not complete for what it has
    /// beyond what came in (a sender that restarted, a cut that healed, a lost start).
    fn catch_up(&mut self, out: &mut Vec<Msg<G>>) -> Result<(), AgentError> {
        for stream in self.streams.iter_mut().filter(|s| !s.complete) {
            out.clear();
            stream.inbox.catch_up(out)?;
            self.forwarded += out.len() as u64;
            forward(stream, out, self.total)?;
        }
        Ok(())
    }
}

fn forward<G: RunGroup>(
    stream: &mut Stream<G>,
    out: &[Msg<G>],
    total: u64,
) -> Result<(), AgentError> {
    if out.is_empty() {
        return Ok(());
    }
    stream.outlet.forward(out)?;
    if out.last().is_some_and(|m| m.step() >= total) {
        stream.complete = true;
    }
    Ok(())
}

/// Realtime: journals the forwarded states that continue the mirror journal; with
/// `fill`, first asks the sender's journal for the states the stream lost.
fn record_realtime<G: RunGroup>(stream: &mut Stream<G>, fill: bool) -> Result<(), AgentError> {
    use crate::inbox::GapSource as _;
    loop {
        let len = stream.outlet.recorded();
        stream.unrecorded.retain(|m| m.step() >= len);
        let Some(first) = stream.unrecorded.first().map(|m| m.step()) else {
            return Ok(());
        };
        if first == len {
            let run = stream
                .unrecorded
                .iter()
                .enumerate()
                .take_while(|(i, m)| m.step() == len + *i as u64)
                .count();
            let batch: Vec<Msg<G>> = stream.unrecorded.drain(..run).collect();
            stream.outlet.record(&batch)?;
            continue;
        }
        if !fill {
            return Ok(());
        }
        let missing = stream.remote.read(len, (first - len) as usize)?;
        let usable = missing
            .iter()
            .enumerate()
            .take_while(|(i, m)| m.step() == len + *i as u64 && m.step() < first)
            .count();
        if usable == 0 {
            return Ok(()); // not there yet: later
        }
        stream.outlet.record(&missing[..usable])?;
    }
}

/// Which journal a gateway asks: `agent`'s, on its host `host`, in run `keys` (tag `tag`).
pub struct Asked<'a> {
    pub keys: &'a RunKeys,
    pub host: &'a str,
    pub agent: &'a str,
    pub tag: u64,
}

/// The journal of a remote agent, for its [`Inbox`]; answers refused are counted in
/// `rejected`.
pub fn remote_journal<M: StateSample>(
    session: &zenoh::Session,
    asked: Asked,
    cut: Arc<AtomicBool>,
    rejected: Arc<AtomicU64>,
) -> Box<RemoteJournal<M>> {
    Box::new(RemoteJournal {
        session: session.clone(),
        keys: asked.keys.clone(),
        host: asked.host.to_owned(),
        key: asked.keys.journal_any(asked.agent),
        tag: asked.tag,
        cut,
        rejected,
        _states: std::marker::PhantomData,
    })
}
