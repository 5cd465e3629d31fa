//! In-order, gap-free, validated states of one sender, from a live stream (shared
//! memory, or the network for a gateway) and, for whatever the stream did not deliver
//! (the sender was restarted, or this agent was), from the sender's journal: read
//! from the file on this host, or asked of the sender's host ([`GapSource`]).
//!
//! A sample that fails validation (non-finite, non-rigid, wrong layout) or whose
//! step goes backwards in the live stream is rejected and counted; in its place the
//! receiver holds the sender's last good state, extrapolated with its twist.
//!
//! From the network ([`Inbox::admitting`]), a state must also be one of the run's
//! ([`RunSteps`]); one that is not is refused and counted, and a live state ahead of
//! what the journal can fill yet is dropped (the journal fills it later), never an
//! error: no message from outside can end the receiver.

use crate::AgentError;
use crate::admission::RunSteps;
use formation_runtime::control::kinematics::propagate;
use formation_runtime::transport::{JournalReader, StateSample, journal_path};
use std::path::Path;

/// Most states read from a journal at once.
const CATCH_UP: usize = 4096;
/// States taken from the journal remembered (by a hash of their contents) to check
/// late live copies of them: at least what a subscriber's queue holds.
const REMEMBERED: usize = 4096;

/// Where an inbox fills a gap in the live stream: the sender's journal.
pub trait GapSource<M: StateSample> {
    /// Up to `max` states from step `from` on (fewer, or none, if not recorded yet).
    fn read(&mut self, from: u64, max: usize) -> Result<Vec<M>, AgentError>;
}

impl<M: StateSample> GapSource<M> for JournalReader<M> {
    fn read(&mut self, from: u64, max: usize) -> Result<Vec<M>, AgentError> {
        Ok(JournalReader::read(self, from, max)?)
    }
}

pub struct Inbox<M: StateSample> {
    pub source: String,
    /// The next step expected.
    pub next: u64,
    journal: Box<dyn GapSource<M> + Send>,
    dt: f64,
    last_good: M,
    last_live: Option<u64>,
    /// Contents hash of each recent state taken from the journal, at
    /// `step % REMEMBERED`.
    recent: Vec<u64>,
    /// Samples rejected by validation or ordering.
    pub rejected: u64,
    /// From the network: the run's steps, which every live state must be of.
    admission: Option<RunSteps>,
    /// Live states refused as not of the run (past its end, at another time than
    /// their step's, ahead of the clock), or ahead of what the journal could fill.
    pub out_of_run: u64,
}

impl<M: StateSample> Inbox<M> {
    /// Receives `source`'s states from step `next` on; `fallback` stands in for the
    /// last good state until one arrives (the sender's initial state).
    pub fn new(source: &str, journal_dir: &Path, next: u64, dt: f64, fallback: M) -> Inbox<M> {
        let journal = JournalReader::<M>::new(&journal_path(journal_dir, source));
        Inbox::with_source(source, Box::new(journal), next, dt, fallback)
    }

    /// As [`Inbox::new`], filling gaps from `journal`.
    pub fn with_source(
        source: &str,
        journal: Box<dyn GapSource<M> + Send>,
        next: u64,
        dt: f64,
        fallback: M,
    ) -> Inbox<M> {
        Inbox {
            source: source.to_string(),
            next,
            journal,
            dt,
            last_good: fallback,
            last_live: None,
            recent: vec![0; REMEMBERED],
            rejected: 0,
            admission: None,
            out_of_run: 0,
        }
    }

    /// Admits from the live stream only states of the run `steps` (a receiver of
    /// the network).
    pub fn admitting(mut self, steps: RunSteps) -> Inbox<M> {
        self.admission = Some(steps);
        self
    }

    /// Takes one live sample; appends to `out` the states it completes, in order
    /// (filling any gap before it from the journal).
    pub fn accept(&mut self, msg: &M, out: &mut Vec<M>) -> Result<(), AgentError> {
        // A malformed sample is dropped here; its step is then filled from the
        // journal, and validated again there.
        if msg.check().is_err() || self.last_live.is_some_and(|last| msg.step() <= last) {
            self.rejected += 1;
            return Ok(());
        }
        if self
            .admission
            .as_ref()
            .is_some_and(|a| a.admit(msg).is_err())
        {
            self.out_of_run += 1;
            return Ok(());
        }
        if msg.step() < self.next {
            self.last_live = Some(msg.step());
            // Already had it from the journal: a live copy must say the same (a
            // sample that repeats an old step with other contents went backwards).
            let recent = self.next - msg.step() <= REMEMBERED as u64;
            if recent && self.recent[msg.step() as usize % REMEMBERED] != contents(msg) {
                self.rejected += 1;
            }
            return Ok(());
        }
        if msg.step() > self.next {
            self.catch_up_to(msg.step(), out)?;
            if msg.step() > self.next && self.admission.is_some() {
                // Ahead of what the sender's journal holds: not taken, nor taken as
                // the newest; the journal fills the gap once it has it.
                self.out_of_run += 1;
                return Ok(());
            }
            if msg.step() > self.next {
                return Err(AgentError::LostSample {
                    agent: self.source.clone(),
                    expected: self.next,
                    got: msg.step(),
                });
            }
        }
        // Checked above and of step `self.next`: taken as it is. (Not remembered: a
        // later live copy of a step taken live is refused by its order alone.)
        self.last_live = Some(msg.step());
        self.last_good = *msg;
        out.push(*msg);
        self.next += 1;
        Ok(())
    }

    /// Appends whatever the journal holds beyond what was received.
    pub fn catch_up(&mut self, out: &mut Vec<M>) -> Result<(), AgentError> {
        self.catch_up_to(u64::MAX, out)
    }

    fn catch_up_to(&mut self, until: u64, out: &mut Vec<M>) -> Result<(), AgentError> {
        // From the network, nothing past the run's last step is asked for, nor taken.
        let until = match &self.admission {
            Some(a) => until.min(a.end()),
            None => until,
        };
        while self.next < until {
            let want = (until - self.next).min(CATCH_UP as u64) as usize;
            let states = self.journal.read(self.next, want)?;
            if states.is_empty() {
                break;
            }
            for s in states {
                if self
                    .admission
                    .as_ref()
                    .is_some_and(|a| a.admit(&s).is_err())
                {
                    self.out_of_run += 1;
                    return Ok(());
                }
                self.take(s, out);
            }
        }
        Ok(())
    }

    /// Validates the state of step `self.next`, read from the journal, and hands it
    /// (or its stand-in) on, remembering its contents for a late live copy.
    fn take(&mut self, msg: M, out: &mut Vec<M>) {
        let good = msg.check().is_ok() && msg.step() == self.next;
        let state = if good {
            msg
        } else {
            self.rejected += 1;
            let l = self.last_good;
            let age = (self.next as f64 - l.step() as f64) * self.dt;
            M::new(
                self.next,
                l.t() + age,
                propagate(&l.pose(), l.twist(), age),
                l.twist(),
            )
        };
        if good {
            self.last_good = msg;
        }
        self.recent[state.step() as usize % REMEMBERED] = contents(&state);
        out.push(state);
        self.next += 1;
    }
}

/// A hash of a state's contents, its send stamp excepted (the journal's copy is
/// written before the stamp).
fn contents<M: StateSample>(m: &M) -> u64 {
    m.stamped(0)
        .words()
        .as_ref()
        .iter()
        .fold(0xcbf2_9ce4_8422_2325_u64, |h, &x| {
            (h.rotate_left(5) ^ x).wrapping_mul(0x9e37_79b9_7f4a_7c15)
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use formation_runtime::lie::{Se2, Twist};
    use formation_runtime::transport::StateMsg;
    use formation_runtime::transport::{Appends, JournalWriter};

    fn state(step: u64) -> StateMsg {
        StateMsg::new(
            step,
            step as f64 * 0.01,
            Se2::new(step as f64, 0.5, 0.1),
            Twist::new(1.0, 0.0, 0.2),
        )
    }

    #[test]
    fn a_late_live_copy_must_match_what_the_journal_gave() {
        let dir = tempfile::tempdir().expect("a temporary folder");
        let mut journal =
            JournalWriter::open(&journal_path(dir.path(), "v1"), Appends::Mapped).expect("journal");
        let states: Vec<StateMsg> = (0..10).map(state).collect();
        journal.append(&states).expect("append");
        let mut inbox = Inbox::new("v1", dir.path(), 0, 0.01, state(0));
        let mut out = Vec::new();
        inbox.catch_up(&mut out).expect("catch up");
        assert_eq!(out.len(), 10);
        // The live copy of a state the journal gave, stamped when sent: fine.
        let mut copy = state(6);
        copy.sent_ns = 12345;
        inbox.accept(&copy, &mut out).expect("accept");
        assert_eq!(inbox.rejected, 0);
        // A sample that repeats step 7 with step 9's contents went backwards.
        let mut stale = state(9);
        stale.step = 7;
        inbox.accept(&stale, &mut out).expect("accept");
        assert_eq!(inbox.rejected, 1);
        assert_eq!(out.len(), 10, "nothing of either is taken again");
    }
}
