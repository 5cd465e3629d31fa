//! Each agent's states, appended to a file of its run before they are published:
//! the record a restarted agent resumes from and a receiver fills gaps from.
//!
//! Records are the state samples' bytes ([`StateSample`]), fixed size, step `i` at offset `i * size`, so
//! any step is one `pread` away. Write-ahead (journal first, then shared memory)
//! means every state a receiver could have seen is in the journal.

use super::{StateSample, TransportError};
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::marker::PhantomData;
use std::os::unix::fs::{FileExt, OpenOptionsExt};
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

fn as_bytes<M: StateSample>(batch: &[M]) -> &[u8] {
    // SAFETY: the pointer and length describe exactly the memory of `batch` (valid,
    // initialised, borrowed for the returned lifetime); u8 has alignment 1. A
    // StateSample is #[repr(C)] with only u64/f64 fields and no padding (the trait's
    // contract), so every byte is initialised.
    unsafe { std::slice::from_raw_parts(batch.as_ptr().cast::<u8>(), std::mem::size_of_val(batch)) }
}

/// Appends an agent's states, in step order from step 0.
#[derive(Debug)]
pub struct JournalWriter<M: StateSample> {
    path: PathBuf,
    file: File,
    len: u64,
    _states: PhantomData<M>,
}

impl<M: StateSample> JournalWriter<M> {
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
        let size = record::<M>();
        let len = bytes / size;
        if bytes % size != 0 {
            file.set_len(len * size)
                .map_err(|e| io_error(path, "truncate", e))?;
        }
        Ok(JournalWriter {
            path: path.to_path_buf(),
            file,
            len,
            _states: PhantomData,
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
    pub fn last(&self) -> Result<Option<M>, TransportError> {
        if self.len == 0 {
            return Ok(None);
        }
        read_records(&self.file, &self.path, self.len - 1, 1).map(|v| v.into_iter().next())
    }

    /// Every state recorded, from step 0.
    pub fn all(&self) -> Result<Vec<M>, TransportError> {
        if self.len == 0 {
            return Ok(Vec::new());
        }
        read_records(&self.file, &self.path, 0, self.len as usize)
    }

    /// Appends `batch`, which must continue the journal's steps, in one write.
    pub fn append(&mut self, batch: &[M]) -> Result<(), TransportError> {
        if let Some(first) = batch.first() {
            if first.step() != self.len {
                return Err(TransportError::JournalGap {
                    path: self.path.clone(),
                    step: first.step(),
                    records: self.len,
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
pub struct JournalReader<M: StateSample> {
    path: PathBuf,
    file: Option<File>,
    _states: PhantomData<M>,
}

impl<M: StateSample> JournalReader<M> {
    pub fn new(path: &Path) -> Self {
        JournalReader {
            path: path.to_path_buf(),
            file: None,
            _states: PhantomData,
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
            .map_or(0, |m| m.len() / record::<M>())
    }

    /// Up to `max` states from step `from` (fewer if the journal is shorter).
    pub fn read(&mut self, from: u64, max: usize) -> Result<Vec<M>, TransportError> {
        let available = self.records().saturating_sub(from).min(max as u64);
        let path = self.path.clone();
        match self.file() {
            Some(f) if available > 0 => read_records(f, &path, from, available as usize),
            _ => Ok(Vec::new()),
        }
    }
}

fn read_records<M: StateSample>(
    file: &File,
    path: &Path,
    from: u64,
    count: usize,
) -> Result<Vec<M>, TransportError> {
    let mut out = vec![M::default(); count];
    let size = record::<M>();
    // SAFETY: `out` holds `count` initialised samples, that is `count * size` bytes,
    // borrowed mutably only through `bytes` until it is dropped below; u8 has
    // alignment 1. A StateSample has no padding and only u64/f64 fields (the trait's
    // contract), for which every bit pattern is valid, so any bytes written keep it
    // valid.
    let bytes = unsafe {
        std::slice::from_raw_parts_mut(out.as_mut_ptr().cast::<u8>(), count * size as usize)
    };
    file.read_exact_at(bytes, from * size)
        .map_err(|e| io_error(path, "read", e))?;
    Ok(out)
}
