//! Each agent's states, appended to a file of its run before they are published:
//! the record a restarted agent resumes from and a receiver fills gaps from.
//!
//! The format: records are the state samples' bytes ([`StateSample`]), fixed size,
//! step `i` in slot `i` at offset `i * size`, so any step is one `pread` away. A slot
//! is **written** when its first word (the sample's layout word, which no sample has
//! zero) is not zero; the journal's records are its written slots from slot 0 up to
//! the first one that is not. The file may be longer than its records: the writer
//! maps room ahead (zeros, a sparse file; [`writer`]) and trims it when it closes, so
//! the journal of a killed agent keeps its room, read the same way.
//!
//! Write-ahead (journal first, then shared memory) means every state a receiver
//! could have seen is in the journal.

mod reader;
mod slots;
mod writer;

pub use reader::JournalReader;
pub use writer::{Appends, JournalWriter};

use super::{StateSample, TransportError};
use std::path::{Path, PathBuf};

/// Bytes of one record.
const fn record<M: StateSample>() -> u64 {
    std::mem::size_of::<M>() as u64
}

fn io_error(path: &Path, what: &'static str, source: std::io::Error) -> TransportError {
    TransportError::Journal {
        path: path.to_path_buf(),
        what,
        source,
    }
}

/// The journal file of `agent` in `dir`.
pub fn journal_path(dir: &Path, agent: &str) -> PathBuf {
    dir.join(format!("{agent}.states"))
}

#[cfg(test)]
mod tests;
