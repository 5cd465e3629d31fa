//! Each agent's states, appended to a file of its run before they are published:
//! the record a restarted agent resumes from and a receiver fills gaps from.
//!
//! Records are the [`StateMsg`] bytes, fixed size, step `i` at offset `i * size`, so
//! any step is one `pread` away. Write-ahead (journal first, then shared memory)
//! means every state a receiver could have seen is in the journal.

use super::{StateMsg, TransportError};
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::os::unix::fs::{FileExt, OpenOptionsExt};
use std::path::{Path, PathBuf};

const RECORD: u64 = std::mem::size_of::<StateMsg>() as u64;

fn io_error(path: &Path, what: &str, e: std::io::Error) -> TransportError {
    TransportError::Journal {
        path: path.to_path_buf(),
        detail: format!("{what}: {e}"),
    }
}

/// The journal file of `agent` in `dir`.
pub fn journal_path(dir: &Path, agent: &str) -> PathBuf {
    dir.join(format!("{agent}.states"))
}

fn as_bytes(batch: &[StateMsg]) -> &[u8] {
    // SAFETY: the pointer and length describe exactly the memory of `batch` (valid,
    // initialised, borrowed for the returned lifetime); u8 has alignment 1. StateMsg
    // is #[repr(C)] with 13 u64/f64 fields and size 104 = 13 * 8 (asserted in
    // message.rs), so it has no padding and every byte is initialised.
    unsafe { std::slice::from_raw_parts(batch.as_ptr().cast::<u8>(), std::mem::size_of_val(batch)) }
}

/// Appends an agent's states, in step order from step 0.
#[derive(Debug)]
pub struct JournalWriter {
    path: PathBuf,
    file: File,
    len: u64,
}

impl JournalWriter {
    /// Opens (creating, owner-only) the journal, dropping a torn last record.
    pub fn open(path: &Path) -> Result<Self, TransportError> {
        let file = OpenOptions::new()
            .create(true)
            .read(true)
            .append(true)
            .mode(0o600)
            .open(path)
            .map_err(|e| io_error(path, "open", e))?;
        let bytes = file
            .metadata()
            .map_err(|e| io_error(path, "stat", e))?
            .len();
        let len = bytes / RECORD;
        if bytes % RECORD != 0 {
            file.set_len(len * RECORD)
                .map_err(|e| io_error(path, "truncate", e))?;
        }
        Ok(JournalWriter {
            path: path.to_path_buf(),
            file,
            len,
        })
    }

    /// Number of states recorded (the next step to append).
    pub fn len(&self) -> u64 {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The last state recorded.
    pub fn last(&self) -> Result<Option<StateMsg>, TransportError> {
        if self.len == 0 {
            return Ok(None);
        }
        read_records(&self.file, &self.path, self.len - 1, 1).map(|v| v.into_iter().next())
    }

    /// Appends `batch`, which must continue the journal's steps, in one write.
    pub fn append(&mut self, batch: &[StateMsg]) -> Result<(), TransportError> {
        if let Some(first) = batch.first() {
            if first.step != self.len {
                return Err(TransportError::Journal {
                    path: self.path.clone(),
                    detail: format!("append of step {} after {} records", first.step, self.len),
                });
            }
        }
        self.file
            .write_all(as_bytes(batch))
            .map_err(|e| io_error(&self.path, "append", e))?;
        self.len += batch.len() as u64;
        Ok(())
    }
}

/// Reads another agent's journal, which may not exist yet and may grow meanwhile.
#[derive(Debug)]
pub struct JournalReader {
    path: PathBuf,
    file: Option<File>,
}

impl JournalReader {
    pub fn new(path: &Path) -> Self {
        JournalReader {
            path: path.to_path_buf(),
            file: None,
        }
    }

    fn file(&mut self) -> Option<&File> {
        if self.file.is_none() {
            self.file = File::open(&self.path).ok();
        }
        self.file.as_ref()
    }

    /// Whole records in the file now.
    pub fn records(&mut self) -> u64 {
        self.file()
            .and_then(|f| f.metadata().ok())
            .map_or(0, |m| m.len() / RECORD)
    }

    /// Up to `max` states from step `from` (fewer if the journal is shorter).
    pub fn read(&mut self, from: u64, max: usize) -> Result<Vec<StateMsg>, TransportError> {
        let available = self.records().saturating_sub(from).min(max as u64);
        let path = self.path.clone();
        match self.file() {
            Some(f) if available > 0 => read_records(f, &path, from, available as usize),
            _ => Ok(Vec::new()),
        }
    }
}

fn read_records(
    file: &File,
    path: &Path,
    from: u64,
    count: usize,
) -> Result<Vec<StateMsg>, TransportError> {
    let mut out = vec![StateMsg::default(); count];
    // SAFETY: `out` holds `count` initialised StateMsgs, that is `count * RECORD`
    // bytes, borrowed mutably only through `bytes` until it is dropped below; u8 has
    // alignment 1. StateMsg has no padding (see `as_bytes`) and only u64/f64 fields,
    // for which every bit pattern is valid, so any bytes written keep it valid.
    let bytes = unsafe {
        std::slice::from_raw_parts_mut(out.as_mut_ptr().cast::<u8>(), count * RECORD as usize)
    };
    file.read_exact_at(bytes, from * RECORD)
        .map_err(|e| io_error(path, "read", e))?;
    Ok(out)
}
