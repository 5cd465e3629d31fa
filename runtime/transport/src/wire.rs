//! States as they cross the network (between hosts, over Zenoh): a batch of
//! state samples ([`StateSample`]) behind a header that names the run, in little-endian 64-bit words.
//!
//! Shared memory needs no encoding (the struct is the sample); a network does: the
//! receiver may be another machine, and any process that can reach the network can
//! send anything. So a batch carries the run's tag (a hash of the run's name and
//! scenario, [`run_tag`]) and its length, and [`decode`] rejects whatever is not
//! exactly a batch of this run. Each state is still checked by its receiver
//! ([`StateSample::check`], step order) as a local one is. The states' own layout
//! word names their group: a batch of the other group fails the count (another
//! size) or that check.

use super::StateSample;

/// "FMNB" and wire version 1.
pub const WIRE_MAGIC: u64 = 0x464D_4E42_0000_0001;
/// Words of the header: magic, run tag, number of states.
const HEADER_WORDS: usize = 3;
/// Most states in one network batch (as in one deterministic shared-memory sample, with room).
pub const MAX_WIRE_BATCH: usize = 4096;

/// Why bytes from the network are not a batch of this run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum WireFault {
    #[error("{len} bytes: not a whole number of 8-byte words, or shorter than the header")]
    Length { len: usize },
    #[error("not a formation state batch (magic {found:#018x})")]
    Magic { found: u64 },
    #[error("a batch of another run (tag {found:#018x}, this run's is {expected:#018x})")]
    OtherRun { found: u64, expected: u64 },
    #[error("the header says {said} states, the payload holds {held}")]
    Count { said: u64, held: usize },
}

/// The tag that every batch of one run carries: FNV-1a of the run's name, a 0 byte
/// and the scenario's content hash, so that two runs of one scenario under two names,
/// or two scenarios under one name, never take each other's states.
pub fn run_tag(run: &str, scenario_hash: u64) -> u64 {
    let mut h = Fnv::default();
    h.write(run.as_bytes());
    h.write(&[0]);
    h.write(&scenario_hash.to_le_bytes());
    h.0
}

/// FNV-1a 64 of `bytes` (the content hash of a scenario file's text).
pub fn content_hash(bytes: &[u8]) -> u64 {
    let mut h = Fnv::default();
    h.write(bytes);
    h.0
}

struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}

/// Encodes `states` (at most [`MAX_WIRE_BATCH`]) for the network.
pub fn encode<M: StateSample>(tag: u64, states: &[M]) -> Vec<u8> {
    let mut out = Vec::with_capacity(8 * (HEADER_WORDS + M::WORDS * states.len()));
    for w in [WIRE_MAGIC, tag, states.len() as u64] {
        out.extend_from_slice(&w.to_le_bytes());
    }
    for s in states {
        for w in s.words().as_ref() {
            out.extend_from_slice(&w.to_le_bytes());
        }
    }
    out
}

/// Decodes a batch of the run tagged `tag`, appending its states to `out`. The states
/// are not checked here (the receiver checks each as it would a local one).
pub fn decode<M: StateSample>(tag: u64, bytes: &[u8], out: &mut Vec<M>) -> Result<(), WireFault> {
    if bytes.len() % 8 != 0 || bytes.len() < 8 * HEADER_WORDS {
        return Err(WireFault::Length { len: bytes.len() });
    }
    let mut words = bytes
        .chunks_exact(8)
        .map(|c| u64::from_le_bytes(c.try_into().unwrap_or([0; 8])));
    let mut next = || words.next().unwrap_or(0);
    let magic = next();
    if magic != WIRE_MAGIC {
        return Err(WireFault::Magic { found: magic });
    }
    let found = next();
    if found != tag {
        return Err(WireFault::OtherRun {
            found,
            expected: tag,
        });
    }
    let said = next();
    let body = bytes.len() / 8 - HEADER_WORDS;
    let held = body / M::WORDS;
    if body % M::WORDS != 0 || said != held as u64 || held > MAX_WIRE_BATCH {
        return Err(WireFault::Count { said, held });
    }
    for _ in 0..held {
        let mut w = M::Words::default();
        for slot in w.as_mut() {
            *slot = next();
        }
        out.push(M::from_words(w));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::StateMsg;
    use formation_lie::{Se2, Twist};

    fn states() -> Vec<StateMsg> {
        (0..3)
            .map(|i| {
                let mut s = StateMsg::new(
                    i,
                    0.01 * i as f64,
                    Se2::new(1.0, -2.0, 0.3 * i as f64),
                    Twist::new(0.5, -0.25, 1e-17),
                );
                s.sent_ns = 123_456_789 + i;
                s.input_age_ns = 42;
                s
            })
            .collect()
    }

    #[test]
    fn a_batch_comes_back_bit_for_bit() {
        let tag = run_tag("two-hosts", content_hash(b"name = \"x\""));
        let sent = states();
        let mut got: Vec<StateMsg> = Vec::new();
        assert_eq!(decode(tag, &encode(tag, &sent), &mut got), Ok(()));
        assert_eq!(got.len(), sent.len());
        assert!(got.iter().zip(&sent).all(|(a, b)| a.bit_eq(b)));
    }

    #[test]
    fn another_runs_or_a_malformed_batch_is_refused() {
        let tag = run_tag("a", 1);
        let bytes = encode(tag, &states());
        let mut out: Vec<StateMsg> = Vec::new();
        assert!(matches!(
            decode(run_tag("b", 1), &bytes, &mut out),
            Err(WireFault::OtherRun { .. })
        ));
        assert!(matches!(
            decode(run_tag("a", 2), &bytes, &mut out),
            Err(WireFault::OtherRun { .. })
        ));
        assert!(matches!(
            decode(tag, &bytes[..bytes.len() - 8], &mut out),
            Err(WireFault::Count { said: 3, held: 2 })
        ));
        assert!(matches!(
            decode(tag, &bytes[..bytes.len() - 3], &mut out),
            Err(WireFault::Length { .. })
        ));
        let mut wrong = bytes.clone();
        wrong[0] ^= 1;
        assert!(matches!(
            decode(tag, &wrong, &mut out),
            Err(WireFault::Magic { .. })
        ));
        assert!(out.is_empty(), "nothing of a refused batch is kept");
    }

    #[test]
    fn the_tag_depends_on_the_name_and_the_content() {
        let h = content_hash(b"t0 = 0.0");
        assert_ne!(run_tag("a", h), run_tag("b", h));
        assert_ne!(run_tag("a", h), run_tag("a", content_hash(b"t0 = 0.5")));
        assert_eq!(run_tag("a", h), run_tag("a", content_hash(b"t0 = 0.0")));
    }
}
