//! Journals across hosts: a gateway answers queries for the journals of its host's
//! agents (`formation/<run>/journal/<agent>`, a step range), and a receiving gateway
//! fills a gap in a remote agent's stream by asking (an [`GapSource`] over Zenoh), so
//! that a deterministic run stays gap-free across restarts and partitions.

use crate::AgentError;
use crate::inbox::GapSource;
use formation_runtime::transport::{
    JournalReader, MAX_WIRE_BATCH, StateMsg, StateSample, decode, encode, journal_path,
};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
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

/// Answers journal queries for `agent`'s journal in `dir`; none while `cut`.
pub fn serve<M: StateSample>(
    session: &zenoh::Session,
    key: String,
    dir: PathBuf,
    agent: &str,
    tag: u64,
    cut: Arc<AtomicBool>,
) -> Result<zenoh::query::Queryable<()>, AgentError> {
    let path = journal_path(&dir, agent);
    session
        .declare_queryable(key.clone())
        .callback(move |query| {
            if cut.load(Ordering::Relaxed) {
                return;
            }
            let Some((from, max)) = query.payload().and_then(|p| parse_query(&p.to_bytes())) else {
                return;
            };
            let states = JournalReader::<M>::new(&path)
                .read(from, max)
                .unwrap_or_default();
            let _ = query
                .reply(query.key_expr().clone(), encode(tag, &states))
                .wait();
        })
        .wait()
        .map_err(|e| AgentError::Network(format!("declaring the queryable {key}: {e}")))
}

/// A remote agent's journal, read through its host's gateway.
pub struct RemoteJournal<M: StateSample = StateMsg> {
    pub session: zenoh::Session,
    pub key: String,
    pub tag: u64,
    pub cut: Arc<AtomicBool>,
    /// Answers that were not a batch of this run.
    pub rejected: u64,
    pub _states: std::marker::PhantomData<M>,
}

impl<M: StateSample> GapSource<M> for RemoteJournal<M> {
    fn read(&mut self, from: u64, max: usize) -> Result<Vec<M>, AgentError> {
        if self.cut.load(Ordering::Relaxed) {
            return Ok(Vec::new());
        }
        let replies = self
            .session
            .get(self.key.as_str())
            .payload(query_payload(from, max.min(MAX_WIRE_BATCH)))
            .timeout(QUERY_TIMEOUT)
            .wait()
            .map_err(|e| AgentError::Network(format!("querying {}: {e}", self.key)))?;
        let mut states = Vec::new();
        // No answer (the sender's gateway is restarting, or unreachable): nothing yet.
        while let Ok(reply) = replies.recv() {
            if let Ok(sample) = reply.result() {
                let mut batch = Vec::new();
                match decode(self.tag, &sample.payload().to_bytes(), &mut batch) {
                    Ok(()) if batch.len() > states.len() => states = batch,
                    Ok(()) => {}
                    Err(_) => self.rejected += 1,
                }
            }
        }
        Ok(states)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_query_reads_back_and_is_capped() {
        assert_eq!(parse_query(&query_payload(7, 100)), Some((7, 100)));
        assert_eq!(
            parse_query(&query_payload(0, usize::MAX)),
            Some((0, MAX_WIRE_BATCH))
        );
        assert_eq!(parse_query(&[1, 2, 3]), None);
    }
}
