//! In: the gateway's main loop. States of other hosts' agents arrive from the network
//! (Zenoh's callbacks put them on a channel, never blocking the network), are checked
//! as a local receiver checks them, and are republished into this host's shared
//! memory under the agent's own name, journal first (the mirror journal, from which
//! this host's receivers fill their gaps as from any local sender's).

use super::journals::RemoteJournal;
use crate::config::Mode;
use crate::inbox::Inbox;
use crate::launcher_link::{AgentLine, LauncherLink, Order};
use crate::outlet::Outlet;
use crate::{AgentError, launcher_link};
use formation_runtime::transport::{StateMsg, decode, monotonic_ns, realtime_minus_monotonic_ns};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

/// Deterministic: with nothing arriving, ask the senders' journals this often.
const IDLE_QUERY: Duration = Duration::from_millis(200);

/// One remote agent's stream into this host.
pub struct Stream {
    pub outlet: Outlet,
    /// Deterministic: in order and gap-free, gaps filled from the remote journal.
    pub inbox: Inbox,
    /// CLOCK_REALTIME of the sender's host minus this host's (ns).
    pub offset_ns: i64,
    /// Realtime: the newest step forwarded.
    pub newest: Option<u64>,
    /// Realtime: states forwarded but not journaled yet (a gap before them).
    pub unrecorded: Vec<StateMsg>,
    /// Realtime: the sender's journal, to fill the mirror journal's gaps.
    pub remote: Box<RemoteJournal>,
    /// The last step of the run has come in.
    pub complete: bool,
}

/// What arrived: the stream's index and the batch's bytes.
pub type Arrival = (usize, Vec<u8>);

pub struct Inbound<'a> {
    pub streams: Vec<Stream>,
    pub arrivals: Receiver<Arrival>,
    pub link: &'a LauncherLink,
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

impl Inbound<'_> {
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
            match self.arrivals.recv_timeout(IDLE_QUERY) {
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

    /// Checks and forwards the states of one batch of stream `i`.
    fn take(
        &mut self,
        i: usize,
        states: &mut [StateMsg],
        out: &mut Vec<StateMsg>,
    ) -> Result<(), AgentError> {
        let stream = &mut self.streams[i];
        // The sender's realtime stamp, on this host's monotonic clock.
        let shift = realtime_minus_monotonic_ns() + stream.offset_ns;
        for m in states.iter_mut() {
            m.sent_ns = (m.sent_ns as i64 - shift).max(0) as u64;
        }
        out.clear();
        match self.mode {
            Mode::Deterministic => {
                for m in states.iter() {
                    stream.inbox.accept(m, out)?;
                }
            }
            Mode::Realtime => {
                for m in states.iter() {
                    let newer = stream.newest.is_none_or(|n| m.step > n);
                    if newer && m.check().is_ok() {
                        stream.newest = Some(m.step);
                        out.push(*m);
                    } else {
                        stream.inbox.rejected += 1;
                    }
                }
                if out.is_empty() {
                    return Ok(());
                }
                // Live first; the journal (read by this host's monitor for what it
                // missed) follows in order.
                stream.outlet.forward_live(out)?;
                self.forwarded += out.len() as u64;
                stream.unrecorded.extend_from_slice(out);
                return record_realtime(stream, false);
            }
        }
        self.forwarded += out.len() as u64;
        forward(stream, out, self.total)
    }

    /// Deterministic: asks the journal of every stream not complete for what it has
    /// beyond what came in (a sender that restarted, a cut that healed, a lost start).
    fn catch_up(&mut self, out: &mut Vec<StateMsg>) -> Result<(), AgentError> {
        for stream in self.streams.iter_mut().filter(|s| !s.complete) {
            out.clear();
            stream.inbox.catch_up(out)?;
            self.forwarded += out.len() as u64;
            forward(stream, out, self.total)?;
        }
        Ok(())
    }
}

fn forward(stream: &mut Stream, out: &[StateMsg], total: u64) -> Result<(), AgentError> {
    if out.is_empty() {
        return Ok(());
    }
    stream.outlet.forward(out)?;
    if out.last().is_some_and(|m| m.step >= total) {
        stream.complete = true;
    }
    Ok(())
}

/// Realtime: journals the forwarded states that continue the mirror journal; with
/// `fill`, first asks the sender's journal for the states the stream lost.
fn record_realtime(stream: &mut Stream, fill: bool) -> Result<(), AgentError> {
    use crate::inbox::GapSource as _;
    loop {
        let len = stream.outlet.recorded();
        stream.unrecorded.retain(|m| m.step >= len);
        let Some(first) = stream.unrecorded.first().map(|m| m.step) else {
            return Ok(());
        };
        if first == len {
            let run = stream
                .unrecorded
                .iter()
                .enumerate()
                .take_while(|(i, m)| m.step == len + *i as u64)
                .count();
            let batch: Vec<StateMsg> = stream.unrecorded.drain(..run).collect();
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
            .take_while(|(i, m)| m.step == len + *i as u64 && m.step < first)
            .count();
        if usable == 0 {
            return Ok(()); // not there yet: later
        }
        stream.outlet.record(&missing[..usable])?;
    }
}

/// The journal of a remote agent, for its [`Inbox`].
pub fn remote_journal(
    session: &zenoh::Session,
    key: String,
    tag: u64,
    cut: Arc<AtomicBool>,
) -> Box<RemoteJournal> {
    Box::new(RemoteJournal {
        session: session.clone(),
        key,
        tag,
        cut,
        rejected: 0,
    })
}
