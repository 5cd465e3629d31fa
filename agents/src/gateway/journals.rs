//! Journals across hosts: a gateway answers queries for the journals of its host's
//! agents (`formation/<run>/journal/<agent>`, a step range), and a receiving gateway
//! fills a gap in a remote agent's stream by asking (an [`GapSource`] over Zenoh), so
//! that a deterministic run stays gap-free across restarts and partitions.

use crate::AgentError;
use crate::inbox::GapSource;
use formation_runtime::transport::{
    JournalReader, MAX_WIRE_BATCH, RunKeys, StateSample, decode, encode, journal_path,
};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Duration;
use zenoh::Wait as _;

/// How long a journal query waits for its answer.
const QUERY_TIMEOUT: Duration = Duration::from_secs(5);

/// A query: from which step, and at most how many states (two little-endian words).
fn query_payload(from: u64, max: usize) -> Vec<u8> {
    let mut p = from.to_le_bytes().to_vec();
    p.extend_from_slice(&(max as u64).to_le_bytes());
    p
}

fn parse_query(bytes: &[u8]) -> Option<(u64, usize)> {
    let from = u64::from_le_bytes(bytes.get(..8)?.try_into().ok()?);
    let max = u64::from_le_bytes(bytes.get(8..16)?.try_into().ok()?);
    Some((from, (max as usize).min(MAX_WIRE_BATCH)))
}

/// Answers journal queries for `agent`'s journal in `dir` (an error reply when the
/// journal cannot be read); none while `cut`. The answers are read and sent by a
/// thread of their own, never by Zenoh's receive thread: a reply may wait for room on
/// a busy link, and a receive thread that waits can hold up the link it waits for
/// (each side's receiver blocked sending to the other, until Zenoh closes the link).
pub fn serve<M: StateSample>(
    session: &zenoh::Session,
    key: String,
    dir: PathBuf,
    agent: &str,
    tag: u64,
    cut: Arc<AtomicBool>,
) -> Result<JournalServer, AgentError> {
    let path = journal_path(&dir, agent);
    let (tx, queries) = std::sync::mpsc::channel::<zenoh::query::Query>();
    let queryable = session
        .declare_queryable(key.clone())
        .callback(move |query| {
            let _ = tx.send(query);
        })
        .wait()
        .map_err(|source| AgentError::Zenoh {
            what: format!("declaring the queryable {key}"),
            source,
        })?;
    // Answered under this host's own key (the query's may hold a wildcard for the
    // host), which the asker checks.
    let own = key.clone();
    let stop = Arc::new(AtomicBool::new(false));
    let stopped = stop.clone();
    let thread = std::thread::Builder::new()
        .name("journal-answers".into())
        .spawn(move || {
            while !stopped.load(Ordering::Relaxed) {
                let query = match queries.recv_timeout(Duration::from_millis(100)) {
                    Ok(query) => query,
                    Err(std::sync::mpsc::RecvTimeoutError::Timeout) => continue,
                    Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => break,
                };
                if cut.load(Ordering::Relaxed) {
                    continue;
                }
                let Some((from, max)) = query.payload().and_then(|p| parse_query(&p.to_bytes()))
                else {
                    continue;
                };
                // A journal that cannot be read is said so: the asker cannot fill its
                // gap from here, and must not take the silence for "nothing yet".
                let _ = match JournalReader::<M>::new(&path).read(from, max) {
                    Ok(states) => query.reply(own.as_str(), encode(tag, &states)).wait(),
                    Err(e) => query.reply_err(e.to_string()).wait(),
                };
            }
        })
        .map_err(|e| {
            AgentError::Setup(format!("cannot start a journal's answering thread: {e}"))
        })?;
    Ok(JournalServer {
        queryable: Some(queryable),
        stop,
        thread: Some(thread),
    })
}

/// A journal's queryable and the thread that answers it; dropping it undeclares the
/// queryable and waits for the thread.
pub struct JournalServer {
    queryable: Option<zenoh::query::Queryable<()>>,
    stop: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Drop for JournalServer {
    fn drop(&mut self) {
        drop(self.queryable.take());
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// A remote agent's journal, read through its host's gateway: the query goes to
/// whichever host answers for the agent (`journal/*/<agent>`), and only an answer from
/// the agent's own host that holds exactly the states asked is taken.
pub struct RemoteJournal<M: StateSample> {
    pub session: zenoh::Session,
    pub keys: RunKeys,
    /// The agent's host.
    pub host: String,
    /// `journal/*/<agent>`.
    pub key: String,
    pub tag: u64,
    pub cut: Arc<AtomicBool>,
    /// Answers refused: not a batch of this run, from another host, or not the range
    /// asked.
    pub rejected: Arc<AtomicU64>,
    pub _states: std::marker::PhantomData<M>,
}

/// Whether `batch` is exactly what a query from step `from` for at most `max` states
/// may be answered with: consecutive steps from `from` on, no more than asked.
fn is_answer_to<M: StateSample>(batch: &[M], from: u64, max: usize) -> bool {
    batch.len() <= max
        && batch
            .iter()
            .enumerate()
            .all(|(i, m)| m.step() == from + i as u64)
}

impl<M: StateSample> GapSource<M> for RemoteJournal<M> {
    fn read(&mut self, from: u64, max: usize) -> Result<Vec<M>, AgentError> {
        if self.cut.load(Ordering::Relaxed) {
            return Ok(Vec::new());
        }
        let max = max.min(MAX_WIRE_BATCH);
        let replies = self
            .session
            .get(self.key.as_str())
            .payload(query_payload(from, max))
            .timeout(QUERY_TIMEOUT)
            .wait()
            .map_err(|source| AgentError::Zenoh {
                what: format!("querying {}", self.key),
                source,
            })?;
        let refuse = || {
            self.rejected.fetch_add(1, Ordering::Relaxed);
        };
        let mut taken: Option<Vec<M>> = None;
        // No answer (the sender's gateway is restarting, or unreachable): nothing yet.
        while let Ok(reply) = replies.recv() {
            let from_host = |key: &str| self.keys.speaker(key).is_some_and(|(h, _)| h == self.host);
            match reply.result() {
                Ok(sample) if !from_host(sample.key_expr().as_str()) => refuse(),
                Ok(sample) => {
                    let mut batch = Vec::new();
                    match decode(self.tag, &sample.payload().to_bytes(), &mut batch) {
                        Ok(()) if is_answer_to(&batch, from, max) => {
                            // The first good answer; a host has one journal.
                            taken.get_or_insert(batch);
                        }
                        Ok(()) | Err(_) => refuse(),
                    }
                }
                Err(e) => {
                    let why = e.payload().try_to_string().map_or_else(
                        |_| "an answer that is not text".to_string(),
                        |t| t.into_owned(),
                    );
                    return Err(AgentError::Network(format!(
                        "{}: the sender's gateway cannot read its journal: {why}",
                        self.key
                    )));
                }
            }
        }
        Ok(taken.unwrap_or_default())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use formation_runtime::transport::StateMsg;

    #[test]
    fn a_query_reads_back_and_is_capped() {
        assert_eq!(parse_query(&query_payload(7, 100)), Some((7, 100)));
        assert_eq!(
            parse_query(&query_payload(0, usize::MAX)),
            Some((0, MAX_WIRE_BATCH))
        );
        assert_eq!(parse_query(&[1, 2, 3]), None);
    }

    /// A Zenoh session of this process alone (loopback, no scouting): a query of it
    /// reaches its own queryables.
    fn session() -> zenoh::Session {
        let listen = ["tcp/127.0.0.1:0".to_string()];
        let spec = super::super::session::SessionSpec {
            listen: &listen,
            connect: &[],
            config_file: None,
            security: &super::super::security::Security::Insecure,
            run: None,
        };
        super::super::session::open(&spec).expect("a zenoh session")
    }

    fn remote(session: &zenoh::Session, agent: &str, tag: u64) -> RemoteJournal<StateMsg> {
        let keys = RunKeys::new("test").unwrap();
        RemoteJournal {
            session: session.clone(),
            key: keys.journal_any(agent),
            keys,
            host: "alpha".into(),
            tag,
            cut: Arc::new(AtomicBool::new(false)),
            rejected: Arc::new(AtomicU64::new(0)),
            _states: std::marker::PhantomData,
        }
    }

    #[test]
    fn a_journal_is_answered_from_a_step_and_an_unreadable_one_with_its_error() {
        use formation_runtime::lie::{Se2, Twist};
        use formation_runtime::transport::{Appends, JournalWriter};
        let dir = tempfile::tempdir().unwrap();
        let session = session();
        let tag = 7;
        let keys = RunKeys::new("test").unwrap();
        let serve_one = |agent: &str| {
            let key = keys.journal("alpha", agent);
            let cut = Arc::new(AtomicBool::new(false));
            let q = serve::<StateMsg>(&session, key, dir.path().into(), agent, tag, cut);
            (q.expect("a queryable"), agent.to_string())
        };

        // v1 journaled steps 0..5; asked from step 2, it answers 2, 3, 4.
        let states: Vec<StateMsg> = (0..5)
            .map(|i| StateMsg::new(i, i as f64, Se2::new(i as f64, 0.0, 0.0), Twist::ZERO))
            .collect();
        let mut w =
            JournalWriter::<StateMsg>::open(&journal_path(dir.path(), "v1"), Appends::Written)
                .unwrap();
        w.append(&states).unwrap();
        let (_q1, key) = serve_one("v1");
        let got = remote(&session, &key, tag).read(2, 10).expect("an answer");
        assert_eq!(got, states[2..]);

        // v2 has journaled nothing yet: an empty answer, not an error.
        let (_q2, key) = serve_one("v2");
        assert!(remote(&session, &key, tag).read(0, 10).unwrap().is_empty());

        // v3's journal cannot be read (a folder where the file should be): the asker
        // is told why, instead of taking it for nothing journaled yet.
        let folder = journal_path(dir.path(), "v3");
        std::fs::create_dir(&folder).unwrap();
        let size = std::fs::metadata(&folder).unwrap().len();
        assert!(
            size >= std::mem::size_of::<StateMsg>() as u64,
            "a folder of {size} bytes here looks like an empty journal, not an unreadable one"
        );
        let (_q3, key) = serve_one("v3");
        let err = remote(&session, &key, tag)
            .read(0, 10)
            .unwrap_err()
            .to_string();
        assert!(err.contains("cannot read its journal"), "{err}");
        assert!(err.contains("v3"), "{err}");
        session.close().wait().unwrap();
    }

    #[test]
    fn only_the_agents_host_answering_exactly_what_was_asked_is_taken() {
        use formation_runtime::lie::{Se2, Twist};
        let session = session();
        let keys = RunKeys::new("test").unwrap();
        let tag = 7;
        let state = |i: u64, x: f64| StateMsg::new(i, i as f64, Se2::new(x, 0.0, 0.0), Twist::ZERO);
        // An answerer that says `states` to every query on `key`.
        let answer = |key: String, states: Vec<StateMsg>| {
            session
                .declare_queryable(key.clone())
                .callback(move |q| {
                    let _ = q.reply(key.as_str(), encode(tag, &states)).wait();
                })
                .wait()
                .unwrap()
        };
        // alpha's gateway answers 2..4 of v1; bravo answers for v1 too, with a forged
        // state; someone speaking as alpha answers with far more than asked.
        let real: Vec<StateMsg> = (2..5).map(|i| state(i, 1.0)).collect();
        let _alpha = answer(keys.journal("alpha", "v1"), real.clone());
        let _bravo = answer(keys.journal("bravo", "v1"), vec![state(2, 99.0)]);
        let mut journal = remote(&session, "v1", tag);
        assert_eq!(journal.read(2, 3).unwrap(), real);
        assert_eq!(
            journal.rejected.load(Ordering::Relaxed),
            1,
            "bravo's answer"
        );

        let huge: Vec<StateMsg> = (0..500).map(|i| state(i, 2.0)).collect();
        let _flood = answer(keys.journal("alpha", "v2"), huge);
        let mut journal = remote(&session, "v2", tag);
        assert!(journal.read(0, 10).unwrap().is_empty(), "more than asked");
        // Not the range asked: from another step on.
        let _skewed = answer(keys.journal("alpha", "v3"), vec![state(5, 1.0)]);
        let mut skewed = remote(&session, "v3", tag);
        assert!(skewed.read(4, 10).unwrap().is_empty());
        assert_eq!(journal.rejected.load(Ordering::Relaxed), 1);
        assert_eq!(skewed.rejected.load(Ordering::Relaxed), 1);
        session.close().wait().unwrap();
    }
}
